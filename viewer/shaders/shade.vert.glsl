#version 330
// Shading pass: world-space position and shading normal per corner (the
// model matrix is the identity), so lighting is computed in world space and
// depends on where the light is, never on where the camera is.
// #include skin.glsl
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
    vec3 p = in_position;
    vec3 n = in_normal;
    if (skinned) {
        mat4 M = skin_matrix();
        p = (M * vec4(in_bind, 1.0)).xyz;
        n = mat3(M) * in_normal;  // (rigid and uniformly scaled joints: the normal turns with them)
    }
    v_world = p;
    v_normal = n;
    v_label = in_label;
    v_uv = in_uv;
    v_color = in_color;
    gl_Position = projection * view * vec4(p, 1.0);
}
