#version 330 core
noperspective in vec2 v_source_uv;
uniform sampler2D u_texture;  // BGR in memory order, as uploaded
out vec4 o_color;
void main() { o_color = vec4(texture(u_texture, v_source_uv).rgb, 1.0); }
