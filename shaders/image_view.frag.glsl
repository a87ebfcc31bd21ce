#version 330 core
// Mean-shape image views. Output row r = image row r (ImGui shows row 0 at the top).
in vec2 v_uv;
uniform sampler2D u_synth;  // rgb BGR texture, a height mm
uniform sampler2D u_mask;   // r > 0.5: masked
uniform int u_has_mask, u_kind;  // 0 texture, 1 height, 2 mask over texture
uniform float u_range;
out vec4 o_color;
vec3 diverging(float h) {
  float t = clamp(h / u_range * 0.5 + 0.5, 0.0, 1.0);
  return t < 0.5 ? mix(vec3(0.1, 0.25, 0.9), vec3(1.0), t * 2.0)
                 : mix(vec3(1.0), vec3(0.9, 0.15, 0.1), t * 2.0 - 1.0);
}
void main() {
  vec4 s = texture(u_synth, v_uv);
  vec3 c = s.bgr;
  if (u_kind == 1) c = diverging(s.a);
  if (u_kind == 2 && u_has_mask != 0 && texture(u_mask, v_uv).r > 0.5)
    c = mix(c, vec3(1.0, 0.1, 0.6), 0.55);
  o_color = vec4(clamp(c, 0.0, 1.0), 1.0);
}
