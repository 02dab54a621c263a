// The procedural head: closed meshes, the skeleton and landmarks, and what each kind of morph
// target does to the vertices (by measurement: rays into the eyes, distances from the eye's
// centre and the jaw's hinge, where the offsets are).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "anima/procedural/head.h"

namespace anima {
namespace {

using procedural::HeadLandmarks;

const Asset& head() {
  static const Asset asset = [] {
    auto made = procedural::make_head({2});  // the demo's detail: its lids are what a viewer sees
    EXPECT_TRUE(made.has_value()) << (made ? "" : made.error().what);
    return made ? std::move(*made) : Asset{};
  }();
  return asset;
}

const SkinnedMesh& mesh() { return head().meshes.at(0); }

int target(const std::string& name) {
  const auto& t = mesh().morph_targets;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i].name == name) return int(i);
  ADD_FAILURE() << "no target " << name;
  return 0;
}

// Positions with the given target weights.
std::vector<vec3> morphed(const std::vector<std::pair<std::string, float>>& weights) {
  std::vector<vec3> p = mesh().positions;
  for (const auto& [name, w] : weights) {
    const MorphTarget& t = mesh().morph_targets[std::size_t(target(name))];
    for (std::size_t v = 0; v < p.size(); ++v) p[v] += w * t.position_deltas[v];
  }
  return p;
}

// Which submesh each vertex belongs to (0 skin, 1 eyes, 2 teeth).
std::vector<int> vertex_submesh() {
  std::vector<int> s(mesh().vertex_count(), -1);
  for (std::size_t k = 0; k < mesh().submeshes.size(); ++k) {
    const Submesh& sm = mesh().submeshes[k];
    for (std::uint32_t i = sm.first_index; i < sm.first_index + sm.index_count; ++i) s[mesh().indices[i]] = int(k);
  }
  return s;
}

// The submesh of the first triangle a ray hits (Moller-Trumbore), or nothing.
std::optional<int> first_hit(const std::vector<vec3>& p, const vec3& origin, const vec3& dir) {
  float best = 1e9f;
  std::optional<int> hit;
  for (std::size_t k = 0; k < mesh().submeshes.size(); ++k) {
    const Submesh& sm = mesh().submeshes[k];
    for (std::uint32_t i = sm.first_index; i + 2 < sm.first_index + sm.index_count; i += 3) {
      const vec3 a = p[mesh().indices[i]], b = p[mesh().indices[i + 1]], c = p[mesh().indices[i + 2]];
      const vec3 e1 = b - a, e2 = c - a, h = glm::cross(dir, e2);
      const float det = glm::dot(e1, h);
      if (std::abs(det) < 1e-14f) continue;
      const vec3 s = origin - a;
      const float u = glm::dot(s, h) / det;
      if (u < 0.0f || u > 1.0f) continue;
      const vec3 q = glm::cross(s, e1);
      const float v = glm::dot(dir, q) / det;
      if (v < 0.0f || u + v > 1.0f) continue;
      const float t = glm::dot(e2, q) / det;
      if (t > 0.0f && t < best) best = t, hit = int(k);
    }
  }
  return hit;
}

