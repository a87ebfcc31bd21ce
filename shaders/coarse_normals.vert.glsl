#version 330 core
// Pass 2: area-weighted vertex normals (geom::vertex_normals). Drawn as 3T
// points; point 3t+c carries triangle t's unnormalised normal (b-a) x (c-a)
// to the texel of its corner c, where additive blending sums them.
uniform sampler2D u_pos;    // #L x 1 coarse positions (pass 1)
uniform isampler2D u_tris;  // #T x 1 landmark indices
uniform int u_landmarks;
flat out vec3 v_normal;
void main() {
  int t = gl_VertexID / 3, c = gl_VertexID - 3 * t;
  ivec3 tri = texelFetch(u_tris, ivec2(t, 0), 0).xyz;
  vec3 a = texelFetch(u_pos, ivec2(tri.x, 0), 0).xyz;
  vec3 b = texelFetch(u_pos, ivec2(tri.y, 0), 0).xyz;
  vec3 d = texelFetch(u_pos, ivec2(tri.z, 0), 0).xyz;
  v_normal = cross(b - a, d - a);
  int i = tri[c];
  gl_Position = vec4((float(i) + 0.5) / float(u_landmarks) * 2.0 - 1.0, 0.0, 0.0, 1.0);
  gl_PointSize = 1.0;
}
