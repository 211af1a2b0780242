#version 330
// Clears the G-buffer's targets to "empty" (the face target is an integer
// texture, which glClear does not clear portably).
layout(location = 0) out float out_depth;
layout(location = 1) out vec4 out_normal;
layout(location = 2) out int out_face;
void main() {
    out_depth = 0.0;
    out_normal = vec4(0.0);
    out_face = 0;
}
