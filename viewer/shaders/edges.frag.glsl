#version 330
// linegeo.screen's detectors on the G-buffer of linegeo/shaders/gbuffer.*,
// formula for formula (see depth_edges, normal_edges, label_edges there).
// Rows of linegeo's images go down, GL's go up: the image row below (i + 1)
// is y - 1 here.  Neighbours past the border repeat the border pixel
// (ndimage mode="nearest", np.pad mode="edge").
uniform sampler2D depth_tex;     // camera z
uniform sampler2D normal_tex;    // view-space unit normal
uniform isampler2D face_tex;     // face id + 1, 0 = empty
uniform isampler2D label_tex;    // label of face f at (f % width, f / width)
uniform sampler2D max_depth_tex; // 1x1: farthest covered depth
uniform bool use_depth;
uniform bool use_normal;
uniform bool use_label;
uniform bool roberts;
uniform float depth_threshold;
uniform float normal_angle;      // degrees
out float edge;

ivec2 size;
float far_depth;

ivec2 clamped(ivec2 p) { return clamp(p, ivec2(0), size - 1); }
bool covered(ivec2 p) { return texelFetch(face_tex, p, 0).r > 0; }
// _background_depth: the background far behind everything, finite
float depth(ivec2 p) {
    p = clamped(p);
    return covered(p) ? texelFetch(depth_tex, p, 0).r : far_depth;
}
int label(ivec2 p) {
    int f = texelFetch(face_tex, p, 0).r - 1;
    int w = textureSize(label_tex, 0).x;
    return texelFetch(label_tex, ivec2(f % w, f / w), 0).r;
}

// Roberts cross of the 2x2 block whose top-left pixel is tl (image rows
// down: its other rows are y - 1): p[i+1, j+1] - p[i, j], p[i+1, j] - p[i, j+1]
float roberts_block(ivec2 tl) {
    tl = clamped(tl);
    float a = depth(tl + ivec2(1, -1)) - depth(tl);
    float b = depth(tl + ivec2(0, -1)) - depth(tl + ivec2(1, 0));
    return sqrt(a * a + b * b);
}

bool depth_edge(ivec2 p) {
    // the 3x3 neighbourhood once: Sobel and the near-side test share it
    float n[9];
    for (int k = 0; k < 9; ++k) n[k] = depth(p + ivec2(k % 3 - 1, k / 3 - 1));  // n[4] is p
    float d = n[4];
    float g;
    if (roberts) {
        // the largest of the four blocks the pixel belongs to (top-left at
        // the pixel, above it, left of it, above-left), so a step is seen
        // whichever side of it the near surface is on
        g = max(max(roberts_block(p), roberts_block(p + ivec2(0, 1))),
                max(roberts_block(p + ivec2(-1, 0)), roberts_block(p + ivec2(-1, 1))));
    } else {
        // ndimage.sobel / 4: [-1 0 1] across, [1 2 1] along
        float gx = (n[2] - n[0]) + 2.0 * (n[5] - n[3]) + (n[8] - n[6]);
        float gy = (n[6] - n[0]) + 2.0 * (n[7] - n[1]) + (n[8] - n[2]);
        g = sqrt(gx * gx + gy * gy) / 4.0;
    }
    // the near side only: some 8-neighbour is farther by more than the threshold
    float farthest = d;
    for (int k = 0; k < 9; ++k) farthest = max(farthest, n[k]);
    return g / d > depth_threshold && farthest > d * (1.0 + depth_threshold);
}

bool normal_edge(ivec2 p) {
    if (p.x == 0 || p.y == 0 || p.x == size.x - 1 || p.y == size.y - 1) return false;  // np.roll's wrap, zeroed
    vec3 n = texelFetch(normal_tex, p, 0).xyz;
    ivec2 nb[4] = ivec2[4](ivec2(1, 0), ivec2(-1, 0), ivec2(0, 1), ivec2(0, -1));
    for (int k = 0; k < 4; ++k) {
        ivec2 q = p + nb[k];
        if (!covered(q)) continue;
        float c = clamp(dot(n, texelFetch(normal_tex, q, 0).xyz), -1.0, 1.0);
        if (degrees(acos(c)) > normal_angle) return true;
    }
    return false;
}

bool label_edge(ivec2 p) {
    // a pixel is marked where it differs from the pixel above it or to its left
    int l = label(p);
    ivec2 above = p + ivec2(0, 1), left = p + ivec2(-1, 0);
    if (above.y < size.y && covered(above) && label(above) != l) return true;
    if (left.x >= 0 && covered(left) && label(left) != l) return true;
    return false;
}

void main() {
    size = textureSize(face_tex, 0);
    float m = texelFetch(max_depth_tex, ivec2(0), 0).r;
    far_depth = m > 0.0 ? 4.0 * m : 1.0;
    ivec2 p = ivec2(gl_FragCoord.xy);
    bool e = false;
    if (covered(p)) {
        e = (use_depth && depth_edge(p)) || (use_normal && normal_edge(p)) || (use_label && label_edge(p));
    }
    edge = e ? 1.0 : 0.0;
}
