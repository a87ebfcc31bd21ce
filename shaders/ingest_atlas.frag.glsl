#version 330 core
// Samples the atlas texture bilinearly at the interpolated atlas UV. The
// texture was uploaded top row first, so texture v = 1 - OBJ v.
uniform sampler2D u_atlas;
noperspective in vec2 v_atlas_uv;
out vec4 o_color;
void main() {
  o_color = vec4(texture(u_atlas, vec2(v_atlas_uv.x, 1.0 - v_atlas_uv.y)).rgb, 1.0);
}
