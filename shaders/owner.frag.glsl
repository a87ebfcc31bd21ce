#version 330 core
flat in int v_triangle;
out vec4 o_owner;
void main() { o_owner = vec4(float(v_triangle), 0.0, 0.0, 1.0); }
