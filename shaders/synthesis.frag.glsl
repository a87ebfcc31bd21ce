#version 330 core
// Pass 3: texture and height of the mean-shape image, mean + sum_k b_k mode_k,
// rgb = texture (BGR, as the model stores it), a = height (mm). Masked
// texels come pre-filled from their surroundings in every layer (a linear
// fill, so it follows the parameters); the substitute is then an affine map
// per texel (FaceData::substitute): texture' = a * texture + c, height' = height + offset.
// The full pass also writes o_base, the sum without mode u_skip (-1: none),
// before the substitute; with ONE_MODE the pass adds b_k mode_k for
// k = u_mode to that base instead (a slider drag moving mode k alone). With
// NO_BASE the full pass writes o_synth alone (several modes changed, as in
// playback: no base is needed, and an R x R RGBA32F write is saved).
#include "weights.glsl"
uniform sampler2DArray u_layers;  // R x R x (K+1) RGBA32F: layer 0 mean, k+1 mode k
uniform sampler2D u_sub_color;    // R x R RGBA32F: (c.bgr, a)
uniform sampler2D u_sub_height;   // R x R R32F: offset mm
#ifdef ONE_MODE
uniform sampler2D u_base;         // R x R RGBA32F: the sum without mode u_mode
uniform int u_mode;
#elif !defined(NO_BASE)
uniform int u_skip;
layout(location = 1) out vec4 o_base;
#endif
layout(location = 0) out vec4 o_synth;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
#ifdef ONE_MODE
  vec4 s = texelFetch(u_base, p, 0) + weight(u_mode) * texelFetch(u_layers, ivec3(p, u_mode + 1), 0);
#elif defined(NO_BASE)
  vec4 s = texelFetch(u_layers, ivec3(p, 0), 0);
  for (int k = 0; k < u_modes; ++k) s += weight(k) * texelFetch(u_layers, ivec3(p, k + 1), 0);
#else
  vec4 s = texelFetch(u_layers, ivec3(p, 0), 0);
  for (int k = 0; k < u_modes; ++k)
    if (k != u_skip) s += weight(k) * texelFetch(u_layers, ivec3(p, k + 1), 0);
  o_base = s;
  if (u_skip >= 0) s += weight(u_skip) * texelFetch(u_layers, ivec3(p, u_skip + 1), 0);
#endif
  vec4 sub = texelFetch(u_sub_color, p, 0);
  o_synth = vec4(s.rgb * sub.a + sub.rgb, s.a + texelFetch(u_sub_height, p, 0).r);
}
