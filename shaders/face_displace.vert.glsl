#version 330 core
// The LOD grid displaced on the GPU: base point and interpolated, normalised
// normal on the synthesized coarse mesh, plus the synthesized height along it
// (geom::regenerate_mesh: node = base + h * normal). Run by transform
// feedback into the displaced-vertex buffer whenever the parameters or the
// grid change (not every frame); face.vert.glsl then only transforms.
layout(location = 0) in int a_triangle;  // owner coarse triangle
layout(location = 1) in vec3 a_bary;     // barycentrics in it
layout(location = 2) in vec2 a_uv;       // mean-shape image, [0, 1], v down

uniform sampler2D u_pos;     // #L x 1 coarse positions, mm
uniform sampler2D u_nrm;     // #L x 1 summed area-weighted normals
uniform sampler2D u_img;     // #L x 1 mean_img, texels
uniform isampler2D u_tris;   // #T x 1 landmark indices
uniform sampler2D u_synth;   // R x R: rgb texture (BGR), a height mm
uniform sampler2D u_owner;   // R x R: owner coarse triangle of each texel (-1 outside)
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

// The displaced surface at image point q (texels) as seen from triangle t:
// barycentrics of q in t (extrapolated when q is outside it), base + h * normal.
vec3 surface_in(int t, vec2 q) {
  ivec3 tri = texelFetch(u_tris, ivec2(t, 0), 0).xyz;
  vec2 q0 = texelFetch(u_img, ivec2(tri.x, 0), 0).xy;
  vec2 q1 = texelFetch(u_img, ivec2(tri.y, 0), 0).xy;
  vec2 q2 = texelFetch(u_img, ivec2(tri.z, 0), 0).xy;
  vec2 l = inverse(mat2(q1 - q0, q2 - q0)) * (q - q0);
  vec3 b = vec3(1.0 - l.x - l.y, l.x, l.y);
  vec3 p = b.x * texelFetch(u_pos, ivec2(tri.x, 0), 0).xyz + b.y * texelFetch(u_pos, ivec2(tri.y, 0), 0).xyz +
           b.z * texelFetch(u_pos, ivec2(tri.z, 0), 0).xyz;
  vec3 n = normalize(b.x * normalize(texelFetch(u_nrm, ivec2(tri.x, 0), 0).xyz) +
                     b.y * normalize(texelFetch(u_nrm, ivec2(tri.y, 0), 0).xyz) +
                     b.z * normalize(texelFetch(u_nrm, ivec2(tri.z, 0), 0).xyz));
  return p + height_at(q / u_size) * n;
}

// The same at q, in the triangle that owns q (or `fallback` outside the face).
vec3 surface(vec2 q, int fallback) {
  ivec2 i = clamp(ivec2(floor(q)), ivec2(0), ivec2(int(u_size) - 1));
  int t = int(texelFetch(u_owner, i, 0).r);
  return surface_in(t >= 0 ? t : fallback, q);
}

void main() {
  ivec3 tri = texelFetch(u_tris, ivec2(a_triangle, 0), 0).xyz;
  vec3 p0 = texelFetch(u_pos, ivec2(tri.x, 0), 0).xyz;
  vec3 p1 = texelFetch(u_pos, ivec2(tri.y, 0), 0).xyz;
  vec3 p2 = texelFetch(u_pos, ivec2(tri.z, 0), 0).xyz;
  vec3 n = a_bary.x * normalize(texelFetch(u_nrm, ivec2(tri.x, 0), 0).xyz) +
           a_bary.y * normalize(texelFetch(u_nrm, ivec2(tri.y, 0), 0).xyz) +
           a_bary.z * normalize(texelFetch(u_nrm, ivec2(tri.z, 0), 0).xyz);
  n = normalize(n);
  vec3 base = a_bary.x * p0 + a_bary.y * p1 + a_bary.z * p2;
  float h = height_at(a_uv);
  vec3 pos = base + h * n;

  // Shading normal: central differences of the displaced surface itself at
  // +-1.5 texels in the mean-shape image, each point evaluated in the coarse
  // triangle that owns it, so the normal is continuous across coarse edges.
  vec2 q = a_uv * u_size;
  const float d = 1.5;
  vec3 sx = surface(q + vec2(d, 0.0), a_triangle) - surface(q - vec2(d, 0.0), a_triangle);
  vec3 sy = surface(q + vec2(0.0, d), a_triangle) - surface(q - vec2(0.0, d), a_triangle);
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
