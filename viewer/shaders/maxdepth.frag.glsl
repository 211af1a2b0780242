#version 330
// The farthest covered depth of the G-buffer (linegeo.screen pushes the
// background to 4 x this depth), by repeated max over BLOCK x BLOCK tiles:
// each pass shrinks the image by BLOCK until one texel is left.  (One
// point per pixel blended onto one texel is simpler but serialises.)
const int BLOCK = 16;
uniform sampler2D src;        // depth, then the previous pass
uniform isampler2D face_tex;  // first pass only: empty pixels count 0
uniform bool first;
out float max_depth;
void main() {
    ivec2 size = textureSize(src, 0);
    ivec2 o = ivec2(gl_FragCoord.xy) * BLOCK;
    float m = 0.0;
    for (int dy = 0; dy < BLOCK; ++dy) {
        for (int dx = 0; dx < BLOCK; ++dx) {
            ivec2 q = o + ivec2(dx, dy);
            if (q.x >= size.x || q.y >= size.y) continue;
            float v = texelFetch(src, q, 0).r;
            if (first && texelFetch(face_tex, q, 0).r == 0) v = 0.0;
            m = max(m, v);
        }
    }
    max_depth = m;
}
