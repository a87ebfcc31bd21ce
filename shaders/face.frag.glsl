#version 330 core
in vec3 v_normal_vs;
in vec2 v_uv;
in float v_height;
uniform sampler2D u_synth;
uniform int u_shading;      // 0 textured, 1 clay, 2 height, 3 normals, 4 flat colour
uniform int u_lighting;
uniform vec3 u_light_vs;    // unit, towards the light
uniform float u_height_range;
uniform vec4 u_color;       // for flat colour (wireframe)
out vec4 o_color;

vec3 height_colour(float h) {
  float t = clamp(h / u_height_range * 0.5 + 0.5, 0.0, 1.0);
  // Blue (below) - white (on the coarse surface) - red (above).
  return t < 0.5 ? mix(vec3(0.1, 0.25, 0.9), vec3(1.0), t * 2.0)
                 : mix(vec3(1.0), vec3(0.9, 0.15, 0.1), t * 2.0 - 1.0);
}

void main() {
  if (u_shading == 4) { o_color = u_color; return; }
  vec3 n = normalize(v_normal_vs);
  if (!gl_FrontFacing) n = -n;
  vec3 albedo;
  if (u_shading == 0) albedo = texture(u_synth, v_uv).bgr;  // model textures are BGR
  else if (u_shading == 1) albedo = vec3(0.72, 0.70, 0.68);
  else if (u_shading == 2) albedo = height_colour(v_height);
  else { o_color = vec4(n * 0.5 + 0.5, 1.0); return; }
  vec3 c = albedo;
  if (u_lighting != 0) {
    float d = max(dot(n, u_light_vs), 0.0);
    vec3 h = normalize(u_light_vs + vec3(0.0, 0.0, 1.0));
    float s = pow(max(dot(n, h), 0.0), 40.0) * 0.15;
    c = albedo * (0.30 + 0.75 * d) + vec3(s);
  }
  o_color = vec4(clamp(c, 0.0, 1.0), 1.0);
}
