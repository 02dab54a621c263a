#version 450 core
// Linear-blend skinning with up to 8 influences; the palettes of all meshes share one storage
// buffer and each draw names where its mesh's palette starts.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec4 a_color;
layout(location = 4) in uvec4 a_joints0;
layout(location = 5) in uvec4 a_joints1;
layout(location = 6) in vec4 a_weights0;
layout(location = 7) in vec4 a_weights1;

layout(std430, binding = 0) readonly buffer Palette { mat4 u_palette[]; };

uniform mat4 u_view_projection;
uniform int u_palette_offset;
uniform int u_joint_count;  // 0: not skinned, vertices are in model space

out vec3 v_position;
out vec3 v_normal;
out vec2 v_uv;
out vec4 v_color;

mat4 joint_matrix(uint j) {
  return u_palette[u_palette_offset + int(min(j, uint(u_joint_count - 1)))];
}

void main() {
  mat4 skin = mat4(1.0);
  if (u_joint_count > 0) {
    skin = a_weights0.x * joint_matrix(a_joints0.x) + a_weights0.y * joint_matrix(a_joints0.y) +
           a_weights0.z * joint_matrix(a_joints0.z) + a_weights0.w * joint_matrix(a_joints0.w);
    if (a_weights1 != vec4(0.0)) {
      skin += a_weights1.x * joint_matrix(a_joints1.x) + a_weights1.y * joint_matrix(a_joints1.y) +
              a_weights1.z * joint_matrix(a_joints1.z) + a_weights1.w * joint_matrix(a_joints1.w);
    }
  }
  vec4 position = skin * vec4(a_position, 1.0);
  // The cofactor matrix transforms normals correctly under non-uniform scale and is defined
  // even where the blended matrix is singular.
  mat3 m = mat3(skin);
  mat3 cofactor = mat3(cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1]));
  v_position = position.xyz;
  v_normal = cofactor * a_normal;
  v_uv = a_uv;
  v_color = a_color;
  gl_Position = u_view_projection * position;
}
