#version 330
// Solid visible lines; hidden lines dashed along their arc length.
uniform vec4 color;
uniform bool by_kind;
uniform vec3 kind_colors[16];
uniform float dash;
uniform float gap;
uniform float hidden_opacity;
in float v_arc;
flat in int v_kind;
flat in int v_hidden;
out vec4 frag_color;
void main() {
    if (v_hidden != 0 && mod(v_arc, dash + gap) >= dash) discard;
    vec3 c = by_kind ? kind_colors[clamp(v_kind, 0, 15)] : color.rgb;
    frag_color = vec4(c, v_hidden != 0 ? hidden_opacity : color.a);
}
