#version 330
// G-buffer pass: camera-space position and normal, and the face id, per
// un-indexed triangle corner.  linegeo.screen and the viewer share it; the
// viewer builds it with SKINNED defined and its skinning code
// (viewer/shaders/skin.glsl) put in front, for a posed character.
uniform mat4 view;
uniform mat4 projection;
in vec3 in_position;
in vec3 in_normal;
in int in_face;
out vec3 v_view_pos;
out vec3 v_view_normal;
flat out int v_face;
void main() {
    vec3 position = in_position;
    vec3 normal = in_normal;
#ifdef SKINNED
    if (skinned) {
        mat4 M = skin_matrix();
        position = (M * vec4(in_bind, 1.0)).xyz;
        normal = mat3(M) * in_normal;
    }
#endif
    vec4 p = view * vec4(position, 1.0);
    v_view_pos = p.xyz;
    v_view_normal = mat3(view) * normal;
    v_face = in_face;
    gl_Position = projection * p;
}
