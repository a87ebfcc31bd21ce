#version 330 core
// Pass 3: texture and height of the mean-shape image, mean + sum_k b_k mode_k,
// rgb = texture (BGR, as the model stores it), a = height (mm). Masked
// texels come pre-filled from their surroundings in every layer (a linear
// fill, so it follows the parameters); the substitute is then an affine map
// per texel (FaceData::substitute): texture' = a * texture + c, height' = height + offset.
#include "weights.glsl"
uniform sampler2DArray u_layers;  // R x R x (K+1) RGBA32F: layer 0 mean, k+1 mode k
uniform sampler2D u_sub_color;    // R x R RGBA32F: (c.bgr, a)
uniform sampler2D u_sub_height;   // R x R R32F: offset mm
out vec4 o_synth;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec4 s = texelFetch(u_layers, ivec3(p, 0), 0);
  for (int k = 0; k < u_modes; ++k) s += weight(k) * texelFetch(u_layers, ivec3(p, k + 1), 0);
  vec4 sub = texelFetch(u_sub_color, p, 0);
  o_synth = vec4(s.rgb * sub.a + sub.rgb, s.a + texelFetch(u_sub_height, p, 0).r);
}