TEST(Head, SkeletonMeshAndLandmarks) {
  const Asset& h = head();
  ASSERT_EQ(h.skeleton.joint_count(), 4u);
  for (const char* j : {"neck", "head", "eye_l", "eye_r"}) EXPECT_GE(h.skeleton.find(j), 0) << j;
  EXPECT_TRUE(h.validate().has_value());
  ASSERT_EQ(h.meshes.size(), 1u);
  ASSERT_EQ(mesh().submeshes.size(), 3u);
  EXPECT_EQ(mesh().morph_targets.size(), 30u);
  EXPECT_EQ(mesh().colors.size(), mesh().vertex_count());
  EXPECT_GT(mesh().triangle_count(), 40000u);
  EXPECT_FALSE(procedural::make_head({0}).has_value());
  EXPECT_FALSE(procedural::make_head({4}).has_value());

  // The eye joints sit at the eyeballs' centres, every eyeball vertex a radius from them.
  const HeadLandmarks l = procedural::head_landmarks();
  const std::vector<int> sub = vertex_submesh();
  for (std::size_t v = 0; v < mesh().vertex_count(); ++v) {
    if (sub[v] != 1) continue;
    const vec3& p = mesh().positions[v];
    const float d = glm::length(p - (p.x > 0 ? l.eye_l : l.eye_r));
    EXPECT_LE(d, l.eye_radius_m + 1e-5f);
    EXPECT_GE(d, l.eye_radius_m - 0.0007f);
  }
  // Bounds: about 19 cm across the ears, the crown at 28.5 cm, symmetric about x = 0.
  vec3 lo(1e9f), hi(-1e9f);
  for (const vec3& p : mesh().positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  EXPECT_NEAR(hi.y, l.top_y_m, 0.004f);
  EXPECT_NEAR(hi.x - lo.x, 0.18f, 0.02f);
  EXPECT_NEAR(hi.x + lo.x, 0.0f, 0.002f);
  EXPECT_NEAR(lo.y, 0.0f, 0.003f);  // the neck cut flat at y = 0
}

// Every submesh is closed and consistently wound: each directed edge once, its reverse once;
// the skin encloses a head-sized volume on the outside of its normals.
TEST(Head, MeshesAreClosedAndOutward) {
  for (std::size_t k = 0; k < mesh().submeshes.size(); ++k) {
    const Submesh& sm = mesh().submeshes[k];
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
    double volume = 0.0;
    for (std::uint32_t i = sm.first_index; i + 2 < sm.first_index + sm.index_count; i += 3) {
      const std::uint32_t t[3] = {mesh().indices[i], mesh().indices[i + 1], mesh().indices[i + 2]};
      for (int e = 0; e < 3; ++e) ++directed[{t[e], t[(e + 1) % 3]}];
      volume += glm::dot(mesh().positions[t[0]], glm::cross(mesh().positions[t[1]], mesh().positions[t[2]])) / 6.0;
    }
    int bad = 0;
    for (const auto& [edge, count] : directed) {
      const auto back = directed.find({edge.second, edge.first});
      if (count != 1 || back == directed.end() || back->second != 1) ++bad;
    }
    EXPECT_EQ(bad, 0) << "submesh " << k << " of " << directed.size() << " edges";
    EXPECT_GT(volume, 0.0) << "submesh " << k << " is wound inward";
    if (k == 0) {
      EXPECT_GT(volume, 0.003);  // litres: head and neck
      EXPECT_LT(volume, 0.008);
    }
  }
}

// At rest a ray into the middle of either eye meets the eyeball first; with blink_l the left
// one meets the lid and the right one still the eyeball; half shut, the pupil's top is covered.
TEST(Head, BlinkShutsTheLidsOverTheEye) {
  const HeadLandmarks l = procedural::head_landmarks();
  const vec3 dir(0, 0, -1);
  const std::vector<vec3> rest = mesh().positions, shut = morphed({{"blink_l", 1.0f}});
  for (const float dy : {-0.003f, 0.0f, 0.003f})
    for (const float dx : {-0.004f, 0.0f, 0.004f}) {
      const vec3 left = l.eye_l + vec3(dx, dy, 0.1f), right = l.eye_r + vec3(dx, dy, 0.1f);
      EXPECT_EQ(first_hit(rest, left, dir), std::optional<int>(1)) << dx << " " << dy;
      EXPECT_EQ(first_hit(shut, left, dir), std::optional<int>(0)) << "shut, ray at " << dx << " " << dy;
      EXPECT_EQ(first_hit(shut, right, dir), std::optional<int>(1)) << dx << " " << dy;
    }
}

// A blink turns each lid as a whole and stretches the skin beyond it. No skin triangle round the
// eyes stretches to more than 2.5 times its area (a lid gathered onto its line stretched the skin
// above it 5.6 times, drawing streaks), and away from the corners (whose skin is gathered
// towards the line) none is squeezed under half its area or tilts by twice what the lid turns
// (gathered, the lids tilted by up to 110 degrees and kept 2% of their area).
TEST(Head, BlinkStretchesTheSkinWithoutCrushingOrFolding) {
  const HeadLandmarks l = procedural::head_landmarks();
  const std::vector<vec3>& rest = mesh().positions;
  const Submesh& skin = mesh().submeshes[0];
  for (const float w : {0.5f, 1.0f}) {
    const std::vector<vec3> shut = morphed({{"blink_l", w}, {"blink_r", w}});
    float largest = 0.0f, smallest_middle = 1e9f, tilt_middle = 0.0f;
    int moved = 0;
    for (std::uint32_t i = skin.first_index; i + 2 < skin.first_index + skin.index_count; i += 3) {
      const std::uint32_t a = mesh().indices[i], b = mesh().indices[i + 1], c = mesh().indices[i + 2];
      if (glm::length(shut[a] - rest[a]) + glm::length(shut[b] - rest[b]) + glm::length(shut[c] - rest[c]) < 1e-4f) continue;
      const vec3 centre = (rest[a] + rest[b] + rest[c]) / 3.0f;
      const vec3 eye = glm::length(centre - l.eye_l) < glm::length(centre - l.eye_r) ? l.eye_l : l.eye_r;
      ++moved;
      const vec3 n0 = glm::cross(rest[b] - rest[a], rest[c] - rest[a]), n1 = glm::cross(shut[b] - shut[a], shut[c] - shut[a]);
      const float ratio = glm::length(n1) / glm::length(n0);
      largest = std::max(largest, ratio);
      if (std::abs(centre.x - eye.x) > 0.007f) continue;
      smallest_middle = std::min(smallest_middle, ratio);
      tilt_middle = std::max(tilt_middle, std::acos(std::clamp(glm::dot(glm::normalize(n0), glm::normalize(n1)), -1.0f, 1.0f)));
    }
    EXPECT_GT(moved, 1000) << w;
    EXPECT_LT(largest, 2.5f) << w;
    EXPECT_GT(smallest_middle, 0.5f) << w;
    EXPECT_LT(glm::degrees(tilt_middle), 50.0f) << w;  // the lids turn by up to 25 degrees
  }
}

// The lids turn about the eye's centre: at any weight of the lid targets no skin near the
// eye comes inside the eyeball (at partial weights a lid point moves on the chord of its turn,
// a little nearer the centre than at either end).
TEST(Head, LidsStayOutsideTheEyeball) {
  const HeadLandmarks l = procedural::head_landmarks();
  const std::vector<int> sub = vertex_submesh();
  for (const char* name : {"blink_l", "eye_wide_l", "squint_l"})
    for (const float w : {0.25f, 0.5f, 0.75f, 1.0f}) {
      const std::vector<vec3> p = morphed({{name, w}});
      float nearest = 1e9f;
      for (std::size_t v = 0; v < p.size(); ++v)
        if (sub[v] == 0 && glm::length(mesh().positions[v] - l.eye_l) < 0.025f) nearest = std::min(nearest, glm::length(p[v] - l.eye_l));
      EXPECT_GT(nearest, l.eye_radius_m + 0.0002f) << name << " at " << w;
    }
}

// The jaw turns the chin down about the hinge, the lower teeth with it; the forehead and the
// upper teeth stay.
TEST(Head, JawOpenTurnsTheLowerFace) {
  const HeadLandmarks l = procedural::head_landmarks();
  const std::vector<int> sub = vertex_submesh();
  const std::vector<vec3> open = morphed({{"jaw_open", 1.0f}});
  // The chin: the most forward skin vertex low on the face.
  std::size_t chin = 0;
  for (std::size_t v = 0; v < open.size(); ++v)
    if (sub[v] == 0 && mesh().positions[v].y < l.mouth.y - 0.03f && mesh().positions[v].z > mesh().positions[chin].z) chin = v;
  EXPECT_LT(open[chin].y - mesh().positions[chin].y, -0.015f);
  EXPECT_NEAR(glm::length(open[chin] - l.jaw_hinge), glm::length(mesh().positions[chin] - l.jaw_hinge), 1e-4f);
  // The lower teeth and the tongue turn with the jaw (on circles about the hinge), the upper
  // teeth stay.
  int moved = 0, upper_teeth = 0;
  for (std::size_t v = 0; v < open.size(); ++v) {
    const vec3& p = mesh().positions[v];
    if (sub[v] == 0 && p.y > 0.2f) {
      EXPECT_EQ(open[v], p);
    }
    if (sub[v] != 2) continue;
    if (open[v] == p) {
      ++upper_teeth;
    } else {
      ++moved;
      EXPECT_NEAR(glm::length(open[v] - l.jaw_hinge), glm::length(p - l.jaw_hinge), 1e-5f);
      EXPECT_LT(open[v].y, p.y - 0.01f);
    }
  }
  EXPECT_GT(upper_teeth, 0);
  EXPECT_GT(moved, upper_teeth);
  // The lips apart in the middle: pressed closes the rest gap, the jaw opens it by centimetres.
  auto lip_gap = [&](const std::vector<vec3>& p) {
    float top = 1e9f, bottom = -1e9f;
    for (std::size_t v = 0; v < p.size(); ++v) {
      const vec3& r = mesh().positions[v];
      if (sub[v] != 0 || std::abs(r.x) > 0.002f || r.z < l.mouth.z - 0.012f) continue;
      if (r.y > l.mouth.y && r.y < l.mouth.y + 0.012f) top = std::min(top, p[v].y);
      if (r.y <= l.mouth.y && r.y > l.mouth.y - 0.012f) bottom = std::max(bottom, p[v].y);
    }
    return top - bottom;
  };
  EXPECT_GT(lip_gap(mesh().positions), 0.002f);
  EXPECT_LT(lip_gap(morphed({{"lips_pressed", 1.0f}})), 0.0005f);
  EXPECT_GT(lip_gap(open), 0.02f);
}

// Inside the mouth, behind the lips, the jaw's turn is spread over the cavity's walls rather than
// cut at the lips' parting: no edge there stretches to a sliver (split sharply, the walls' edges
// that crossed it stretched 17 times and showed as streaks).
TEST(Head, JawOpenStretchesTheMouthsInsideEvenly) {
  const HeadLandmarks l = procedural::head_landmarks();
  const std::vector<int> sub = vertex_submesh();
  const std::vector<vec3> open = morphed({{"jaw_open", 1.0f}});
  const SkinnedMesh& m = mesh();
  float worst = 0.0f;
  int edges = 0;
  for (std::uint32_t t = m.submeshes[0].first_index; t + 2 < m.submeshes[0].first_index + m.submeshes[0].index_count; t += 3)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = m.indices[t + std::uint32_t(k)], b = m.indices[t + std::uint32_t((k + 1) % 3)];
      const vec3 mid = 0.5f * (m.positions[a] + m.positions[b]);
      // The cavity behind the lips: in the mouth's opening, deeper than the lips' inner edge.
      if (sub[a] != 0 || std::abs(mid.x) > 0.03f || std::abs(mid.y - l.mouth.y) > 0.014f || mid.z > 0.066f || mid.z < 0.03f) continue;
      const float rest = glm::length(m.positions[a] - m.positions[b]);
      if (rest < 1e-5f) continue;
      ++edges;
      worst = std::max(worst, glm::length(open[a] - open[b]) / rest);
    }
  std::printf("[ head     ] jaw open: %d edges inside the mouth, the most stretched %.2f times\n", edges, worst);
  EXPECT_GT(edges, 500);
  EXPECT_LT(worst, 4.0f);
}

