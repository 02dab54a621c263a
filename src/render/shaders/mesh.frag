#version 450 core
// Lit in linear space; the framebuffer is sRGB, so the hardware encodes the output.
// Three shading models, chosen per material (u_shading):
//  0: the default look (Lambert + a roughness-driven Blinn-Phong highlight of the key light),
//     for materials without specular or metal-rough maps;
//  1: Blinn-Phong with a specular map (its RGB is the specular colour), key and fill lights;
//  2: glTF metal-rough PBR: GGX distribution, Smith-Schlick visibility, Schlick Fresnel,
//     metallic = factor x B, roughness = factor x G of the metal-rough texture.
// Normal maps (tangent space, linear) and wrinkle maps (a second normal map blended over the
// first by per-vertex region masks x per-draw region weights) perturb the normal in all three.
// An occlusion map (R, linear) scales the ambient (indirect) light only, by
// 1 + strength x (R - 1); emission (factor x strength x sRGB texture) is added after lighting,
// before the tone mapping, in all three.
in vec3 v_position;
in vec3 v_normal;
in vec4 v_tangent;
in vec2 v_uv;
in vec4 v_color;
in vec4 v_wrinkle_mask;

uniform vec4 u_base_color;  // linear
uniform int u_has_texture;
uniform sampler2D u_base_texture;  // sRGB texture: sampling returns linear values
uniform float u_roughness;
uniform vec3 u_eye;
uniform int u_shading;                // 0 default, 1 Blinn-Phong (specular map), 2 PBR
uniform int u_has_normal_map;         // 0 also when normal maps are switched off
uniform sampler2D u_normal_texture;   // linear
uniform int u_has_wrinkle_map;
uniform sampler2D u_wrinkle_texture;  // linear
uniform vec4 u_wrinkle_weights;       // per region, 0..1
uniform int u_has_mr_map;
uniform sampler2D u_mr_texture;       // linear: G roughness, B metallic
uniform int u_has_specular_map;
uniform sampler2D u_specular_texture; // sRGB
uniform float u_metallic;
uniform vec3 u_specular;              // dielectric F0 (glTF's 0.04 by default)
uniform int u_has_occlusion_map;
uniform sampler2D u_occlusion_texture;  // linear: R
uniform float u_occlusion_strength;
uniform vec3 u_emissive;                // linear: factor x strength; zero for none
uniform int u_has_emissive_map;
uniform sampler2D u_emissive_texture;   // sRGB

out vec4 o_color;

const vec3 kKeyDirection = normalize(vec3(0.55, 0.75, 0.65));  // towards the light
const vec3 kKeyColor = vec3(1.00, 0.95, 0.86) * 2.4;
const vec3 kFillDirection = normalize(vec3(-0.70, 0.25, 0.30));
const vec3 kFillColor = vec3(0.70, 0.82, 1.00) * 0.55;
const vec3 kRimDirection = normalize(vec3(-0.2, 0.4, -0.9));
const vec3 kRimColor = vec3(0.9, 0.9, 1.0) * 0.6;
const vec3 kSkyColor = vec3(0.42, 0.48, 0.58);
const vec3 kGroundColor = vec3(0.20, 0.17, 0.14);
const float kPi = 3.14159265;

vec3 decode_normal(vec4 texel) { return texel.xyz * 2.0 - 1.0; }

// The geometric normal turned by the tangent-space normal map(s); unchanged without maps.
vec3 mapped_normal(vec3 n) {
  bool perturb = u_has_normal_map != 0;
  vec3 ts = perturb ? decode_normal(texture(u_normal_texture, v_uv)) : vec3(0.0, 0.0, 1.0);
  if (u_has_wrinkle_map != 0) {
    float k = clamp(dot(max(v_wrinkle_mask, vec4(0.0)), u_wrinkle_weights), 0.0, 1.0);
    if (k > 0.0) {
      ts = mix(ts, decode_normal(texture(u_wrinkle_texture, v_uv)), k);
      perturb = true;
    }
  }
  if (!perturb) return n;
  vec3 t = v_tangent.xyz - n * dot(n, v_tangent.xyz);
  if (dot(t, t) < 1e-12) return n;
  t = normalize(t);
  vec3 b = cross(n, t) * (v_tangent.w < 0.0 ? -1.0 : 1.0);
  vec3 mapped = ts.x * t + ts.y * b + ts.z * n;
  return dot(mapped, mapped) > 0.0 ? normalize(mapped) : n;
}

