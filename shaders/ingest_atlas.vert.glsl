#version 330 core
// Atlas reprojection (engine/ingest/atlas_gl.h): a scan triangle drawn at its
// cylindrical texel position, carrying its atlas UV; depth = how far inside
// the outermost possible radius, so the outermost layer wins (GL_LESS).
layout(location = 0) in vec2 a_cyl_px;   // cylindrical texture pixel (x right, y down, continuous)
layout(location = 1) in vec2 a_atlas_uv; // atlas UV, OBJ convention (v up)
layout(location = 2) in float a_radius;  // distance from the cylinder axis, mm
uniform vec2 u_size;                     // cylindrical texture width, height
uniform float u_max_radius;              // larger than every radius
noperspective out vec2 v_atlas_uv;
void main() {
  v_atlas_uv = a_atlas_uv;
  // Image row r lands in GL framebuffer row r, so glReadPixels gives the image unflipped.
  vec2 ndc = a_cyl_px / u_size * 2.0 - 1.0;
  float depth = 1.0 - a_radius / u_max_radius;  // 0 outermost .. 1 on the axis
  gl_Position = vec4(ndc, depth * 2.0 - 1.0, 1.0);
}