// Left and right targets mirror each other and stay on their side: the centre and the total
// of each offset field over the surface (weighted by vertex area, so the two sides' different
// triangulations do not count); the look targets turn only their eyeball, by the angles the
// face controls use.
TEST(Head, SidedTargetsMirrorAndLooksTurnTheEyes) {
  std::vector<float> area(mesh().vertex_count(), 0.0f);
  for (std::size_t i = 0; i + 2 < mesh().indices.size(); i += 3) {
    const vec3 a = mesh().positions[mesh().indices[i]], b = mesh().positions[mesh().indices[i + 1]], c = mesh().positions[mesh().indices[i + 2]];
    const float third = glm::length(glm::cross(b - a, c - a)) / 6.0f;
    for (int k = 0; k < 3; ++k) area[mesh().indices[i + std::size_t(k)]] += third;
  }
  auto centre = [&](const std::string& name, float& total) {
    const MorphTarget& t = mesh().morph_targets[std::size_t(target(name))];
    vec3 c(0.0f);
    total = 0.0f;
    for (std::size_t v = 0; v < t.position_deltas.size(); ++v) {
      const float m = glm::length(t.position_deltas[v]) * area[v];
      c += m * mesh().positions[v], total += m;
    }
    return total > 0.0f ? c / total : c;
  };
  for (const char* side : {"smile", "frown", "brow_outer_up", "brow_down", "eye_wide", "squint", "blink"}) {
    float left_total = 0, right_total = 0;
    const vec3 left = centre(std::string(side) + "_l", left_total), right = centre(std::string(side) + "_r", right_total);
    EXPECT_GT(left.x, 0.005f) << side;
    EXPECT_NEAR(left.x, -right.x, 0.001f) << side;
    EXPECT_NEAR(left.y, right.y, 0.001f) << side;
    EXPECT_NEAR(left_total, right_total, 0.06f * left_total) << side;  // the lids' rims are triangulated a little differently
  }
  const HeadLandmarks l = procedural::head_landmarks();
  const std::vector<int> sub = vertex_submesh();
  // The pupil's centre: the eyeball vertex furthest along +z.
  std::size_t pupil_l = 0;
  for (std::size_t v = 0; v < sub.size(); ++v)
    if (sub[v] == 1 && mesh().positions[v].x > 0 && mesh().positions[v].z > mesh().positions[pupil_l].z) pupil_l = v;
  const struct { const char* name; vec3 axis; float deg; } looks[] = {
      {"look_up_l", {0, 1, 0}, 25.0f}, {"look_down_l", {0, -1, 0}, 30.0f}, {"look_left_l", {1, 0, 0}, 35.0f}, {"look_right_l", {-1, 0, 0}, 35.0f}};
  for (const auto& look : looks) {
    const std::vector<vec3> p = morphed({{look.name, 1.0f}});
    const vec3 gaze = glm::normalize(p[pupil_l] - l.eye_l);
    EXPECT_NEAR(glm::degrees(std::asin(glm::dot(gaze, look.axis))), look.deg, 0.5f) << look.name;
    for (std::size_t v = 0; v < p.size(); ++v) {
      if (sub[v] == 1 && mesh().positions[v].x > 0)
        EXPECT_NEAR(glm::length(p[v] - l.eye_l), glm::length(mesh().positions[v] - l.eye_l), 1e-5f);
      else
        EXPECT_EQ(p[v], mesh().positions[v]) << look.name << " moved a vertex that is not the left eye";
    }
  }
}

