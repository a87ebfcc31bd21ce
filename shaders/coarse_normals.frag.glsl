#version 330 core
flat in vec3 v_normal;
out vec4 o_normal;
void main() { o_normal = vec4(v_normal, 1.0); }
