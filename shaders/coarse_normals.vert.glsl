#version 330 core
// Pass 2: the ray directions (geom::ray_normals): per landmark, a weighted sum
// of the unnormalised face normals (b-a) x (c-a) of the triangles around it.
// Drawn as one point per entry of geom::ray_normal_stencil; entry m carries
// weight * its triangle's normal to the texel of its landmark, where additive
// blending sums them (with smoothing 0: the area-weighted vertex normals).
uniform sampler2D u_pos;      // #L x 1 coarse positions (pass 1)
uniform isampler2D u_tris;    // #T x 1 landmark indices
uniform sampler2D u_stencil;  // (landmark, triangle, weight), row-major, u_stencil_width wide
uniform int u_stencil_width;
uniform int u_landmarks;
flat out vec3 v_normal;
void main() {
  int m = gl_VertexID;
  vec4 e = texelFetch(u_stencil, ivec2(m % u_stencil_width, m / u_stencil_width), 0);
  int i = int(e.x), t = int(e.y);
  ivec3 tri = texelFetch(u_tris, ivec2(t, 0), 0).xyz;
  vec3 a = texelFetch(u_pos, ivec2(tri.x, 0), 0).xyz;
  vec3 b = texelFetch(u_pos, ivec2(tri.y, 0), 0).xyz;
  vec3 d = texelFetch(u_pos, ivec2(tri.z, 0), 0).xyz;
  v_normal = e.z * cross(b - a, d - a);
  gl_Position = vec4((float(i) + 0.5) / float(u_landmarks) * 2.0 - 1.0, 0.0, 0.0, 1.0);
  gl_PointSize = 1.0;
}
