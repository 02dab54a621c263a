// The procedural head's wrinkle map (head.h): creases drawn as grooves of a height field over the
// face, seen from the front (the UVs are that planar projection), and turned into a tangent-space
// normal map. Each crease belongs to one region; the masks keep the regions apart on the mesh so
// that raised brows line the forehead without drawing the smile folds.
#include <algorithm>
#include <cmath>
#include <vector>

#include "anima/procedural/head.h"
#include "head_wrinkles.h"

namespace anima::procedural {
using namespace detail;
namespace {

float smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

// A crease: a quadratic curve a -> b bending towards c, a groove `depth` deep (metres) with a
// Gaussian profile of `width` (its sigma), fading in and out over the first and last quarter.
struct Crease {
  vec2 a, c, b;
  float depth, width;
  int region;
};

// The head's left side (+x) where paired; mirrored for the right.
std::vector<Crease> creases() {
  std::vector<Crease> out;
  // Forehead lines (raised brows): three over each brow, arched like it and parting over the
  // nose; the forehead is short (brows to hairline about 2.5 cm), the upper lines fainter.
  for (const float s : {1.0f, -1.0f})
    for (int i = 0; i < 3; ++i) {
      const float y = 0.1985f + 0.0055f * float(i), d = 0.0005f - 0.0001f * float(i);
      out.push_back({{s * 0.003f, y - 0.0025f}, {s * 0.028f, y + 0.0045f}, {s * (0.048f - 0.003f * float(i)), y - 0.0025f}, d, 0.0007f, kWrinkleForehead});
    }
  // Frown lines between the brows (lowered brows): two short near-vertical ones, leaning out at
  // the top, and one across the nose's bridge.
  out.push_back({{0.0042f, 0.1795f}, {0.0048f, 0.1885f}, {0.0068f, 0.1975f}, 0.0005f, 0.0006f, kWrinkleBrows});
  out.push_back({{-0.0042f, 0.1795f}, {-0.0048f, 0.1885f}, {-0.0068f, 0.1975f}, 0.0005f, 0.0006f, kWrinkleBrows});
  out.push_back({{-0.007f, 0.1745f}, {0.0f, 0.1730f}, {0.007f, 0.1745f}, 0.0003f, 0.0006f, kWrinkleBrows});
  // Smiles: crow's feet fanning out from the eye's outer corner, and the fold from the nose's
  // wing down past the corner of the mouth.
  for (const float s : {1.0f, -1.0f}) {
    const int region = s > 0 ? kWrinkleSmileL : kWrinkleSmileR;
    const vec2 corner(0.0485f, 0.1635f);
    for (const float deg : {28.0f, 8.0f, -12.0f, -32.0f}) {
      const float r = glm::radians(deg), length = 0.012f - 0.00004f * std::abs(deg);
      const vec2 dir(std::cos(r), std::sin(r));
      const vec2 a = corner + 0.003f * dir, b = corner + (0.003f + length) * dir;
      out.push_back({{s * a.x, a.y}, {s * 0.5f * (a.x + b.x), 0.5f * (a.y + b.y)}, {s * b.x, b.y}, 0.0004f, 0.0006f, region});
    }
    out.push_back({{s * 0.0185f, 0.1290f}, {s * 0.0350f, 0.1190f}, {s * 0.0340f, 0.0880f}, 0.0012f, 0.0021f, region});
  }
  return out;
}

// The height of the skin at (x, y) (metres, the planar projection): the sum of the grooves.
struct HeightField {
  struct Sampled {
    std::vector<vec2> points;  // along the curve
    vec2 lo, hi;               // the bounds, widened by the groove's reach
    float depth, width;
    int region;
  };
  std::vector<Sampled> lines;
  explicit HeightField(const std::vector<Crease>& cs) {
    constexpr int kSteps = 32;
    for (const Crease& c : cs) {
      Sampled s{{}, vec2(1e9f), vec2(-1e9f), c.depth, c.width, c.region};
      for (int k = 0; k <= kSteps; ++k) {
        const float t = float(k) / kSteps;
        const vec2 p = (1 - t) * (1 - t) * c.a + 2 * (1 - t) * t * c.c + t * t * c.b;
        s.points.push_back(p);
        s.lo = glm::min(s.lo, p);
        s.hi = glm::max(s.hi, p);
      }
      s.lo -= vec2(4.0f * c.width);
      s.hi += vec2(4.0f * c.width);
      lines.push_back(std::move(s));
    }
  }
  float at(vec2 q) const {
    float h = 0.0f;
    for (const Sampled& s : lines) {
      if (q.x < s.lo.x || q.y < s.lo.y || q.x > s.hi.x || q.y > s.hi.y) continue;
      // The nearest point of the polyline, and how far along it lies (0..1).
      float best = 1e9f, along = 0.0f;
      const auto n = s.points.size();
      for (std::size_t k = 0; k + 1 < n; ++k) {
        const vec2 a = s.points[k], d = s.points[k + 1] - a;
        const float t = std::clamp(glm::dot(q - a, d) / std::max(glm::dot(d, d), 1e-20f), 0.0f, 1.0f);
        const float dist2 = glm::dot(q - a - t * d, q - a - t * d);
        if (dist2 < best) best = dist2, along = (float(k) + t) / float(n - 1);
      }
      const float taper = smoothstep(0.0f, 0.25f, along) * smoothstep(1.0f, 0.75f, along);
      h -= s.depth * taper * std::exp(-0.5f * best / (s.width * s.width));
    }
    return h;
  }
};

}  // namespace

vec2 detail::head_uv(const vec3& p) { return vec2(0.5f + p.x / kWrinkleSpanM, (kWrinkleTopM - p.y) / kWrinkleSpanM); }

Image detail::make_head_wrinkle_image(int size) {
  const HeightField field(creases());
  const float texel = kWrinkleSpanM / float(size);
  std::vector<float> h(std::size_t(size) * std::size_t(size));
  for (int r = 0; r < size; ++r)
    for (int c = 0; c < size; ++c) {
      const vec2 q(-0.5f * kWrinkleSpanM + (float(c) + 0.5f) * texel, kWrinkleTopM - (float(r) + 0.5f) * texel);
      h[std::size_t(r) * std::size_t(size) + std::size_t(c)] = field.at(q);
    }
  Image image;
  image.name = "head_wrinkles";
  image.width = image.height = size;
  image.rgba8.resize(std::size_t(size) * std::size_t(size) * 4);
  auto height = [&](int r, int c) { return h[std::size_t(std::clamp(r, 0, size - 1)) * std::size_t(size) + std::size_t(std::clamp(c, 0, size - 1))]; };
  for (int r = 0; r < size; ++r)
    for (int c = 0; c < size; ++c) {
      // Tangent space: x along +u (the head's +x), y up the picture (the head's +y: the renderer's
      // bitangent points to decreasing v), z out of the skin; a groove's walls face into it.
      const float dx = (height(r, c + 1) - height(r, c - 1)) / (2.0f * texel);
      const float dy = (height(r - 1, c) - height(r + 1, c)) / (2.0f * texel);
      const vec3 n = glm::normalize(vec3(-dx, -dy, 1.0f));
      std::uint8_t* px = &image.rgba8[(std::size_t(r) * std::size_t(size) + std::size_t(c)) * 4];
      for (int k = 0; k < 3; ++k) px[k] = std::uint8_t(std::lround(std::clamp(0.5f * n[k] + 0.5f, 0.0f, 1.0f) * 255.0f));
      px[3] = 255;
    }
  return image;
}

std::vector<vec4> head_wrinkle_masks(const SkinnedMesh& head) {
  std::vector<vec4> masks(head.vertex_count(), vec4(0.0f));
  if (head.submeshes.empty()) return masks;
  const Submesh& skin = head.submeshes[0];
  for (std::uint32_t i = skin.first_index; i < skin.first_index + skin.index_count && i < head.indices.size(); ++i) {
    const std::uint32_t v = head.indices[i];
    if (v >= masks.size()) continue;
    const vec3& p = head.positions[v];
    const float ax = std::abs(p.x);
    const float front = smoothstep(0.03f, 0.06f, p.z);
    vec4 m(0.0f);
    m[kWrinkleForehead] = front * smoothstep(0.192f, 0.196f, p.y) * (1.0f - smoothstep(0.211f, 0.215f, p.y));
    m[kWrinkleBrows] = front * (1.0f - smoothstep(0.011f, 0.016f, ax)) * smoothstep(0.166f, 0.17f, p.y) * (1.0f - smoothstep(0.197f, 0.202f, p.y));
    // The eye's outer corner and the cheek beside the nose and mouth, on one side each.
    const float crow = (1.0f - smoothstep(0.017f, 0.022f, glm::length(vec2(ax - 0.055f, p.y - 0.1635f)))) * smoothstep(0.043f, 0.047f, ax);
    const float fold = (1.0f - smoothstep(0.02f, 0.026f, glm::length(vec2(ax - 0.03f, p.y - 0.11f)))) * smoothstep(0.013f, 0.017f, ax) *
                       (1.0f - smoothstep(0.138f, 0.145f, p.y));
    const float smile = front * std::max(crow, fold);
    m[p.x > 0.0f ? kWrinkleSmileL : kWrinkleSmileR] = smile;
    masks[v] = m;
  }
  return masks;
}

std::array<skin::WrinkleDriver, skin::kWrinkleRegions> head_wrinkle_drivers() {
  using K = skin::WrinkleDriver::Kind;
  std::array<skin::WrinkleDriver, skin::kWrinkleRegions> d;
  d[kWrinkleForehead] = {K::kMorphTarget, "brow_inner_up", 1.0f};
  d[kWrinkleBrows] = {K::kMorphTarget, "brow_down_l", 1.25f};
  d[kWrinkleSmileL] = {K::kMorphTarget, "smile_l", 1.0f};
  d[kWrinkleSmileR] = {K::kMorphTarget, "smile_r", 1.0f};
  return d;
}

}  // namespace anima::procedural
