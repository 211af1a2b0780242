#version 330
// Linear depth (camera z, forward positive), view-space normal (x right,
// y up, z towards the eye: OpenGL eye space), face id (+1; 0 = empty).
in vec3 v_view_pos;
in vec3 v_view_normal;
flat in int v_face;
layout(location = 0) out float out_depth;
layout(location = 1) out vec4 out_normal;
layout(location = 2) out int out_face;
void main() {
    out_depth = -v_view_pos.z;
    out_normal = vec4(normalize(v_view_normal), 1.0);
    out_face = v_face + 1;
}
