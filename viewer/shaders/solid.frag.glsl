#version 330
// One flat colour (outlines, the light's cube).
uniform vec4 color;
out vec4 frag_color;
void main() {
    frag_color = color;
}