vec3 ggx_light(vec3 n, vec3 v, vec3 l, vec3 light, vec3 diffuse, vec3 f0, float roughness) {
  float nl = max(dot(n, l), 0.0);
  if (nl <= 0.0) return vec3(0.0);
  vec3 h = normalize(l + v);
  float nv = max(dot(n, v), 1e-4), nh = max(dot(n, h), 0.0), vh = max(dot(v, h), 0.0);
  float a = roughness * roughness, a2 = a * a;
  float d = nh * nh * (a2 - 1.0) + 1.0;
  float D = a2 / (kPi * d * d);
  float k = (roughness + 1.0) * (roughness + 1.0) / 8.0;
  float G = nv / (nv * (1.0 - k) + k) * nl / (nl * (1.0 - k) + k);
  vec3 F = f0 + (1.0 - f0) * pow(1.0 - vh, 5.0);
  vec3 specular = D * G * F / (4.0 * nv * nl);
  // The lights' colours are what a white Lambert surface reflects (the default look's scale),
  // so the BRDF is multiplied by pi.
  return ((1.0 - F) * diffuse + kPi * specular) * nl * light;
}

void main() {
  vec4 base = u_base_color * v_color;
  if (u_has_texture != 0) base *= texture(u_base_texture, v_uv);
  vec3 n = normalize(v_normal);
  if (u_has_normal_map != 0 || u_has_wrinkle_map != 0) n = mapped_normal(n);
  if (!gl_FrontFacing) n = -n;  // meshes are drawn two-sided: winding is not trusted
  vec3 v = normalize(u_eye - v_position);
  // Exactly 1 without a map, so materials without one shade as before (golden images).
  float occlusion = u_has_occlusion_map != 0
                        ? 1.0 + u_occlusion_strength * (texture(u_occlusion_texture, v_uv).r - 1.0)
                        : 1.0;
  vec3 ambient = occlusion * mix(kGroundColor, kSkyColor, n.y * 0.5 + 0.5);

  vec3 color;
  if (u_shading == 2) {
    vec4 mr = u_has_mr_map != 0 ? texture(u_mr_texture, v_uv) : vec4(1.0);
    float roughness = clamp(u_roughness * mr.g, 0.04, 1.0);
    float metallic = clamp(u_metallic * mr.b, 0.0, 1.0);
    vec3 dielectric = u_specular;
    if (u_has_specular_map != 0) dielectric *= texture(u_specular_texture, v_uv).rgb;
    vec3 f0 = mix(min(dielectric, vec3(1.0)), base.rgb, metallic);
    vec3 diffuse = base.rgb * (1.0 - metallic);
    float nv = max(dot(n, v), 0.0);
    vec3 env_f = f0 + (max(vec3(1.0 - roughness), f0) - f0) * pow(1.0 - nv, 5.0);
    float rim = pow(1.0 - nv, 3.0) * max(dot(n, kRimDirection) + 0.3, 0.0);
    color = ambient * (diffuse + env_f * (1.0 - 0.7 * roughness)) +
            ggx_light(n, v, kKeyDirection, kKeyColor, diffuse, f0, roughness) +
            ggx_light(n, v, kFillDirection, kFillColor, diffuse, f0, roughness) + rim * kRimColor * diffuse;
  } else if (u_shading == 1) {
    vec3 specular_color = texture(u_specular_texture, v_uv).rgb;
    float shininess = mix(96.0, 8.0, clamp(u_roughness, 0.0, 1.0));
    float key = max(dot(n, kKeyDirection), 0.0);
    float fill = max(dot(n, kFillDirection), 0.0);
    float rim = pow(1.0 - max(dot(n, v), 0.0), 3.0) * max(dot(n, kRimDirection) + 0.3, 0.0);
    float key_spec = key > 0.0 ? pow(max(dot(n, normalize(kKeyDirection + v)), 0.0), shininess) : 0.0;
    float fill_spec = fill > 0.0 ? pow(max(dot(n, normalize(kFillDirection + v)), 0.0), shininess) : 0.0;
    color = base.rgb * (ambient + key * kKeyColor + fill * kFillColor) +
            specular_color * (key_spec * key * kKeyColor + fill_spec * fill * kFillColor) + rim * kRimColor * base.rgb;
  } else {
    float shininess = mix(96.0, 8.0, clamp(u_roughness, 0.0, 1.0));
    float specular_strength = mix(0.35, 0.04, clamp(u_roughness, 0.0, 1.0));
    vec3 h = normalize(kKeyDirection + v);
    float key = max(dot(n, kKeyDirection), 0.0);
    float fill = max(dot(n, kFillDirection), 0.0);
    float rim = pow(1.0 - max(dot(n, v), 0.0), 3.0) * max(dot(n, kRimDirection) + 0.3, 0.0);

    color = base.rgb * (ambient + key * kKeyColor + fill * kFillColor) +
            specular_strength * pow(max(dot(n, h), 0.0), shininess) * key * kKeyColor +
            rim * kRimColor * base.rgb;
  }
  vec3 emissive = u_emissive;
  if (u_has_emissive_map != 0) emissive *= texture(u_emissive_texture, v_uv).rgb;
  color += emissive;
  // Gentle tone mapping keeps bright colours from clipping to flat white.
  color = color / (1.0 + 0.15 * color);
  o_color = vec4(color, 1.0);
}
