#version 330 core
// The coarse mesh as lines/points: gl_VertexID is the landmark index (the
// element buffer holds the triangles' corners).
uniform sampler2D u_pos;
uniform mat4 u_mvp;
void main() {
  gl_Position = u_mvp * vec4(texelFetch(u_pos, ivec2(gl_VertexID, 0), 0).xyz, 1.0);
  gl_PointSize = 5.0;
}
