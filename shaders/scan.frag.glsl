#version 330 core
in vec3 v_normal_vs;
in vec2 v_uv;
uniform sampler2D u_texture;  // the frame's own texture, BGR as stored
uniform int u_textured;       // 0: clay
uniform int u_lighting;
uniform vec3 u_light_vs;
out vec4 o_color;
void main() {
  vec3 n = normalize(v_normal_vs);
  if (!gl_FrontFacing) n = -n;
  vec3 albedo = u_textured != 0 ? texture(u_texture, v_uv).bgr : vec3(0.72, 0.70, 0.68);
  vec3 c = albedo;
  if (u_lighting != 0) {
    float d = max(dot(n, u_light_vs), 0.0);
    vec3 h = normalize(u_light_vs + vec3(0.0, 0.0, 1.0));
    float s = pow(max(dot(n, h), 0.0), 40.0) * 0.15;
    c = albedo * (0.30 + 0.75 * d) + vec3(s);
  }
  o_color = vec4(clamp(c, 0.0, 1.0), 1.0);
}
