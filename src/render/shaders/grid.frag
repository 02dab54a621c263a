#version 450 core
// Anti-aliased grid lines (every cell, stronger every 5th), a soft floor tint and a blob shadow
// under the character, all fading out with distance from u_center.
in vec2 v_ground;
uniform vec2 u_center;
uniform float u_cell;
uniform float u_fade_radius;
uniform vec2 u_shadow_center;
uniform float u_shadow_radius;
out vec4 o_color;

float grid_line(vec2 coord) {
  vec2 width = fwidth(coord);
  vec2 distance_to_line = abs(fract(coord - 0.5) - 0.5) / max(width, vec2(1e-6));
  return 1.0 - min(min(distance_to_line.x, distance_to_line.y), 1.0);
}

void main() {
  float minor = grid_line(v_ground / u_cell);
  float major = grid_line(v_ground / (u_cell * 5.0));
  float d = length(v_ground - u_center) / u_fade_radius;
  float fade = 1.0 - smoothstep(0.35, 1.0, d);
  float shadow = 1.0 - smoothstep(0.2, 1.0, length(v_ground - u_shadow_center) / u_shadow_radius);

  vec3 floor_color = vec3(0.30, 0.31, 0.33);
  vec3 line_color = vec3(0.12, 0.13, 0.15);
  float line = max(minor * 0.45, major * 0.85);
  vec3 color = mix(floor_color, line_color, line);
  color *= 1.0 - 0.55 * shadow;
  float alpha = fade * (0.45 + 0.45 * line + 0.4 * shadow);
  o_color = vec4(color, clamp(alpha, 0.0, 1.0));
}
