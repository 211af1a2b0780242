#version 330
// The light's cube: a unit cube scaled and moved to the light.
uniform mat4 view;
uniform mat4 projection;
uniform vec3 offset;
uniform float scale;
in vec3 in_position;
void main() {
    gl_Position = projection * view * vec4(offset + scale * in_position, 1.0);
}
