// The K model parameters: the only data a slider move uploads (FaceRenderer).
layout(std140) uniform Weights { vec4 u_weights[64]; };  // 256 floats, packed
uniform int u_modes;  // K
float weight(int k) { return u_weights[k >> 2][k & 3]; }