// tongue_up curls the tongue's tip up toward the palate (about a centimetre) inside the mouth,
// its back staying, and moves nothing else.
TEST(Head, TongueUpCurlsTheTip) {
  const HeadLandmarks l = procedural::head_landmarks();
  const std::vector<int> sub = vertex_submesh();
  const std::vector<vec3> up = morphed({{"tongue_up", 1.0f}});
  std::size_t tip = 0;
  bool found = false;
  for (std::size_t v = 0; v < up.size(); ++v) {
    const vec3& p = mesh().positions[v];
    if (up[v] == p) continue;
    EXPECT_EQ(sub[v], 2) << "tongue_up moved a vertex that is not the tongue's";
    if (!found || p.z > mesh().positions[tip].z) tip = v, found = true;
    EXPECT_LT(up[v].y, l.mouth.y + 0.014f);  // under the mouth's roof
    EXPECT_LT(up[v].z, l.mouth.z - 0.015f);  // behind the teeth
  }
  ASSERT_TRUE(found);
  EXPECT_GT(up[tip].y - mesh().positions[tip].y, 0.008f);
}

// Normals plus their target offsets stay unit length.
TEST(Head, TargetNormalsStayUnit) {
  for (const MorphTarget& t : mesh().morph_targets) {
    ASSERT_EQ(t.normal_deltas.size(), mesh().vertex_count()) << t.name;
    float worst = 0.0f;
    for (std::size_t v = 0; v < mesh().vertex_count(); ++v)
      worst = std::max(worst, std::abs(glm::length(mesh().normals[v] + t.normal_deltas[v]) - 1.0f));
    EXPECT_LT(worst, 1e-3f) << t.name;
  }
}

}  // namespace
}  // namespace anima

