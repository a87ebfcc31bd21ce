#version 330 core
// Piecewise-affine warp: a coarse triangle at its mean-shape image position,
// carrying the frame's landmark pixels as texture coordinates.
#include "common.glsl"
layout(location = 0) in vec2 a_target_px;  // mean_img, texels of the output
layout(location = 1) in vec2 a_source_px;  // the frame's landmark pixel
uniform vec2 u_target_size, u_source_size;
noperspective out vec2 v_source_uv;
void main() {
  v_source_uv = pixel_to_uv(a_source_px, u_source_size);
  gl_Position = pixel_to_clip(a_target_px, u_target_size);
}
