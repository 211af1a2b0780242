#version 330
// Text (key list, panel names) drawn over the image with its alpha.
uniform sampler2D text;
uniform ivec2 origin;   // top-left corner of the text in the target, GL pixels
out vec4 frag_color;
void main() {
    ivec2 size = textureSize(text, 0);
    ivec2 p = ivec2(gl_FragCoord.xy);
    ivec2 q = ivec2(p.x - origin.x, origin.y - 1 - p.y);  // the text's rows go down
    if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size))) discard;
    vec4 c = texelFetch(text, q, 0);
    if (c.a <= 0.0) discard;
    frag_color = c;
}
