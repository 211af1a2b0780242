#version 330
// The skinned position of every vertex, captured by transform feedback (the
// tests compare it with linegeo.skins' CPU skinning).
// #include skin.glsl
in vec3 in_position;
out vec3 out_position;
void main() {
    out_position = skinned ? (skin_matrix() * vec4(in_bind, 1.0)).xyz : in_position;
}
