#version 330 core
// Keeps the hit nearest to the triangle's plane on either side: depth = |d|/bound.
in float v_d;
uniform isampler2D u_owner;  // TexelMap triangle ids
uniform int u_triangle;
uniform float u_bound;
out vec4 o_height;           // (d mm, 1 = hit)
void main() {
  if (texelFetch(u_owner, ivec2(gl_FragCoord.xy), 0).r != u_triangle) discard;
  gl_FragDepth = abs(v_d) / u_bound;
  o_height = vec4(v_d, 1.0, 0.0, 0.0);
}
