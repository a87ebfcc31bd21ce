#version 330 core
// GPU height baking: the scan seen by coarse triangle t's camera (affine:
// world -> (image pixel, signed distance d along the triangle's normal)).
layout(location = 0) in vec3 a_pos;  // scan vertex, mm
uniform mat4 u_camera;               // world -> clip (x, y: image; z: d / bound)
uniform vec3 u_p0, u_n;              // a corner of t and its unit normal
out float v_d;
void main() {
  v_d = dot(a_pos - u_p0, u_n);
  gl_Position = u_camera * vec4(a_pos, 1.0);
}
