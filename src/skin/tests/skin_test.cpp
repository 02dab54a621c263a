#include <gtest/gtest.h>

#include "anima/skeleton/skeleton.h"
#include "anima/skin/skinning.h"

namespace anima {
namespace {

// Two joints along +y; a vertex half-way, weighted 50/50, bends with half the rotation's effect.
TEST(Skinning, BlendsTwoJointsLinearly) {
  Transform root, tip;
  tip.translation = {0, 1, 0};
  auto skel = Skeleton::create({"root", "tip"}, {-1, 0}, {root, tip});
  ASSERT_TRUE(skel.has_value());
  std::vector<mat4> bind(2), inverse_bind(2), model(2), palette(2);
  ASSERT_TRUE(skeleton::local_to_model(*skel, skel->rest_pose(), bind).has_value());
  for (int j = 0; j < 2; ++j) inverse_bind[j] = glm::inverse(bind[j]);

  std::vector<Transform> pose(skel->rest_pose().begin(), skel->rest_pose().end());
  pose[1].rotation = glm::angleAxis(glm::radians(90.0f), vec3(0, 0, 1));
  ASSERT_TRUE(skeleton::local_to_model(*skel, pose, model).has_value());
  ASSERT_TRUE(skin::build_palette(model, inverse_bind, palette).has_value());

  SkinnedMesh mesh;
  mesh.positions = {vec3(0, 2, 0), vec3(0, 2, 0), vec3(1, 1, 0)};
  mesh.normals = {vec3(1, 0, 0), vec3(1, 0, 0), vec3(1, 0, 0)};
  mesh.influences_per_vertex = 2;
  mesh.joints = {1, 0, 0, 1, 1, 0};
  mesh.weights = {1.0f, 0.0f, 0.5f, 0.5f, 1.0f, 0.0f};
  mesh.inverse_bind = inverse_bind;
  ASSERT_TRUE(mesh.validate(2).has_value());

  std::vector<vec3> out(3), normals(3);
  ASSERT_TRUE(skin::make_skinning_job(mesh, palette, out, normals).run().has_value());
  // Fully on the tip: (0,2) rotates about (0,1) by 90 degrees -> (-1,1).
  EXPECT_NEAR(out[0].x, -1.0f, 1e-6f);
  EXPECT_NEAR(out[0].y, 1.0f, 1e-6f);
  // Half/half: midpoint of (0,2) and (-1,1).
  EXPECT_NEAR(out[1].x, -0.5f, 1e-6f);
  EXPECT_NEAR(out[1].y, 1.5f, 1e-6f);
  // (1,1) on the tip -> (0,2); its normal +x turns to +y.
  EXPECT_NEAR(out[2].x, 0.0f, 1e-6f);
  EXPECT_NEAR(out[2].y, 2.0f, 1e-6f);
  EXPECT_NEAR(normals[2].y, 1.0f, 1e-6f);
}

TEST(Skinning, NormalsStayPerpendicularUnderNonUniformScale) {
  const mat4 m = Transform{{0, 0, 0}, quat(1, 0, 0, 0), vec3(4, 1, 1)}.to_matrix();
  std::vector<mat4> palette{m};
  const vec3 tangent = glm::normalize(vec3(1, -1, 0));
  const vec3 normal = glm::normalize(vec3(1, 1, 0));
  std::vector<vec3> pos{vec3(0)}, nrm{normal}, out(1), out_n(1);
  std::vector<std::uint16_t> joints{0};
  std::vector<float> weights{1.0f};
  skin::LinearSkinningJob job;
  job.palette = palette;
  job.influences = 1;
  job.joints = joints;
  job.weights = weights;
  job.in_positions = pos;
  job.in_normals = nrm;
  job.out_positions = out;
  job.out_normals = out_n;
  ASSERT_TRUE(job.run().has_value());
  const vec3 skinned_tangent = vec3(m * vec4(tangent, 0.0f));
  EXPECT_NEAR(glm::dot(out_n[0], skinned_tangent), 0.0f, 1e-6f);
}

TEST(Skinning, JobRejectsMismatchedSpans) {
  std::vector<mat4> palette{mat4(1.0f)};
  std::vector<vec3> pos(2), out(1);
  std::vector<std::uint16_t> joints{0, 0};
  std::vector<float> weights{1.0f, 1.0f};
  skin::LinearSkinningJob job;
  job.palette = palette;
  job.influences = 1;
  job.joints = joints;
  job.weights = weights;
  job.in_positions = pos;
  job.out_positions = out;
  EXPECT_FALSE(job.run().has_value());
}

TEST(Mesh, NormalizeInfluencesKeepsStrongestAndRenormalizes) {
  SkinnedMesh mesh;
  mesh.positions = {vec3(0)};
  mesh.influences_per_vertex = 3;
  mesh.joints = {0, 1, 2};
  mesh.weights = {0.1f, 0.6f, 0.3f};
  EXPECT_EQ(normalize_influences(mesh, 2), 1u);
  ASSERT_EQ(mesh.influences_per_vertex, 2u);
  EXPECT_EQ(mesh.joints[0], 1);
  EXPECT_NEAR(mesh.weights[0], 0.6f / 0.9f, 1e-6f);
  EXPECT_NEAR(mesh.weights[1], 0.3f / 0.9f, 1e-6f);
}

}  // namespace
}  // namespace anima
