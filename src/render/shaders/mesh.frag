#version 450 core
// Lit in linear space; the framebuffer is sRGB, so the hardware encodes the output.
in vec3 v_position;
in vec3 v_normal;
in vec2 v_uv;
in vec4 v_color;

uniform vec4 u_base_color;  // linear
uniform int u_has_texture;
uniform sampler2D u_base_texture;  // sRGB texture: sampling returns linear values
uniform float u_roughness;
uniform vec3 u_eye;

out vec4 o_color;

const vec3 kKeyDirection = normalize(vec3(0.55, 0.75, 0.65));  // towards the light
const vec3 kKeyColor = vec3(1.00, 0.95, 0.86) * 2.4;
const vec3 kFillDirection = normalize(vec3(-0.70, 0.25, 0.30));
const vec3 kFillColor = vec3(0.70, 0.82, 1.00) * 0.55;
const vec3 kRimDirection = normalize(vec3(-0.2, 0.4, -0.9));
const vec3 kRimColor = vec3(0.9, 0.9, 1.0) * 0.6;
const vec3 kSkyColor = vec3(0.42, 0.48, 0.58);
const vec3 kGroundColor = vec3(0.20, 0.17, 0.14);

void main() {
  vec4 base = u_base_color * v_color;
  if (u_has_texture != 0) base *= texture(u_base_texture, v_uv);
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;  // meshes are drawn two-sided: winding is not trusted
  vec3 v = normalize(u_eye - v_position);

  float shininess = mix(96.0, 8.0, clamp(u_roughness, 0.0, 1.0));
  float specular_strength = mix(0.35, 0.04, clamp(u_roughness, 0.0, 1.0));
  vec3 h = normalize(kKeyDirection + v);
  float key = max(dot(n, kKeyDirection), 0.0);
  float fill = max(dot(n, kFillDirection), 0.0);
  float rim = pow(1.0 - max(dot(n, v), 0.0), 3.0) * max(dot(n, kRimDirection) + 0.3, 0.0);
  vec3 ambient = mix(kGroundColor, kSkyColor, n.y * 0.5 + 0.5);

  vec3 color = base.rgb * (ambient + key * kKeyColor + fill * kFillColor) +
               specular_strength * pow(max(dot(n, h), 0.0), shininess) * key * kKeyColor +
               rim * kRimColor * base.rgb;
  // Gentle tone mapping keeps bright colours from clipping to flat white.
  color = color / (1.0 + 0.15 * color);
  o_color = vec4(color, 1.0);
}
