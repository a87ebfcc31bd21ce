#version 330 core
// Pass 3: texture and height of the mean-shape image, mean + sum_k b_k mode_k,
// rgb = texture (BGR, as the model stores it), a = height (mm). Masked
// texels come pre-filled from their surroundings in every layer (a linear
// fill, so it follows the parameters); the substitute is then an affine map
// per texel (FaceData::substitute): texture' = a * texture + c, height' = height + offset.
// The sum runs over the terms FaceRenderer lists: the modes with a non-zero
// parameter, in mode order (a zero one adds exactly 0: skipped).
// The full pass also writes o_base, the sum without mode u_skip (-1: none;
// it is then not among the terms), before the substitute; with ONE_MODE the
// pass adds b_k mode_k for k = u_mode to that base instead (a slider drag
// moving mode k alone). With NO_BASE the full pass writes o_synth alone
// (several modes changed, as in playback: no base is needed, and an
// R x R RGBA32F write is saved).
layout(std140) uniform Terms {
  vec4 u_term_weight[64];  // 256 floats, packed: term j's parameter
  ivec4 u_term_layer[64];  // its layer (mode + 1)
};
uniform int u_terms;
uniform sampler2DArray u_layers;  // R x R x (K+1) RGBA32F: layer 0 mean, k+1 mode k
uniform sampler2D u_sub_color;    // R x R RGBA32F: (c.bgr, a)
uniform sampler2D u_sub_height;   // R x R R32F: offset mm
#if defined(ONE_MODE)
uniform sampler2D u_base;         // R x R RGBA32F: the sum without mode u_mode
#endif
#if defined(ONE_MODE) || !defined(NO_BASE)
uniform int u_mode;               // ONE_MODE: the mode added; else the mode left out (-1: none)
uniform float u_weight;           // its parameter
#endif
#if !defined(ONE_MODE) && !defined(NO_BASE)
layout(location = 1) out vec4 o_base;
#endif
layout(location = 0) out vec4 o_synth;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
#ifdef ONE_MODE
  vec4 s = texelFetch(u_base, p, 0) + u_weight * texelFetch(u_layers, ivec3(p, u_mode + 1), 0);
#else
  vec4 s = texelFetch(u_layers, ivec3(p, 0), 0);
  for (int j = 0; j < u_terms; ++j)
    s += u_term_weight[j >> 2][j & 3] * texelFetch(u_layers, ivec3(p, u_term_layer[j >> 2][j & 3]), 0);
#ifndef NO_BASE
  o_base = s;
  if (u_mode >= 0) s += u_weight * texelFetch(u_layers, ivec3(p, u_mode + 1), 0);
#endif
#endif
  vec4 sub = texelFetch(u_sub_color, p, 0);
  o_synth = vec4(s.rgb * sub.a + sub.rgb, s.a + texelFetch(u_sub_height, p, 0).r);
}
