#version 330 core
// A triangle covering the viewport, from gl_VertexID alone (draw 3 vertices,
// no attributes). uv runs 0..1 across the viewport, v = 0 at GL row 0.
out vec2 v_uv;
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  v_uv = p;
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
