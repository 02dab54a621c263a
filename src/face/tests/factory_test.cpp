// The face factory on a small head-like mesh: seeds give different faces, the same seed the same
// face, weights stay in range, expression targets carry over.
#include <gtest/gtest.h>

#include <cmath>

#include "anima/face/factory.h"

namespace {

using namespace anima;
using namespace anima::face;

SkinnedMesh head() {
  SkinnedMesh m;
  m.name = "head";
  for (int i = 0; i < 100; ++i) {
    const float a = 0.0628f * float(i);
    m.positions.push_back(vec3(0.1f * std::cos(a), 0.1f * std::sin(a), 0.01f * float(i % 10)));
    m.normals.push_back(glm::normalize(vec3(std::cos(a), std::sin(a), 0.0f)));
  }
  auto target = [&](const char* name, vec3 (*f)(const vec3&)) {
    MorphTarget t;
    t.name = name;
    for (const vec3& p : m.positions) t.position_deltas.push_back(f(p));
    m.morph_targets.push_back(t);
    m.default_morph_weights.push_back(0.0f);
  };
  target("id_wide", [](const vec3& p) { return vec3(0.2f * p.x, 0.0f, 0.0f); });
  target("smile_l", [](const vec3& p) { return p.x > 0.0f ? vec3(0.0f, 0.01f, 0.0f) : vec3(0.0f); });
  target("id_long", [](const vec3& p) { return vec3(0.0f, 0.3f * p.y, 0.0f); });
  target("id_deep", [](const vec3& p) { return vec3(0.0f, 0.0f, 0.1f + p.z); });
  return m;
}

TEST(FaceFactory, SeedsGiveDifferentPlausibleFacesAndKeepTheExpressions) {
  const SkinnedMesh base = head();
  auto a = generate_face(base, 1), a2 = generate_face(base, 1), b = generate_face(base, 2);
  ASSERT_TRUE(a.has_value() && a2.has_value() && b.has_value()) << (a ? "" : a.error().message());
  EXPECT_EQ(a->identity_names, (std::vector<std::string>{"id_wide", "id_long", "id_deep"}));
  ASSERT_EQ(a->weights.size(), 3u);
  float total = 0.0f;
  for (float w : a->weights) {
    EXPECT_LE(std::abs(w), 0.8f);
    total += std::abs(w);
  }
  EXPECT_LE(total, 2.0f + 1e-5f);
  // The same seed, the same face; another seed, another.
  float same = 0.0f, differ = 0.0f;
  for (std::size_t v = 0; v < base.vertex_count(); ++v) {
    same = std::max(same, glm::distance(a->mesh.positions[v], a2->mesh.positions[v]));
    differ = std::max(differ, glm::distance(a->mesh.positions[v], b->mesh.positions[v]));
  }
  EXPECT_EQ(same, 0.0f);
  EXPECT_GT(differ, 1e-3f);
  // The new face is the base plus the weighted identity offsets.
  const vec3 expected = base.positions[7] + a->weights[0] * base.morph_targets[0].position_deltas[7] +
                        a->weights[1] * base.morph_targets[2].position_deltas[7] + a->weights[2] * base.morph_targets[3].position_deltas[7];
  EXPECT_LT(glm::distance(a->mesh.positions[7], expected), 1e-6f);
  // Only the expression target is left, unchanged.
  ASSERT_EQ(a->mesh.morph_targets.size(), 1u);
  EXPECT_EQ(a->mesh.morph_targets[0].name, "smile_l");
  EXPECT_EQ(a->mesh.morph_targets[0].position_deltas, base.morph_targets[1].position_deltas);
  for (const vec3& n : a->mesh.normals) EXPECT_NEAR(glm::length(n), 1.0f, 1e-5f);
  // No identity targets: an error.
  SkinnedMesh plain = base;
  plain.morph_targets.erase(plain.morph_targets.begin());
  plain.morph_targets.erase(plain.morph_targets.begin() + 1, plain.morph_targets.end());
  EXPECT_FALSE(generate_face(plain, 1).has_value());
}

}  // namespace
