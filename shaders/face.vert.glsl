#version 330 core
// The displaced face (face_displace.vert.glsl's output buffer) to the screen.
layout(location = 0) in vec3 a_pos;     // model coordinates, mm
layout(location = 1) in vec3 a_normal;  // model coordinates
layout(location = 2) in vec2 a_uv;
layout(location = 3) in float a_height;
uniform mat4 u_mvp, u_model, u_view;
out vec3 v_normal_vs;
out vec2 v_uv;
out float v_height;
void main() {
  v_normal_vs = mat3(u_view) * (mat3(u_model) * a_normal);
  v_uv = a_uv;
  v_height = a_height;
  gl_Position = u_mvp * vec4(a_pos, 1.0);
}
