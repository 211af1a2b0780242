#version 330
// Live object-space lines: one instance per 3D segment, projected here and
// widened to `width` pixels across (and half a width beyond each end), then
// depth-tested against the model drawn before them.  Visibility is the
// depth test's: each end is pulled towards the eye along its view ray by
// `pull` (world units; its place on screen unchanged), so a line on the
// surface wins against the faces around it, a mesh contour against the
// front faces next to it, and loses against any surface farther in front.
uniform mat4 view;
uniform mat4 projection;
uniform vec2 viewport;
uniform float width;
uniform float pull;
in vec2 in_corner;           // (t along the segment 0..1, side -1 / +1)
in vec3 in_a;
in vec3 in_b;
in int in_kind;
out float v_arc;
flat out int v_kind;
flat out int v_hidden;

vec4 pulled(vec3 p) {
    vec4 e = view * vec4(p, 1.0);
    bool persp = projection[3][3] == 0.0;
    // view space looks down -z: nearer is a smaller -z; along the ray, all of xyz scale
    if (persp) e.xyz *= max(1.0 - pull / max(-e.z, 1e-6), 0.01);
    else e.z += pull;
    return projection * e;
}

void main() {
    vec4 ca = pulled(in_a), cb = pulled(in_b);
    float t = in_corner.x;
    vec4 c = mix(ca, cb, t);
    // the segment's direction on screen, in pixels (NDC spans 2 per viewport)
    vec2 pa = ca.xy / ca.w * 0.5 * viewport, pb = cb.xy / cb.w * 0.5 * viewport;
    vec2 ab = pb - pa;
    float len = length(ab);
    vec2 dir = len > 0.0 ? ab / len : vec2(1.0, 0.0);
    vec2 across = vec2(-dir.y, dir.x);
    vec2 off = across * (in_corner.y * 0.5 * width) + dir * ((2.0 * t - 1.0) * 0.5 * width);
    c.xy += off * 2.0 / viewport * c.w;
    v_arc = 0.0;
    v_kind = in_kind;
    v_hidden = 0;
    gl_Position = c;
}
