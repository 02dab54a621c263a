#include <gtest/gtest.h>

#include "anima/skeleton/skeleton.h"

namespace anima {
namespace {

Result<Skeleton> chain(int n) {
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<Transform> rest;
  for (int i = 0; i < n; ++i) {
    names.push_back("j" + std::to_string(i));
    parents.push_back(i - 1);
    Transform t;
    t.translation = {0.0f, 1.0f, 0.0f};
    t.rotation = glm::angleAxis(glm::radians(90.0f), vec3(0, 0, 1));
    rest.push_back(t);
  }
  return Skeleton::create(names, parents, rest);
}

TEST(Skeleton, RejectsChildBeforeParent) {
  auto s = Skeleton::create({"a", "b"}, {1, -1}, {Transform{}, Transform{}});
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().message().find("'a'"), std::string::npos);
}

TEST(Skeleton, RejectsDuplicateNames) {
  auto s = Skeleton::create({"a", "a"}, {-1, 0}, {Transform{}, Transform{}});
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().what.find("duplicate"), std::string::npos);
}

TEST(Skeleton, LocalToModelComposesDownTheChain) {
  auto s = chain(3);
  ASSERT_TRUE(s.has_value());
  std::vector<mat4> model(3);
  ASSERT_TRUE(skeleton::local_to_model(*s, s->rest_pose(), model).has_value());
  // Each joint is 1 up in its parent's frame, and each parent turns 90 degrees about z:
  // j0 at (0,1,0); j1 = j0 + R90*(0,1,0) = (-1,1,0); j2 = j1 + R180*(0,1,0) = (-1,0,0).
  EXPECT_NEAR(model[0][3].y, 1.0f, 1e-6f);
  EXPECT_NEAR(model[1][3].x, -1.0f, 1e-6f);
  EXPECT_NEAR(model[1][3].y, 1.0f, 1e-6f);
  EXPECT_NEAR(model[2][3].x, -1.0f, 1e-6f);
  EXPECT_NEAR(model[2][3].y, 0.0f, 1e-6f);
  EXPECT_EQ(s->depth(), 3u);
}

TEST(Skeleton, ModelToLocalInvertsLocalToModel) {
  auto s = chain(4);
  ASSERT_TRUE(s.has_value());
  const mat4 root = Transform{{3, 0, 1}, glm::angleAxis(0.4f, vec3(1, 0, 0)), vec3(2.0f)}.to_matrix();
  std::vector<mat4> model(4), again(4);
  std::vector<Transform> local(4);
  ASSERT_TRUE(skeleton::local_to_model(*s, s->rest_pose(), model, root).has_value());
  ASSERT_TRUE(skeleton::model_to_local(*s, model, local, root).has_value());
  ASSERT_TRUE(skeleton::local_to_model(*s, local, again, root).has_value());
  for (int j = 0; j < 4; ++j) EXPECT_LT(max_abs_difference(model[j], again[j]), 1e-5f);
}

TEST(Skeleton, JobRejectsWrongSpanSizes) {
  auto s = chain(2);
  std::vector<mat4> model(1);
  EXPECT_FALSE(skeleton::local_to_model(*s, s->rest_pose(), model).has_value());
}

}  // namespace
}  // namespace anima
