#version 330 core
// The LOD grid displaced on the GPU: base point and interpolated, normalised
// normal on the synthesized coarse mesh, plus the synthesized height along it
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

// The displaced surface at image point q (texels) in coarse triangle t at
// (l1, l2): base + h * normal, h by the sampler's bilinear filter (the
// shading normal only; the vertex itself uses height_at's exact arithmetic).
vec3 surface_at(int t, vec2 l, vec2 q) {
  ivec3 tri = texelFetch(u_tris, ivec2(t, 0), 0).xyz;
  vec3 b = vec3(1.0 - l.x - l.y, l.x, l.y);
  vec3 p = b.x * texelFetch(u_pos, ivec2(tri.x, 0), 0).xyz + b.y * texelFetch(u_pos, ivec2(tri.y, 0), 0).xyz +
           b.z * texelFetch(u_pos, ivec2(tri.z, 0), 0).xyz;
  vec3 n = normalize(b.x * texelFetch(u_nrm, ivec2(tri.x, 0), 0).xyz +
                     b.y * texelFetch(u_nrm, ivec2(tri.y, 0), 0).xyz +
                     b.z * texelFetch(u_nrm, ivec2(tri.z, 0), 0).xyz);
  return p + textureLod(u_synth, q / u_size, 0.0).a * n;
}

void main() {
  ivec3 tri = texelFetch(u_tris, ivec2(a_triangle, 0), 0).xyz;
  vec3 p0 = texelFetch(u_pos, ivec2(tri.x, 0), 0).xyz;
  vec3 p1 = texelFetch(u_pos, ivec2(tri.y, 0), 0).xyz;
  vec3 p2 = texelFetch(u_pos, ivec2(tri.z, 0), 0).xyz;
  vec3 n = a_bary.x * texelFetch(u_nrm, ivec2(tri.x, 0), 0).xyz +
           a_bary.y * texelFetch(u_nrm, ivec2(tri.y, 0), 0).xyz +
           a_bary.z * texelFetch(u_nrm, ivec2(tri.z, 0), 0).xyz;
  n = normalize(n);
  vec3 base = a_bary.x * p0 + a_bary.y * p1 + a_bary.z * p2;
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
