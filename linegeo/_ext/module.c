/*
 * linegeo._core: the C kernels that numpy cannot do fast, and this file,
 * its module: the method table and the init.  The kernels, by file, as the
 * Python modules they serve:
 *   topology.c   per-mesh tables: edge_topology, components, face_geometry,
 *                edge_cos, bounds, count_flags, edge_rows, repeated_corners,
 *                face_edges
 *                (topology.py, features.py, model.py, hull.py)
 *   weld.c       weld (model.py, hull.py)
 *   chain.c      chain (chain.py)
 *   contours.c   per-view passes: project, plane_offsets, contour_edges
 *                (camera.py, topology.py, contours.py)
 *   crossings.c  crossing_grid, crossings, self_crossings (visibility.py)
 *   pieces.c     pieces, merge_pieces: the line cutting (visibility.py)
 *   intersect.c  face_tree, face_tree_info, triangle_intersections,
 *                segment_pierces: intersection lines and pierce points
 *   svg.c        order_paths, path_elements (svg.py)
 *   obj.c        read_obj (reading.py)
 *   instances.c  place_instances: a scene's meshes in world coordinates
 *                (reading.py)
 *   isolines.c   isolines: level sets of vertex values across faces
 *                (isolines.py)
 *   curvature.c  vertex_normals, vertex_neighbours, smooth_normals, radial_curvature,
 *                view_curvature, curvature: principal curvatures,
 *                directions and their derivative per vertex (model.py,
 *                curvature.py)
 *
 * Why compiled code: grouping 3.9M half-edges of a 1.3M-face mesh into
 * unique edges costs 0.22-0.39 s with np.argsort alone (more than VTK's whole
 * feature-edge filter), and chaining or welding are walks/hash lookups with
 * no vectorized form.  Each kernel is O(n) or close: a counting sort, an
 * open-addressing hash, a walk, one threaded pass.
 * benchmarks/bench_features.py measures them.
 *
 * No numpy C API: the Python side (linegeo/_kernels.py) passes C-contiguous
 * int64 / float64 buffers, output arrays preallocated at their upper bound,
 * and slices the result.  That keeps the build free of numpy headers.
 */
#include "buffers.h"
#include "topology.h"
#include "weld.h"
#include "chain.h"
#include "contours.h"
#include "crossings.h"
#include "svg.h"
#include "pieces.h"
#include "obj.h"
#include "intersect.h"
#include "instances.h"
#include "curvature.h"
#include "isolines.h"

static PyMethodDef methods[] = {
    {"edge_topology", lg_edge_topology, METH_VARARGS, "Group half-edges into unique edges (counting sort)."},
    {"weld", lg_weld, METH_VARARGS, "Merge vertices in the same grid cell (hash), first-seen order."},
    {"face_geometry", lg_face_geometry, METH_VARARGS, "Face normals, areas, degenerate flags; component volumes."},
    {"repeated_corners", lg_repeated_corners, METH_VARARGS, "Triangles that use a vertex twice."},
    {"face_edges", lg_face_edges, METH_VARARGS, "The edge of every half-edge, from the CSR grouping."},
    {"merge_pieces", lg_merge_pieces, METH_VARARGS, "Runs of consecutive pieces with one QI."},
    {"pieces", lg_pieces, METH_VARARGS, "Chains cut where visibility can change, with a ray point per piece."},
    {"plane_offsets", lg_plane_offsets, METH_VARARGS, "Plane offset n . v0 of every face."},
    {"project", lg_project, METH_VARARGS, "Pixels and depths of world points."},
    {"count_flags", lg_count_flags, METH_VARARGS, "Boundary, non-manifold and crease flags of every edge."},
    {"edge_rows", lg_edge_rows, METH_VARARGS, "Rows of chosen edges of the per-edge tables."},
    {"contour_edges", lg_contour_edges, METH_VARARGS, "Front-facing faces and two-face contour edges of a view."},
    {"path_elements", lg_path_elements, METH_VARARGS, "SVG path elements of point-id paths, one per line."},
    {"order_paths", lg_order_paths, METH_VARARGS, "Greedy nearest-neighbour path order with reversal."},
    {"read_obj", lg_read_obj, METH_VARARGS, "Vertices, triangles and materials of OBJ text."},
    {"crossing_grid", lg_crossing_grid, METH_VARARGS, "Uniform grid of the cutting segments of a view."},
    {"crossings", lg_crossings, METH_VARARGS, "Where segments pass behind the grid's segments in the image."},
    {"self_crossings", lg_self_crossings, METH_VARARGS, "Where the grid's segments pass behind each other."},
    {"bounds", lg_bounds, METH_VARARGS, "Bounding box and count of non-finite vertices."},
    {"edge_cos", lg_edge_cos, METH_VARARGS, "Cosine between the two face normals of each edge."},
    {"components", lg_components, METH_VARARGS, "Union-find connected components."},
    {"chain", lg_chain, METH_VARARGS, "Walk segments into maximal chains."},
    {"face_tree", lg_face_tree, METH_VARARGS, "Packed BVH of a mesh's faces, for the two queries below."},
    {"face_tree_info", lg_face_tree_info, METH_VARARGS, "Vertices, faces, items and levels of a face tree."},
    {"triangle_intersections", lg_triangle_intersections, METH_VARARGS,
     "Segments where faces of different objects (or of one) cross, exactly, with end keys."},
    {"segment_pierces", lg_segment_pierces, METH_VARARGS, "Where segments pass through faces, exactly."},
    {"vertex_normals", lg_vertex_normals, METH_VARARGS, "Unit vertex normals with Max's weights."},
    {"vertex_neighbours", lg_vertex_neighbours, METH_VARARGS, "Every vertex's neighbours along edges (CSR)."},
    {"smooth_normals", lg_smooth_normals, METH_VARARGS, "Vertex normals averaged with their neighbours'."},
    {"radial_curvature", lg_radial_curvature, METH_VARARGS, "A view's radial curvature and suggestive test."},
    {"view_curvature", lg_view_curvature, METH_VARARGS, "A view's view-dependent curvature, its direction and slope."},
    {"curvature", lg_curvature, METH_VARARGS, "Principal curvatures, directions and their derivative per vertex."},
    {"isolines", lg_isolines, METH_VARARGS, "Level sets of a vertex function as segments across faces."},
    {"place_instances", lg_place_instances, METH_VARARGS, "A scene's mesh instances moved to world coordinates."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_core", NULL, -1, methods, NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__core(void) { return PyModule_Create(&module); }
