#version 330
// G-buffer pass: camera-space position and normal, and the face id, per
// un-indexed triangle corner.  linegeo.screen and the viewer share it.
uniform mat4 view;
uniform mat4 projection;
in vec3 in_position;
in vec3 in_normal;
in int in_face;
out vec3 v_view_pos;
out vec3 v_view_normal;
flat out int v_face;
void main() {
    vec4 p = view * vec4(in_position, 1.0);
    v_view_pos = p.xyz;
    v_view_normal = mat3(view) * in_normal;
    v_face = in_face;
    gl_Position = projection * p;
}
