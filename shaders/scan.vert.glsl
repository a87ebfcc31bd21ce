#version 330 core
// A raw scan frame's triangles (unindexed: 3 corners a triangle, each with its
// own uv) for the split view beside the model.
layout(location = 0) in vec3 a_pos;     // frame coordinates, mm
layout(location = 1) in vec3 a_normal;  // area-weighted vertex normal
layout(location = 2) in vec2 a_uv;      // texture, v down (image rows)
uniform mat4 u_mvp, u_model, u_view;
out vec3 v_normal_vs;
out vec2 v_uv;
void main() {
  v_normal_vs = mat3(u_view) * (mat3(u_model) * a_normal);
  v_uv = a_uv;
  gl_Position = u_mvp * vec4(a_pos, 1.0);
}
