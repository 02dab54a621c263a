#version 450 core
// A square on the y = 0 plane around u_center, spanned by gl_VertexID (triangle strip).
uniform mat4 u_view_projection;
uniform vec2 u_center;
uniform float u_half_size;
out vec2 v_ground;

void main() {
  vec2 corner = vec2((gl_VertexID & 1) != 0 ? 1.0 : -1.0, (gl_VertexID & 2) != 0 ? 1.0 : -1.0);
  v_ground = u_center + corner * u_half_size;
  gl_Position = u_view_projection * vec4(v_ground.x, 0.0, v_ground.y, 1.0);
}
