// The viewer's ragdoll tool without a display: start at a pose, fall, be pushed by a click's ray.
#include <gtest/gtest.h>

#include <vector>

#include "anima/procedural/humanoid.h"
#include "anima/viewer/ik_tools.h"
#include "anima/viewer/ragdoll_tool.h"

namespace {

using namespace anima;
using namespace anima::viewer;

struct Humanoid {
  Asset asset;
  std::vector<mat4> rest;
  Humanoid() : asset(*procedural::make_humanoid({1.8f, 1})), rest(asset.skeleton.joint_count()) {
    EXPECT_TRUE(skeleton::local_to_model(asset.skeleton, asset.skeleton.rest_pose(), rest).has_value());
  }
};

TEST(RagdollTool, FallsFromThePoseAndAClickPushesABody) {
  const Humanoid h;
  const Skeleton& sk = h.asset.skeleton;
  auto tool = RagdollTool::create(h.asset);
  ASSERT_TRUE(tool.has_value()) << tool.error().message();
  EXPECT_EQ(tool->body_count(), 16u);
  EXPECT_NEAR(tool->ground_height(), 0.0f, 0.02f);  // the soles
  EXPECT_FALSE(tool->active());
  const int head = sk.find("head");
  auto run = [&](bool push) {
    EXPECT_TRUE(tool->start(h.rest, h.rest, 1.0f / 60.0f).has_value());
    std::vector<mat4> model = h.rest;
    const std::vector<Transform> local(sk.rest_pose().begin(), sk.rest_pose().end());
    if (push) {
      // A click from in front at chest height pushes the chest backward; one at the sky misses.
      EXPECT_TRUE(tool->push(vec3(0.0f, 1.3f, 3.0f), vec3(0.0f, 0.0f, -1.0f), 3.0f));
      EXPECT_FALSE(tool->push(vec3(0.0f, 1.3f, 3.0f), vec3(0.0f, 1.0f, 0.0f), 3.0f));
    }
    for (int i = 0; i < 180; ++i) EXPECT_TRUE(tool->update(1.0f / 60.0f, local, model).has_value());  // 3 s at 60 fps
    return vec3(model[std::size_t(head)][3]);
  };
  // Unpushed, a ragdoll at rest pose balances or topples; pushed back, its head lands behind it
  // and near the ground.
  const vec3 pushed = run(true);
  EXPECT_TRUE(tool->active());
  EXPECT_LT(pushed.y, 0.4f);
  EXPECT_LT(pushed.z, -0.8f);
  tool->stop();
  EXPECT_FALSE(tool->active());
  EXPECT_FALSE(tool->push(vec3(0.0f, 1.3f, 3.0f), vec3(0.0f, 0.0f, -1.0f), 3.0f));
  // Frame rate independence: at 30 fps the same 3 s give the same pose within a few cm.
  EXPECT_TRUE(tool->start(h.rest, h.rest, 1.0f / 60.0f).has_value());
  EXPECT_TRUE(tool->push(vec3(0.0f, 1.3f, 3.0f), vec3(0.0f, 0.0f, -1.0f), 3.0f));
  std::vector<mat4> model = h.rest;
  const std::vector<Transform> local(sk.rest_pose().begin(), sk.rest_pose().end());
  for (int i = 0; i < 90; ++i) ASSERT_TRUE(tool->update(1.0f / 30.0f, local, model).has_value());
  EXPECT_LT(glm::distance(vec3(model[std::size_t(head)][3]), pushed), 1e-3f);
}

TEST(RagdollTool, NotAHumanoidSaysSo) {
  Asset a;
  a.skeleton = *Skeleton::create({"a", "b"}, {-1, 0}, {Transform{}, Transform{vec3(0, 1, 0)}});
  auto tool = RagdollTool::create(a);
  ASSERT_FALSE(tool.has_value());
  EXPECT_NE(tool.error().message().find("not a humanoid"), std::string::npos);
}

TEST(RagdollTool, RaysThroughPixelsPassThroughWhatProjectsThere) {
  render::Camera cam;
  cam.eye = vec3(1.0f, 2.0f, 4.0f);
  cam.target = vec3(0.0f, 1.0f, 0.0f);
  const ViewRect view{100.0f, 0.0f, 800.0f, 600.0f};
  for (const vec3 p : {vec3(0.0f, 1.0f, 0.0f), vec3(0.5f, 0.2f, -1.0f), vec3(-0.8f, 1.7f, 0.6f)}) {
    const auto pixel = project_to_pixel(cam, view, p);
    ASSERT_TRUE(pixel.has_value());
    const auto [origin, dir] = ray_through_pixel(cam, view, *pixel);
    EXPECT_NEAR(glm::length(dir), 1.0f, 1e-5f);
    const vec3 to = p - origin;
    EXPECT_LT(glm::length(to - dir * glm::dot(to, dir)), 1e-4f);  // p lies on the ray
  }
}

}  // namespace
