#version 330
// Inverted hull: each model vertex pushed out along its smooth normal
// (linegeo.inverted_hull's "smooth_normal"), by `width` times its factor
// (the hull's "thickness" at unit width: miters and per-label factors).
// World units: offset in world space.  Pixels: offset in clip space along
// the normal's direction on screen, scaled by clip.w so the rim is `width`
// pixels wide at any distance (NDC spans 2 units per viewport, hence 2.0).
uniform mat4 view;
uniform mat4 projection;
uniform float width;
uniform bool pixel_units;
uniform vec2 viewport;
in vec3 in_position;
in vec3 in_direction;
in float in_factor;
void main() {
    mat4 pv = projection * view;
    if (!pixel_units) {
        gl_Position = pv * vec4(in_position + in_direction * (in_factor * width), 1.0);
        return;
    }
    vec4 clip = pv * vec4(in_position, 1.0);
    vec4 n_clip = pv * vec4(in_direction, 0.0);
    // the derivative of clip.xy / clip.w along the normal, in pixels
    vec2 d = (n_clip.xy * clip.w - clip.xy * n_clip.w) * viewport;
    float len = length(d);
    if (len > 0.0) clip.xy += (d / len) / viewport * 2.0 * width * in_factor * clip.w;
    gl_Position = clip;
}
