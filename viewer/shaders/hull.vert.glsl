#version 330
// Inverted hull: each model vertex pushed out along its smooth normal
// (linegeo.inverted_hull's "smooth_normal"), by `width` times its factor
// (the hull's "thickness" at unit width: miters and per-label factors).
// World units: offset in world space.  Pixels: offset in clip space along
// the normal's direction on screen, scaled by clip.w so the rim is `width`
// pixels wide at any distance (NDC spans 2 units per viewport, hence 2.0),
// and pushed back along the view ray by `push` pixels' worth of depth (the
// screen position unchanged): where parts meet at a concave junction the
// offset shell pokes through the model's front faces, and pushed back it
// loses the depth test there, while beyond the silhouette nothing of the
// model is in front of it.
// #include skin.glsl
uniform mat4 view;
uniform mat4 projection;
uniform float width;
uniform float push;
uniform bool pixel_units;
uniform vec2 viewport;
in vec3 in_position;
in vec3 in_direction;
in float in_factor;
void main() {
    mat4 pv = projection * view;
    vec3 position = in_position;
    vec3 direction = in_direction;
    if (skinned) {
        mat4 M = skin_matrix();
        position = (M * vec4(in_bind, 1.0)).xyz;
        direction = mat3(M) * in_direction;
    }
    if (!pixel_units) {
        gl_Position = pv * vec4(position + direction * (in_factor * width), 1.0);
        return;
    }
    vec4 eye = view * vec4(position, 1.0);
    vec4 clip = projection * eye;
    vec4 n_clip = pv * vec4(direction, 0.0);
    // the derivative of clip.xy / clip.w along the normal, in pixels
    vec2 d = (n_clip.xy * clip.w - clip.xy * n_clip.w) * viewport;
    float len = length(d);
    if (len > 0.0) clip.xy += (d / len) / viewport * 2.0 * width * in_factor * clip.w;
    // one pixel in world units at this depth (perspective: grows with -eye.z)
    bool persp = projection[3][3] == 0.0;
    float px = 2.0 / (projection[1][1] * viewport.y) * (persp ? -eye.z : 1.0);
    float z = eye.z - push * in_factor * px;  // farther along the ray (view space looks down -z)
    float zc = projection[2][2] * z + projection[3][2];
    // the same NDC depth as the pushed point; x, y and w (so the screen position) kept
    clip.z = persp ? zc / -z * clip.w : zc;
    gl_Position = clip;
}
