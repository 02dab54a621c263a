#version 450 core
in vec3 v_normal;
uniform vec3 u_color;  // linear
out vec4 o_color;

void main() {
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  float light = 0.55 + 0.45 * max(dot(n, normalize(vec3(0.4, 0.8, 0.5))), 0.0);
  o_color = vec4(u_color * light, 1.0);
}
