#version 330
// The screen-space outline over the shaded image: the outline colour where
// an edge pixel lies in the width x width square at this pixel.
uniform sampler2D edge_tex;
uniform ivec2 origin;  // the viewport's corner in the target
uniform int lo;
uniform int hi;
uniform vec4 color;
out vec4 frag_color;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy) - origin;
    ivec2 size = textureSize(edge_tex, 0);
    for (int dy = lo; dy <= hi; ++dy) {
        for (int dx = lo; dx <= hi; ++dx) {
            ivec2 q = p + ivec2(dx, dy);
            if (all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, size)) && texelFetch(edge_tex, q, 0).r > 0.5) {
                frag_color = color;
                return;
            }
        }
    }
    discard;
}
