// Prints what the procedural humanoid generator produces (no rendering): mesh size and
// generation time per detail level, and gait measurements of the walk and run cycles.
// Usage: procedural_stats [height_m]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "anima/procedural/humanoid.h"
#include "anima/skeleton/skeleton.h"

using namespace anima;

int main(int argc, char** argv) {
  procedural::HumanoidOptions options;
  if (argc > 1) options.height_m = std::strtof(argv[1], nullptr);
  for (int detail = 1; detail <= 3; ++detail) {
    options.mesh_detail = detail;
    const auto t0 = std::chrono::steady_clock::now();
    auto mesh = procedural::make_humanoid_mesh(options);
    const auto t1 = std::chrono::steady_clock::now();
    if (!mesh) {
      std::fprintf(stderr, "anima: %s\n", mesh.error().message().c_str());
      return 1;
    }
    float lo = 1e9f, hi = -1e9f;
    for (const vec3& p : mesh->positions) lo = std::min(lo, p.y), hi = std::max(hi, p.y);
    std::printf("detail %d: %zu vertices, %zu triangles, %zu submeshes, y %.4f..%.4f m, %.1f ms\n", detail,
                mesh->vertex_count(), mesh->triangle_count(), mesh->submeshes.size(), lo, hi,
                std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  options.mesh_detail = 1;
  const Skeleton skeleton = procedural::make_humanoid_skeleton(options);
  std::vector<Transform> local(skeleton.joint_count());
  std::vector<mat4> model(skeleton.joint_count()), rest(skeleton.joint_count());
  (void)skeleton::local_to_model(skeleton, skeleton.rest_pose(), rest);
  const int hips = skeleton.find("hips");
  const int foot[2] = {skeleton.find("foot_l"), skeleton.find("foot_r")};
  const int toe[2] = {skeleton.find("toe_l"), skeleton.find("toe_r")};
  const int knee[2] = {skeleton.find("lower_leg_l"), skeleton.find("lower_leg_r")};
  for (auto gait : {procedural::Gait::kWalk, procedural::Gait::kRun}) {
    const auto t0 = std::chrono::steady_clock::now();
    auto cycle = procedural::make_locomotion_cycle(gait, options);
    const auto t1 = std::chrono::steady_clock::now();
    if (!cycle) {
      std::fprintf(stderr, "anima: %s\n", cycle.error().message().c_str());
      return 1;
    }
    const Clip& clip = cycle->clip;
    float hips_lo = 1e9f, hips_hi = -1e9f, both_down = 0, both_up = 0, slide = 0, max_knee = 0;
    bool planted[2] = {false, false};
    vec3 plant[2];
    const int steps = 960;  // two cycles at about 1 ms
    for (int i = 0; i <= steps; ++i) {
      const float t = 2.0f * clip.duration_s * static_cast<float>(i) / steps;
      const float cycles = std::floor(t / clip.duration_s);
      (void)clip::sample(clip, skeleton, t - cycles * clip.duration_s, local);
      (void)skeleton::local_to_model(skeleton, local, model,
                                     glm::translate(mat4(1.0f), vec3(0, 0, cycles * cycle->stride_m)));
      hips_lo = std::min(hips_lo, model[hips][3].y), hips_hi = std::max(hips_hi, model[hips][3].y);
      float clear[2];
      for (int k = 0; k < 2; ++k) {
        clear[k] = std::min(model[foot[k]][3].y - rest[foot[k]][3].y, model[toe[k]][3].y - rest[toe[k]][3].y);
        const vec3 shin = local[knee[k]].rotation * vec3(0, -1, 0);
        max_knee = std::max(max_knee, glm::degrees(std::atan2(-shin.z, -shin.y)));
      }
      if (i < steps / 2) {
        if (clear[0] < 0.005f && clear[1] < 0.005f) both_down += 2.0f / steps;
        if (clear[0] > 0.01f && clear[1] > 0.01f) both_up += 2.0f / steps;
      }
      for (int k = 0; k < 2; ++k) {
        const bool down = model[foot[k]][3].y <= model[foot[1 - k]][3].y && clear[k] < 0.01f;
        const vec3 ball(model[toe[k]][3]);
        if (down && !planted[k]) plant[k] = ball;
        if (down) slide = std::max(slide, glm::length(vec2(ball.x - plant[k].x, ball.z - plant[k].z)));
        planted[k] = down;
      }
    }
    std::printf("%s: %.3f s, %zu keys, speed %.3f m/s, stride %.3f m, stance %.2f, hips y %.3f..%.3f m, "
                "double support %.0f%%, flight %.0f%%, max stance slide %.1f mm, max knee flexion %.0f deg, %.2f ms\n",
                clip.name.c_str(), clip.duration_s, clip.joints[0].rotation.key_count(), cycle->speed_mps,
                cycle->stride_m, cycle->stance_fraction, hips_lo, hips_hi, 100 * both_down, 100 * both_up,
                1000 * slide, max_knee, std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  return 0;
}
