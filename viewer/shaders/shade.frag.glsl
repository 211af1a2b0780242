#version 330
// Diffuse (Lambert), toon bands, and the specular steps on top of the bands.
//   c = kd * (ambient + (1 - ambient) * I),  I = max(U, 0) or band(U),  U = L.N
// kd is the material's colour: the label's, or a glTF material's base
// colour factor times its texture's texel, times the vertex colour, in every
// mode (the seed's shader multiplies color.xyz by the shading).
// The ambient is added after quantisation: every band moves by the same
// amount, so the bands stay as many and as far apart as configured.
const int MAX_BANDS = 16;
const int DIFFUSE = 0;
const int TOON = 1;
const int SPECULAR = 2;
const int FLAT_SPECULAR = 3;

uniform int mode;
uniform vec3 light_pos;      // world space
uniform vec3 eye_pos;        // world space (perspective)
uniform vec3 view_dir;       // world space, camera forward (orthographic)
uniform bool ortho;
uniform float ambient;
uniform int n_bands;
uniform float thresholds[MAX_BANDS];
uniform float levels[MAX_BANDS];
uniform sampler2D materials; // texel (label, 0): rgb = kd, a = 1 where the label reflects
uniform bool specular_on;
uniform int specular_model;  // 0 Phong, 1 Blinn-Phong
uniform float shininess;
uniform float specular_strength;
uniform vec3 specular_color;
uniform float flat_threshold;
uniform vec3 flat_color;
uniform bool has_texture;    // this material group's base colour texture
uniform bool has_factor;     // the group's own base colour (else the label's)
uniform vec4 factor;
uniform sampler2D base_tex;
uniform int alpha_mode;      // 0 OPAQUE, 1 MASK, 2 BLEND (glTF)
uniform float cutoff;

in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
in vec4 v_color;
flat in int v_label;
out vec4 frag_color;

float band(float u) {
    // abrupt steps: the level of the last threshold u reaches
    float level = levels[0];
    for (int i = 0; i < n_bands - 1; ++i) {
        if (u >= thresholds[i]) level = levels[i + 1];
    }
    return level;
}

void main() {
    vec3 N = normalize(v_normal);
    if (!gl_FrontFacing) N = -N;  // open meshes: the inside is lit as a surface too
    vec3 L = normalize(light_pos - v_world);
    vec3 V = ortho ? -view_dir : normalize(eye_pos - v_world);
    float U = dot(N, L);
    float I = (mode == DIFFUSE) ? max(U, 0.0) : band(U);
    vec4 mat = texelFetch(materials, ivec2(v_label, 0), 0);
    vec4 base = (has_factor ? factor : vec4(mat.rgb, 1.0)) * v_color;
    if (has_texture) base *= texture(base_tex, v_uv);
    if (alpha_mode == 1 && base.a < cutoff) discard;
    vec3 c = base.rgb * (ambient + (1.0 - ambient) * I);
    if (mode >= SPECULAR && specular_on && mat.a > 0.5 && U > 0.0) {
        float s = (specular_model == 0)
            ? pow(max(dot(reflect(-L, N), V), 0.0), shininess)
            : pow(max(dot(N, normalize(L + V)), 0.0), shininess);
        if (mode == SPECULAR) {
            c += specular_strength * s * specular_color;
        } else if (s >= flat_threshold) {
            c = flat_color;  // one flat colour, hard edge
        }
    }
    frag_color = vec4(c, alpha_mode == 2 ? base.a : 1.0);
}
