// Shared GLSL helpers (included by other shaders; no #version here).

// Image-space texel centre (x, y) of an R x R image -> texture coordinate.
vec2 texel_to_uv(vec2 texel, float size) { return (texel + 0.5) / size; }

// Image-space position (x right, y down, texel units, centres at integers) of
// an R x R render target -> clip space, such that image row r lands in GL
// framebuffer row r (so glReadPixels returns the image unflipped).
vec4 image_to_clip(vec2 p, float size) {
  return vec4((p + 0.5) / size * 2.0 - 1.0, 0.0, 1.0);
}
