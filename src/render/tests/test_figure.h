#pragma once
// A small articulated figure built in code for the render tests: 14 joints, one box per body
// part rigidly skinned to its joint, and looping "walk" (1.0 s, 1.4 m/s) and "run" (0.7 s,
// 3.0 m/s) clips whose root joint moves along +z. Faces +z, y up, about 1.85 m tall.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "anima/skin/asset.h"

namespace anima::render::test {

inline constexpr float kWalkSpeed = 1.4f;
inline constexpr float kRunSpeed = 3.0f;
inline constexpr float kWalkDuration = 1.0f;
inline constexpr float kRunDuration = 0.7f;
inline constexpr float kFigureHeight = 1.85f;

struct FigureOptions {
  std::uint32_t influences = 1;  // the real weight goes in the last slot, the others are 0
  vec4 base_color{0.30f, 0.42f, 0.75f, 1.0f};
};

inline Clip make_cycle(const Skeleton& skeleton, const std::string& name, float duration, float speed, float amplitude) {
  Clip clip;
  clip.name = name;
  clip.duration_s = duration;
  clip.joints.resize(skeleton.joint_count());
  constexpr int kKeys = 17;
  auto swing = [&](int joint, float amp, float phase_offset) {
    Keyframes<quat>& k = clip.joints[static_cast<std::size_t>(joint)].rotation;
    for (int i = 0; i < kKeys; ++i) {
      const float phase = static_cast<float>(i) / (kKeys - 1);
      const float angle = amp * std::sin(2.0f * std::numbers::pi_v<float> * (phase + phase_offset));
      k.times.push_back(phase * duration);
      k.values.push_back(glm::angleAxis(angle, vec3(1.0f, 0.0f, 0.0f)));
    }
  };
  Keyframes<vec3>& root = clip.joints[0].translation;
  Keyframes<vec3>& hips = clip.joints[1].translation;
  for (int i = 0; i < kKeys; ++i) {
    const float phase = static_cast<float>(i) / (kKeys - 1);
    root.times.push_back(phase * duration);
    root.values.push_back(vec3(0.0f, 0.0f, speed * phase * duration));
    hips.times.push_back(phase * duration);
    hips.values.push_back(vec3(0.0f, 0.95f + 0.03f * std::cos(4.0f * std::numbers::pi_v<float> * phase), 0.0f));
  }
  swing(4, amplitude, 0.0f);      // thigh_l
  swing(7, amplitude, 0.5f);      // thigh_r
  swing(10, amplitude, 0.5f);     // arm_l, opposite to its leg
  swing(13, amplitude, 0.0f);     // arm_r
  return clip;
}

inline Asset make_test_figure(const FigureOptions& options = {}) {
  Asset asset;
  asset.source = "test figure";
  // name, parent, model-space position (rest pose has no rotation)
  struct J { const char* name; int parent; vec3 p; };
  const J joints[] = {
      {"root", -1, {0.0f, 0.0f, 0.0f}},        {"hips", 0, {0.0f, 0.95f, 0.0f}},
      {"chest", 1, {0.0f, 1.35f, 0.0f}},       {"head", 2, {0.0f, 1.6f, 0.0f}},
      {"thigh_l", 1, {0.12f, 0.95f, 0.0f}},    {"shin_l", 4, {0.12f, 0.5f, 0.0f}},
      {"foot_l", 5, {0.12f, 0.06f, 0.0f}},     {"thigh_r", 1, {-0.12f, 0.95f, 0.0f}},
      {"shin_r", 7, {-0.12f, 0.5f, 0.0f}},     {"foot_r", 8, {-0.12f, 0.06f, 0.0f}},
      {"arm_l", 2, {0.25f, 1.58f, 0.0f}},      {"hand_l", 10, {0.25f, 1.05f, 0.0f}},
      {"arm_r", 2, {-0.25f, 1.58f, 0.0f}},     {"hand_r", 12, {-0.25f, 1.05f, 0.0f}}};
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<Transform> rest;
  for (const J& j : joints) {
    names.emplace_back(j.name);
    parents.push_back(j.parent);
    Transform t;
    t.translation = j.parent < 0 ? j.p : j.p - joints[j.parent].p;
    rest.push_back(t);
  }
  asset.skeleton = Skeleton::create(names, parents, rest).value();

  struct Box { vec3 lo, hi; std::uint16_t joint; };
  std::vector<Box> boxes = {
      {{-0.16f, 0.95f, -0.10f}, {0.16f, 1.35f, 0.10f}, 1}, {{-0.20f, 1.35f, -0.11f}, {0.20f, 1.60f, 0.11f}, 2},
      {{-0.10f, 1.62f, -0.10f}, {0.10f, 1.85f, 0.12f}, 3}, {{-0.20f, 1.05f, -0.05f}, {-0.30f, 1.58f, 0.05f}, 12},
      {{-0.205f, 0.85f, -0.045f}, {-0.295f, 1.05f, 0.045f}, 13}};
  for (int side = 0; side < 2; ++side) {
    const float s = side == 0 ? 1.0f : -1.0f;
    const std::uint16_t base = side == 0 ? 4 : 7;
    boxes.push_back({{s * 0.05f, 0.50f, -0.07f}, {s * 0.19f, 0.95f, 0.07f}, base});
    boxes.push_back({{s * 0.06f, 0.06f, -0.06f}, {s * 0.18f, 0.50f, 0.06f}, static_cast<std::uint16_t>(base + 1)});
    boxes.push_back({{s * 0.06f, 0.0f, -0.06f}, {s * 0.18f, 0.06f, 0.18f}, static_cast<std::uint16_t>(base + 2)});
  }
  boxes.push_back({{0.20f, 1.05f, -0.05f}, {0.30f, 1.58f, 0.05f}, 10});
  boxes.push_back({{0.205f, 0.85f, -0.045f}, {0.295f, 1.05f, 0.045f}, 11});

  SkinnedMesh mesh;
  mesh.name = "figure";
  const std::uint32_t inf = options.influences;
  mesh.influences_per_vertex = inf;
  for (const Box& b : boxes) {
    const vec3 lo = glm::min(b.lo, b.hi), hi = glm::max(b.lo, b.hi);
    // Six faces, four vertices each, outward normals.
    for (int axis = 0; axis < 3; ++axis)
      for (int sign = 0; sign < 2; ++sign) {
        vec3 n(0.0f);
        n[axis] = sign ? 1.0f : -1.0f;
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        const auto first = static_cast<std::uint32_t>(mesh.positions.size());
        for (int c = 0; c < 4; ++c) {
          vec3 p;
          p[axis] = sign ? hi[axis] : lo[axis];
          p[u] = (c == 1 || c == 2) ? hi[u] : lo[u];
          p[v] = (c >= 2) ? hi[v] : lo[v];
          mesh.positions.push_back(p);
          mesh.normals.push_back(n);
          mesh.uvs.push_back(vec2(c == 1 || c == 2 ? 1.0f : 0.0f, c >= 2 ? 1.0f : 0.0f));
          for (std::uint32_t k = 0; k < inf; ++k) {
            mesh.joints.push_back(k + 1 == inf ? b.joint : 0);
            mesh.weights.push_back(k + 1 == inf ? 1.0f : 0.0f);
          }
        }
        for (std::uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) mesh.indices.push_back(first + i);
      }
  }
  for (const J& j : joints) mesh.inverse_bind.push_back(glm::translate(mat4(1.0f), -j.p));
  mesh.submeshes.push_back({0, static_cast<std::uint32_t>(mesh.indices.size()), 0});
  asset.meshes.push_back(std::move(mesh));
  Material material;
  material.name = "figure";
  material.base_color = options.base_color;
  material.roughness = 0.6f;
  asset.materials.push_back(material);
  asset.clips.push_back(make_cycle(asset.skeleton, "walk", kWalkDuration, kWalkSpeed, 0.45f));
  asset.clips.push_back(make_cycle(asset.skeleton, "run", kRunDuration, kRunSpeed, 0.8f));
  return asset;
}

}  // namespace anima::render::test
