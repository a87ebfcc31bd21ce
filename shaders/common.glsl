// Shared GLSL helpers (included by other shaders; no #version here).
// Pixel convention (model/geom/encoded_frame.h): continuous coordinates, origin
// at the top-left corner, x right, y down; texel (row i, column j) covers
// [j, j+1) x [i, i+1), its centre is (j + 0.5, i + 0.5).

// Continuous pixel position in a W x H image -> texture coordinate (v down:
// images upload top row first).
vec2 pixel_to_uv(vec2 p, vec2 size) { return p / size; }

// Continuous pixel position in a W x H render target -> clip space, such that
// image row i lands in GL framebuffer row i (glReadPixels then returns the
// image unflipped).
vec4 pixel_to_clip(vec2 p, vec2 size) { return vec4(p / size * 2.0 - 1.0, 0.0, 1.0); }
