#version 330 core
// Once, at upload: depth 0 at the texels of the synthesis' support (where
// an image may be non-zero), so the synthesis passes (depth test GREATER
// at 0.5) run there only; the rest keeps depth 1 and its colour 0.
uniform sampler2D u_support;  // R x R R8: non-zero inside
void main() {
  if (texelFetch(u_support, ivec2(gl_FragCoord.xy), 0).r == 0.0) discard;
  gl_FragDepth = 0.0;
}
