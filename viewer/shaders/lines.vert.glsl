#version 330
// Object-space lines as quads: one instance per segment, its end points in
// the camera's pixels (Drawing.pixels: origin top-left, y down), widened by
// `width` pixels across and half a width beyond each end (square caps, so
// the segments of a polyline join without gaps).
uniform vec2 viewport;
uniform float width;
uniform float hidden_scale;
in vec2 in_corner;           // (t along the segment 0..1, side -1 / +1)
in vec2 in_a;
in vec2 in_b;
in float in_s;               // arc length at a, pixels
in int in_kind;
in int in_hidden;
out float v_arc;
flat out int v_kind;
flat out int v_hidden;
void main() {
    vec2 ab = in_b - in_a;
    float len = length(ab);
    vec2 dir = len > 0.0 ? ab / len : vec2(1.0, 0.0);
    vec2 across = vec2(-dir.y, dir.x);
    float w = width * (in_hidden != 0 ? hidden_scale : 1.0);
    float t = in_corner.x;
    float ext = (2.0 * t - 1.0) * 0.5 * w;
    vec2 p = in_a + ab * t + across * (in_corner.y * 0.5 * w) + dir * ext;
    v_arc = in_s + len * t + ext;
    v_kind = in_kind;
    v_hidden = in_hidden;
    gl_Position = vec4(2.0 * p.x / viewport.x - 1.0, 1.0 - 2.0 * p.y / viewport.y, 0.0, 1.0);
}