namespace anima {
namespace {

// The skin vertex nearest (x, y) among those facing the front (the face, not the back of the head).
std::uint32_t front_vertex(float x, float y) {
  const std::vector<int> part = vertex_submesh();
  std::uint32_t best = 0;
  float best_d = 1e9f;
  for (std::uint32_t v = 0; v < mesh().vertex_count(); ++v) {
    const vec3& p = mesh().positions[v];
    if (part[v] != 0 || mesh().normals[v].z < 0.5f) continue;
    const float d = glm::length(vec2(p.x - x, p.y - y));
    if (d < best_d) best_d = d, best = v;
  }
  return best;
}

TEST(Head, WrinkleMapMasksAndDrivers) {
  // The map: the skin's alone; tangent-space normals, mirrored left to right as the creases are;
  // flat away from them, tilted on them.
  ASSERT_EQ(head().images.size(), 1u);
  EXPECT_EQ(head().materials.at(0).wrinkle_image, 0);
  EXPECT_EQ(head().materials.at(1).wrinkle_image, -1);
  EXPECT_EQ(head().materials.at(2).wrinkle_image, -1);
  const Image& map = head().images[0];
  ASSERT_EQ(map.width, 512);
  ASSERT_EQ(map.height, 512);
  ASSERT_EQ(mesh().uvs.size(), mesh().vertex_count());
  auto texel = [&](vec2 uv) {
    const int c = std::clamp(int(uv.x * float(map.width)), 0, map.width - 1), r = std::clamp(int(uv.y * float(map.height)), 0, map.height - 1);
    const std::uint8_t* px = &map.rgba8[(std::size_t(r) * std::size_t(map.width) + std::size_t(c)) * 4];
    return vec3(px[0], px[1], px[2]) / 255.0f * 2.0f - 1.0f;
  };
  int asymmetric = 0;
  float steepest_forehead = 0.0f;
  for (int r = 0; r < map.height; ++r)
    for (int c = 0; c < map.width; ++c) {
      const std::uint8_t* a = &map.rgba8[(std::size_t(r) * 512 + std::size_t(c)) * 4];
      const std::uint8_t* b = &map.rgba8[(std::size_t(r) * 512 + std::size_t(511 - c)) * 4];
      if (std::abs(int(a[0]) + int(b[0]) - 255) > 2 || std::abs(int(a[1]) - int(b[1])) > 1 || std::abs(int(a[2]) - int(b[2])) > 1) ++asymmetric;
    }
  EXPECT_EQ(asymmetric, 0);
  // The forehead lines lie on the forehead: somewhere between brows and hairline over the left
  // brow the map tilts by more than 15 degrees.
  for (float y = 0.193f; y < 0.214f; y += 0.0002f) {
    const vec3 n = texel(mesh().uvs[front_vertex(0.028f, y)]);
    steepest_forehead = std::max(steepest_forehead, glm::degrees(std::acos(std::clamp(n.z / glm::length(n), -1.0f, 1.0f))));
  }
  EXPECT_GT(steepest_forehead, 15.0f);
  for (const vec2 flat : {vec2(0.0f, 0.075f), vec2(0.05f, 0.135f), vec2(0.0f, 0.15f)}) {  // chin, cheek, the nose's ridge
    const vec3 n = texel(mesh().uvs[front_vertex(flat.x, flat.y)]);
    EXPECT_LT(glm::length(vec2(n)), 0.02f) << flat.x << ", " << flat.y;
  }

  // The masks: one region each where its lines are, nothing elsewhere or off the skin.
  const std::vector<vec4> masks = procedural::head_wrinkle_masks(mesh());
  ASSERT_EQ(masks.size(), mesh().vertex_count());
  auto mask_at = [&](float x, float y) { return masks[front_vertex(x, y)]; };
  const vec4 forehead = mask_at(0.028f, 0.203f), between = mask_at(0.0f, 0.185f), crow_l = mask_at(0.055f, 0.163f), crow_r = mask_at(-0.055f, 0.163f),
             fold_l = mask_at(0.032f, 0.11f), chin = mask_at(0.0f, 0.075f);
  EXPECT_GT(forehead[0], 0.9f);
  EXPECT_EQ(forehead[1] + forehead[2] + forehead[3], 0.0f);
  EXPECT_GT(between[1], 0.9f);
  EXPECT_EQ(between[0] + between[2] + between[3], 0.0f);
  EXPECT_GT(crow_l[2], 0.5f);
  EXPECT_EQ(crow_l[3], 0.0f);
  EXPECT_GT(crow_r[3], 0.5f);
  EXPECT_EQ(crow_r[2], 0.0f);
  EXPECT_GT(fold_l[2], 0.5f);
  EXPECT_EQ(chin, vec4(0.0f));
  const std::vector<int> part = vertex_submesh();
  float off_skin = 0.0f;
  for (std::size_t v = 0; v < masks.size(); ++v)
    if (part[v] != 0) off_skin = std::max({off_skin, masks[v].x, masks[v].y, masks[v].z, masks[v].w});
  EXPECT_EQ(off_skin, 0.0f);

  // The drivers: each region from its expression's morph target.
  const auto drivers = procedural::head_wrinkle_drivers();
  std::vector<float> weights(mesh().morph_targets.size(), 0.0f);
  weights[std::size_t(target("brow_inner_up"))] = 0.5f;
  weights[std::size_t(target("smile_r"))] = 1.0f;
  weights[std::size_t(target("brow_down_l"))] = 0.4f;
  std::array<float, 4> w{};
  ASSERT_TRUE(skin::wrinkle_weights(drivers, mesh(), weights, head().skeleton, {}, w));
  EXPECT_FLOAT_EQ(w[0], 0.5f);
  EXPECT_FLOAT_EQ(w[1], 0.5f);  // lowered brows crease sooner (scale 1.25)
  EXPECT_FLOAT_EQ(w[2], 0.0f);
  EXPECT_FLOAT_EQ(w[3], 1.0f);
}

}  // namespace
}  // namespace anima
