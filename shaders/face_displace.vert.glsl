#version 330 core
// The LOD grid displaced on the GPU: base point (flat or PN triangle) and
// interpolated, normalised normal on the synthesized coarse mesh, plus the synthesized height along it
// (geom::regenerate_mesh: node = base + h * normal). Run by transform
// feedback into the displaced-vertex buffer whenever the parameters or the
// grid change (not every frame); face.vert.glsl then only transforms.
layout(location = 0) in int a_triangle;  // owner coarse triangle
layout(location = 1) in vec3 a_bary;     // barycentrics in it
layout(location = 2) in vec2 a_uv;       // mean-shape image, [0, 1], v down
// The shading normal's sample points q +- (1.5, 0), q +- (0, 1.5) texels:
// the coarse triangle owning each (+x, -x, +y, -y) and (l1, l2) in it, the
// barycentrics being (1 - l1 - l2, l1, l2). Found once per grid
// (FaceRenderer::set_grid): they do not depend on the parameters.
layout(location = 3) in ivec4 a_nb_triangle;
layout(location = 4) in vec4 a_nb_x;     // +x: xy, -x: zw
layout(location = 5) in vec4 a_nb_y;     // +y: xy, -y: zw

uniform sampler2D u_pos;     // #L x 1 coarse positions, mm
uniform sampler2D u_nrm;     // #L x 1 unit ray directions (geom::ray_normals)
uniform isampler2D u_tris;   // #T x 1 landmark indices
uniform sampler2D u_synth;   // R x R: rgb texture (BGR), a height mm (linear filter)
uniform float u_size;        // R
uniform int u_pn_base;       // 1: the rays start on the PN triangles (geom::pn_triangle_point)

// Captured by transform feedback, interleaved (9 floats per vertex).
out vec3 v_model;   // displaced position, model coordinates
out vec3 v_normal;  // shading normal, model coordinates
out vec2 v_uv;
out float v_height;

// Bilinear height at uv, texel centres at +0.5, clamped to the border: the
// exact arithmetic of geom::sample_bilinear (GL's filtering rounds weights).
float height_at(vec2 uv) {
  ivec2 n = textureSize(u_synth, 0);
  vec2 p = clamp(uv * vec2(n) - 0.5, vec2(0.0), vec2(n - 1));
  ivec2 a = min(ivec2(p), n - 1), b = min(a + 1, n - 1);
  vec2 f = p - vec2(a);
  float h00 = texelFetch(u_synth, ivec2(a.x, a.y), 0).a;
  float h10 = texelFetch(u_synth, ivec2(b.x, a.y), 0).a;
  float h01 = texelFetch(u_synth, ivec2(a.x, b.y), 0).a;
  float h11 = texelFetch(u_synth, ivec2(b.x, b.y), 0).a;
  return mix(mix(h00, h10, f.x), mix(h01, h11, f.x), f.y);
}

// Where the ray at barycentrics b of the coarse triangle with corners p[k]
// and ray directions n[k] starts: the flat triangle's point, or the PN
// triangle's (geom::pn_triangle_point, the same arithmetic).
vec3 pn_edge(vec3 pi, vec3 pj, vec3 ni) { return (2.0 * pi + pj - dot(pj - pi, ni) * ni) / 3.0; }
vec3 base_at(vec3 p0, vec3 p1, vec3 p2, vec3 n0, vec3 n1, vec3 n2, vec3 b) {
  if (u_pn_base == 0) return b.x * p0 + b.y * p1 + b.z * p2;
  vec3 b01 = pn_edge(p0, p1, n0), b10 = pn_edge(p1, p0, n1), b12 = pn_edge(p1, p2, n1);
  vec3 b21 = pn_edge(p2, p1, n2), b20 = pn_edge(p2, p0, n2), b02 = pn_edge(p0, p2, n0);
  vec3 e = (b01 + b10 + b12 + b21 + b20 + b02) / 6.0;
  vec3 centre = e + 0.5 * (e - (p0 + p1 + p2) / 3.0);
  float w = b.x, u = b.y, v = b.z;
  return p0 * (w * w * w) + p1 * (u * u * u) + p2 * (v * v * v) +
         3.0 * (b01 * (w * w * u) + b10 * (w * u * u) + b02 * (w * w * v) + b12 * (u * u * v) +
                b20 * (w * v * v) + b21 * (u * v * v)) +
         6.0 * (w * u * v) * centre;
}

// The displaced surface at image point q (texels) in coarse triangle t at
// (l1, l2): base + h * normal, h by the sampler's bilinear filter (the
// shading normal only; the vertex itself uses height_at's exact arithmetic).
vec3 surface_at(int t, vec2 l, vec2 q) {
  ivec3 tri = texelFetch(u_tris, ivec2(t, 0), 0).xyz;
  vec3 b = vec3(1.0 - l.x - l.y, l.x, l.y);
  vec3 n0 = texelFetch(u_nrm, ivec2(tri.x, 0), 0).xyz, n1 = texelFetch(u_nrm, ivec2(tri.y, 0), 0).xyz,
       n2 = texelFetch(u_nrm, ivec2(tri.z, 0), 0).xyz;
  vec3 p = base_at(texelFetch(u_pos, ivec2(tri.x, 0), 0).xyz, texelFetch(u_pos, ivec2(tri.y, 0), 0).xyz,
                   texelFetch(u_pos, ivec2(tri.z, 0), 0).xyz, n0, n1, n2, b);
  vec3 n = normalize(b.x * n0 + b.y * n1 + b.z * n2);
  return p + textureLod(u_synth, q / u_size, 0.0).a * n;
}

void main() {
  ivec3 tri = texelFetch(u_tris, ivec2(a_triangle, 0), 0).xyz;
  vec3 p0 = texelFetch(u_pos, ivec2(tri.x, 0), 0).xyz;
  vec3 p1 = texelFetch(u_pos, ivec2(tri.y, 0), 0).xyz;
  vec3 p2 = texelFetch(u_pos, ivec2(tri.z, 0), 0).xyz;
  vec3 n0 = texelFetch(u_nrm, ivec2(tri.x, 0), 0).xyz, n1 = texelFetch(u_nrm, ivec2(tri.y, 0), 0).xyz,
       n2 = texelFetch(u_nrm, ivec2(tri.z, 0), 0).xyz;
  vec3 n = normalize(a_bary.x * n0 + a_bary.y * n1 + a_bary.z * n2);
  vec3 base = base_at(p0, p1, p2, n0, n1, n2, a_bary);
  float h = height_at(a_uv);
  vec3 pos = base + h * n;

  // Shading normal: central differences of the displaced surface itself at
  // +-1.5 texels in the mean-shape image, each point evaluated in the coarse
  // triangle that owns it, so the normal is continuous across coarse edges.
  vec2 q = a_uv * u_size;
  const float d = 1.5;
  vec3 sx = surface_at(a_nb_triangle.x, a_nb_x.xy, q + vec2(d, 0.0)) -
            surface_at(a_nb_triangle.y, a_nb_x.zw, q - vec2(d, 0.0));
  vec3 sy = surface_at(a_nb_triangle.z, a_nb_y.xy, q + vec2(0.0, d)) -
            surface_at(a_nb_triangle.w, a_nb_y.zw, q - vec2(0.0, d));
  vec3 sn = cross(sx, sy);
  if (dot(sn, n) < 0.0) sn = -sn;
  float len = length(sn);
  sn = len > 0.0 ? sn / len : n;

  v_model = pos;
  v_normal = sn;
  v_uv = a_uv;
  v_height = h;
  gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
}
