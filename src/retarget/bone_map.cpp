// Finding a skeleton's humanoid bones: by name (override, then tables), then by hierarchy.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "anima/retarget/retarget.h"
#include "anima/skeleton/skeleton.h"
#include "detail.h"

namespace anima::retarget {

namespace {

constexpr const char* kBoneNames[kBoneCount] = {
    "hips",        "spine",       "chest",       "neck",        "head",        "shoulder_l",  "upper_arm_l",
    "lower_arm_l", "hand_l",      "shoulder_r",  "upper_arm_r", "lower_arm_r", "hand_r",      "upper_leg_l",
    "lower_leg_l", "foot_l",      "toe_l",       "upper_leg_r", "lower_leg_r", "foot_r",      "toe_r"};

// Lower case, letters and digits only, without the rigs' prefixes ("mixamorig:", "Bip01 ").
std::string normalized(std::string_view name) {
  std::string s;
  for (char c : name)
    if (std::isalnum(static_cast<unsigned char>(c))) s += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* prefix : {"mixamorig", "bip001", "bip01"})
    if (s.rfind(prefix, 0) == 0 && s.size() > std::string(prefix).size()) s = s.substr(std::string(prefix).size());
  return s;
}

// Candidate names per bone, normalized; for the sides "{L}" is "left" / "right" and "{l}" "l" / "r".
struct Candidates {
  Bone bone;
  std::vector<const char*> names;
};
const std::vector<Candidates>& tables() {
  static const std::vector<Candidates> t = {
      {Bone::kHips, {"hips", "hip", "pelvis"}},
      {Bone::kHead, {"head"}},
      {Bone::kShoulderL, {"{L}shoulder", "{l}clavicle", "shoulder{l}", "clavicle{l}", "{L}clavicle"}},
      {Bone::kUpperArmL, {"{L}arm", "{L}upperarm", "{l}upperarm", "upperarm{l}", "arm{l}"}},
      {Bone::kLowerArmL, {"{L}forearm", "{L}lowerarm", "{l}forearm", "lowerarm{l}", "forearm{l}"}},
      {Bone::kHandL, {"{L}hand", "{l}hand", "hand{l}"}},
      {Bone::kUpperLegL, {"{L}upleg", "{L}upperleg", "{L}thigh", "{l}thigh", "upperleg{l}", "thigh{l}"}},
      {Bone::kLowerLegL, {"{L}leg", "{L}lowerleg", "{L}calf", "{l}calf", "{L}shin", "lowerleg{l}", "calf{l}", "shin{l}"}},
      {Bone::kFootL, {"{L}foot", "{l}foot", "foot{l}", "{L}ankle", "ankle{l}"}},
      {Bone::kToeL, {"{L}toebase", "{L}toe", "{L}toes", "{L}footthumb1", "{l}toe0", "{l}toe", "toe{l}", "toes{l}", "{L}toe0"}},
  };
  return t;
}

Bone mirrored(Bone b) {
  switch (b) {
    case Bone::kShoulderL: return Bone::kShoulderR;
    case Bone::kUpperArmL: return Bone::kUpperArmR;
    case Bone::kLowerArmL: return Bone::kLowerArmR;
    case Bone::kHandL: return Bone::kHandR;
    case Bone::kUpperLegL: return Bone::kUpperLegR;
    case Bone::kLowerLegL: return Bone::kLowerLegR;
    case Bone::kFootL: return Bone::kFootR;
    case Bone::kToeL: return Bone::kToeR;
    default: return b;
  }
}

std::string with_side(const char* pattern, bool right) {
  std::string s(pattern);
  for (auto [key, value] : {std::pair{"{L}", right ? "right" : "left"}, std::pair{"{l}", right ? "r" : "l"}}) {
    for (std::size_t at = s.find(key); at != std::string::npos; at = s.find(key)) s.replace(at, 3, value);
  }
  return s;
}

bool is_ancestor(const Skeleton& sk, int a, int j) {
  for (int p = j; p >= 0; p = sk.parent(static_cast<std::size_t>(p)))
    if (p == a) return true;
  return false;
}

int common_ancestor(const Skeleton& sk, int a, int b) {
  for (int p = a; p >= 0; p = sk.parent(static_cast<std::size_t>(p)))
    if (is_ancestor(sk, p, b)) return p;
  return -1;
}

// Joints from below `top` (exclusive) down to `bottom` (inclusive), top first.
std::vector<int> chain(const Skeleton& sk, int top, int bottom) {
  std::vector<int> c;
  for (int p = bottom; p >= 0 && p != top; p = sk.parent(static_cast<std::size_t>(p))) c.push_back(p);
  std::reverse(c.begin(), c.end());
  return c;
}

// In a limb chain, the start of the two adjacent longest segments (upper bone, lower bone): their
// joints are c[i] (upper), c[i + 1] (lower), c[i + 2] (the end: hand, foot).
std::optional<std::size_t> limb_start(const std::vector<int>& c, const std::vector<vec3>& p) {
  if (c.size() < 3) return std::nullopt;
  std::size_t best = 0;
  float best_len = -1.0f;
  for (std::size_t i = 0; i + 2 < c.size(); ++i) {
    const float len = glm::length(p[static_cast<std::size_t>(c[i + 1])] - p[static_cast<std::size_t>(c[i])]) +
                      glm::length(p[static_cast<std::size_t>(c[i + 2])] - p[static_cast<std::size_t>(c[i + 1])]);
    if (len > best_len + 1e-6f) best_len = len, best = i;
  }
  return best;
}

}  // namespace

