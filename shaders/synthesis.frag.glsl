#version 330 core
// Pass 3: texture and height of the mean-shape image, mean + sum_k b_k mode_k,
// rgb = texture (BGR, as the model stores it), a = height (mm). Masked
// texels come pre-filled from their surroundings in every layer (linear, so
// the fill follows the parameters); u_cavity sets them back and darkens them.
#include "weights.glsl"
uniform sampler2DArray u_layers;  // R x R x (K+1) RGBA32F: layer 0 mean, k+1 mode k
uniform sampler2D u_cavity;       // R x R RG32F: (texture factor, height offset mm)
out vec4 o_synth;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec4 s = texelFetch(u_layers, ivec3(p, 0), 0);
  for (int k = 0; k < u_modes; ++k) s += weight(k) * texelFetch(u_layers, ivec3(p, k + 1), 0);
  vec2 cav = texelFetch(u_cavity, p, 0).xy;
  o_synth = vec4(s.rgb * cav.x, s.a + cav.y);
}
