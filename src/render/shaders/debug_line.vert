#version 450 core
// Debug lines as screen-space quads (core profile has no wide lines): six vertices a line, both
// endpoints pulled from the line buffer (LineVertex: position xyz, colour rgba, 7 floats).
layout(std430, binding = 7) readonly buffer Lines { float u_lines[]; };
uniform mat4 u_view_projection;
uniform vec2 u_viewport;  // pixels
uniform float u_width;    // pixels
out vec4 v_color;

vec3 position_of(int v) { int b = v * 7; return vec3(u_lines[b], u_lines[b + 1], u_lines[b + 2]); }
vec4 color_of(int v) { int b = v * 7 + 3; return vec4(u_lines[b], u_lines[b + 1], u_lines[b + 2], u_lines[b + 3]); }

void main() {
  int line = gl_VertexID / 6, corner = gl_VertexID % 6;
  vec4 a = u_view_projection * vec4(position_of(2 * line), 1.0);
  vec4 b = u_view_projection * vec4(position_of(2 * line + 1), 1.0);
  vec4 ca = color_of(2 * line), cb = color_of(2 * line + 1);
  // Clip against the near plane (z = -w) before dividing: an endpoint behind the eye would
  // otherwise flip the quad across the screen.
  float da = a.z + a.w, db = b.z + b.w;
  if (da < 0.0 && db < 0.0) {
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);  // all six corners outside: nothing drawn
    v_color = vec4(0.0);
    return;
  }
  if (da < 0.0) { float t = da / (da - db); a = mix(a, b, t); ca = mix(ca, cb, t); }
  if (db < 0.0) { float t = db / (db - da); b = mix(b, a, t); cb = mix(cb, ca, t); }
  vec2 half_viewport = 0.5 * u_viewport;
  vec2 sa = a.xy / a.w * half_viewport, sb = b.xy / b.w * half_viewport;
  vec2 d = sb - sa;
  float len = length(d);
  vec2 dir = len > 1e-6 ? d / len : vec2(1.0, 0.0);
  vec2 side = vec2(-dir.y, dir.x);
  // Triangles (a-, a+, b+) and (a-, b+, b-); ends extended by half the width (square caps) so
  // lines meeting at a corner leave no notch.
  bool at_b = corner == 2 || corner == 4 || corner == 5;
  float s = (corner == 1 || corner == 2 || corner == 4) ? 1.0 : -1.0;
  vec4 p = at_b ? b : a;
  vec2 offset_px = (s * side + (at_b ? dir : -dir)) * (0.5 * u_width);
  p.xy += offset_px / half_viewport * p.w;
  gl_Position = p;
  v_color = at_b ? cb : ca;
}