const char* to_string(Bone b) { return b < Bone::kCount ? kBoneNames[static_cast<std::size_t>(b)] : "?"; }

namespace detail {

std::vector<vec3> rest_positions(const Skeleton& sk) {
  std::vector<mat4> m(sk.joint_count());
  (void)skeleton::local_to_model(sk, sk.rest_pose(), m);
  std::vector<vec3> p(m.size());
  for (std::size_t j = 0; j < m.size(); ++j) p[j] = vec3(m[j][3]);
  return p;
}

vec3 facing(const Skeleton& sk, const BoneMap& map) {
  const std::vector<vec3> p = rest_positions(sk);
  vec3 f(0.0f);
  for (auto [foot, toe] : {std::pair{Bone::kFootL, Bone::kToeL}, std::pair{Bone::kFootR, Bone::kToeR}})
    if (map[foot] >= 0 && map[toe] >= 0) f += p[static_cast<std::size_t>(map[toe])] - p[static_cast<std::size_t>(map[foot])];
  f.y = 0.0f;
  return glm::length(f) > 1e-6f ? glm::normalize(f) : vec3(0.0f, 0.0f, 1.0f);
}

}  // namespace detail

Result<BoneMap> map_bones(const Skeleton& sk, const NameOverrides& overrides) {
  BoneMap m;
  const std::size_t n = sk.joint_count();
  if (n == 0) return make_error("an empty skeleton", "retarget::map_bones");
  // 1. The map file's names.
  for (const auto& [bone, joint] : overrides) {
    std::size_t b = 0;
    while (b < kBoneCount && bone != kBoneNames[b]) ++b;
    if (b == kBoneCount) return make_error("unknown bone '" + bone + "' (hips, spine, chest, neck, head, upper_arm_l, ...)", bone);
    const int j = sk.find(joint);
    if (j < 0) return make_error("no joint '" + joint + "'", bone);
    m.joint[b] = j, m.found_by[b] = "map";
  }
  // 2. The tables.
  std::vector<std::string> names(n);
  for (std::size_t j = 0; j < n; ++j) names[j] = normalized(sk.name(j));
  auto find = [&](const std::string& want) -> int {
    for (std::size_t j = 0; j < n; ++j)
      if (names[j] == want) return static_cast<int>(j);
    return -1;
  };
  for (const Candidates& c : tables())
    for (bool right : {false, true}) {
      const Bone bone = right ? mirrored(c.bone) : c.bone;
      if (right && bone == c.bone) continue;  // hips, head: no sides
      const std::size_t b = static_cast<std::size_t>(bone);
      if (m.joint[b] >= 0) continue;
      for (const char* pattern : c.names)
        if (const int j = find(with_side(pattern, right)); j >= 0) {
          m.joint[b] = j, m.found_by[b] = "names";
          break;
        }
    }
  // 3. The hierarchy, for what names did not find: legs (the two chains ending lowest), head
  // (the highest end), arms (the widest ends), then spine, chest and neck between them.
  const std::vector<vec3> p = detail::rest_positions(sk);
  float lo = 1e30f, hi = -1e30f;
  for (const vec3& q : p) lo = std::min(lo, q.y), hi = std::max(hi, q.y);
  const float height = hi - lo;
  if (!(height > 0.0f)) return make_error("the rest pose has no height: not a humanoid", "retarget::map_bones");
  std::vector<int> leaves;
  for (std::size_t j = 0; j < n; ++j) {
    bool leaf = true;
    for (std::size_t k = j + 1; k < n && leaf; ++k) leaf = sk.parent(k) != static_cast<int>(j);
    if (leaf) leaves.push_back(static_cast<int>(j));
  }
  auto by_y = leaves;
  std::sort(by_y.begin(), by_y.end(), [&](int a, int b) { return p[static_cast<std::size_t>(a)].y < p[static_cast<std::size_t>(b)].y; });
  int foot_a = -1, foot_b = -1, legs_top = -1;
  for (std::size_t i = 0; i < by_y.size() && foot_b < 0; ++i)
    for (std::size_t k = i + 1; k < by_y.size(); ++k) {
      const int lca = common_ancestor(sk, by_y[i], by_y[k]);
      if (lca >= 0 && p[static_cast<std::size_t>(lca)].y > lo + 0.35f * height) {
        foot_a = by_y[i], foot_b = by_y[k], legs_top = lca;
        break;
      }
    }
  if (legs_top < 0) return make_error("no two legs found (two chains ending low, joined above the knees)", "retarget::map_bones");
  auto set = [&](Bone b, int j) {
    const std::size_t i = static_cast<std::size_t>(b);
    if (m.joint[i] < 0 && j >= 0) m.joint[i] = j, m.found_by[i] = "hierarchy";
  };
  set(Bone::kHips, legs_top);
  // Facing from the feet (toes forward), so sides can be told: left = up x forward.
  vec3 fwd(0.0f);
  std::array<std::vector<int>, 2> legs{chain(sk, legs_top, foot_a), chain(sk, legs_top, foot_b)};
  std::array<std::optional<std::size_t>, 2> leg_start{limb_start(legs[0], p), limb_start(legs[1], p)};
  for (std::size_t i = 0; i < 2; ++i)
    if (leg_start[i]) {
      const int foot = legs[i][*leg_start[i] + 2];
      fwd += p[static_cast<std::size_t>(legs[i].back())] - p[static_cast<std::size_t>(foot)];  // toe ahead of the ankle
    }
  fwd.y = 0.0f;
  fwd = glm::length(fwd) > 1e-6f ? glm::normalize(fwd) : vec3(0.0f, 0.0f, 1.0f);
  const vec3 left = glm::cross(vec3(0.0f, 1.0f, 0.0f), fwd);
  const vec3 centre = p[static_cast<std::size_t>(legs_top)];
  for (std::size_t i = 0; i < 2; ++i) {
    if (!leg_start[i]) continue;
    const std::vector<int>& c = legs[i];
    const std::size_t s = *leg_start[i];
    const bool is_left = glm::dot(p[static_cast<std::size_t>(c[s])] - centre, left) > 0.0f;
    set(is_left ? Bone::kUpperLegL : Bone::kUpperLegR, c[s]);
    set(is_left ? Bone::kLowerLegL : Bone::kLowerLegR, c[s + 1]);
    set(is_left ? Bone::kFootL : Bone::kFootR, c[s + 2]);
    if (s + 3 < c.size()) set(is_left ? Bone::kToeL : Bone::kToeR, c[s + 3]);
  }
  // Head: the highest end; its parent when that is not where the arms join.
  const int top_leaf = by_y.back();
  // Arms: the ends furthest out sideways (not legs, not the head's), one each side.
  int arm[2] = {-1, -1};
  float reach[2] = {0.0f, 0.0f};
  for (int leaf : leaves) {
    bool in_leg = false;
    for (const std::vector<int>& leg : legs) in_leg = in_leg || (!leg.empty() && is_ancestor(sk, leg.front(), leaf));
    if (in_leg) continue;
    const float side = glm::dot(p[static_cast<std::size_t>(leaf)] - centre, left);
    const int k = side > 0.0f ? 0 : 1;
    if (std::abs(side) > reach[k] && p[static_cast<std::size_t>(leaf)].y > lo + 0.4f * height) reach[k] = std::abs(side), arm[k] = leaf;
  }
  int chest = -1;
  if (arm[0] >= 0 && arm[1] >= 0) {
    chest = common_ancestor(sk, arm[0], arm[1]);
    for (int k = 0; k < 2; ++k) {
      const std::vector<int> c = chain(sk, chest, arm[k]);
      const auto s = limb_start(c, p);
      if (!s) continue;
      const bool l = k == 0;
      if (*s > 0) set(l ? Bone::kShoulderL : Bone::kShoulderR, c[*s - 1]);
      set(l ? Bone::kUpperArmL : Bone::kUpperArmR, c[*s]);
      set(l ? Bone::kLowerArmL : Bone::kLowerArmR, c[*s + 1]);
      set(l ? Bone::kHandL : Bone::kHandR, c[*s + 2]);
    }
  }
  if (chest < 0 && m[Bone::kUpperArmL] >= 0 && m[Bone::kUpperArmR] >= 0) chest = common_ancestor(sk, m[Bone::kUpperArmL], m[Bone::kUpperArmR]);
  const int head_parent = sk.parent(static_cast<std::size_t>(top_leaf));
  set(Bone::kHead, head_parent >= 0 && head_parent != chest ? head_parent : top_leaf);
  if (chest >= 0) {
    set(Bone::kChest, chest);
    const int hips = m[Bone::kHips];
    const std::vector<int> up = chain(sk, hips, chest);  // hips (exclusive) .. chest
    if (up.size() >= 2) set(Bone::kSpine, up.front());
    const int head = m[Bone::kHead];
    if (head >= 0 && is_ancestor(sk, chest, head)) {
      const std::vector<int> neck = chain(sk, chest, head);
      if (neck.size() >= 2) set(Bone::kNeck, neck.front());
    }
  }
  for (Bone b : {Bone::kHips, Bone::kHead, Bone::kUpperLegL, Bone::kLowerLegL, Bone::kFootL, Bone::kUpperLegR, Bone::kLowerLegR, Bone::kFootR})
    if (m[b] < 0) return make_error(std::string("no ") + to_string(b) + " found by name or hierarchy: not a humanoid", "retarget::map_bones");
  return m;
}

}  // namespace anima::retarget
