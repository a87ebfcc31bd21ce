#version 330 core
// The owner map: each coarse triangle drawn at its mean-shape image position
// with its index, so a texel can tell which triangle covers it (the GPU's
// TexelMap; the face shader uses it to evaluate the surface at neighbouring
// image points for smooth shading normals). Drawn as 3 vertices per triangle.
#include "common.glsl"
uniform sampler2D u_img;     // #L x 1 mean_img, texels
uniform isampler2D u_tris;   // #T x 1 landmark indices
uniform float u_size;
flat out int v_triangle;
void main() {
  int t = gl_VertexID / 3, c = gl_VertexID - 3 * t;
  ivec3 tri = texelFetch(u_tris, ivec2(t, 0), 0).xyz;
  v_triangle = t;
  gl_Position = pixel_to_clip(texelFetch(u_img, ivec2(tri[c], 0), 0).xy, vec2(u_size));
}
