#version 330 core
// Pass 1: the coarse shape, mean + sum_k b_k mode_k, one texel per landmark.
#include "weights.glsl"
uniform sampler2D u_shape;  // #L x (K+1) RGBA32F: row 0 mean, row k+1 mode k (xyz, mm)
out vec4 o_pos;
void main() {
  int i = int(gl_FragCoord.x);
  vec3 p = texelFetch(u_shape, ivec2(i, 0), 0).xyz;
  for (int k = 0; k < u_modes; ++k) p += weight(k) * texelFetch(u_shape, ivec2(i, k + 1), 0).xyz;
  o_pos = vec4(p, 1.0);
}
