#version 330
// Shading pass: world-space position and shading normal per corner (the
// model matrix is the identity), so lighting is computed in world space and
// depends on where the light is, never on where the camera is.
uniform mat4 view;
uniform mat4 projection;
in vec3 in_position;
in vec3 in_normal;
in int in_label;
in vec2 in_uv;
in vec4 in_color;
out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
out vec4 v_color;
flat out int v_label;
void main() {
    v_world = in_position;
    v_normal = in_normal;
    v_label = in_label;
    v_uv = in_uv;
    v_color = in_color;
    gl_Position = projection * view * vec4(in_position, 1.0);
}
