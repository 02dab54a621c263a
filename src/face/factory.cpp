#include "anima/face/factory.h"

#include <cmath>
#include <random>

namespace anima::face {

Result<GeneratedFace> generate_face(const SkinnedMesh& base, std::uint64_t seed, const FactoryOptions& o) {
  GeneratedFace out;
  out.mesh = base;
  out.mesh.morph_targets.clear();
  out.mesh.default_morph_weights.clear();
  std::vector<const MorphTarget*> identity;
  for (std::size_t i = 0; i < base.morph_targets.size(); ++i) {
    const MorphTarget& t = base.morph_targets[i];
    if (t.name.rfind(o.identity_prefix, 0) == 0) {
      if (t.position_deltas.size() != base.vertex_count())
        return make_error("identity target '" + t.name + "' has " + std::to_string(t.position_deltas.size()) + " offsets for " +
                          std::to_string(base.vertex_count()) + " vertices");
      identity.push_back(&t);
      out.identity_names.push_back(t.name);
    } else {
      out.mesh.morph_targets.push_back(t);
      out.mesh.default_morph_weights.push_back(i < base.default_morph_weights.size() ? base.default_morph_weights[i] : 0.0f);
    }
  }
  if (identity.empty()) return make_error("the base head has no identity targets (names starting with '" + o.identity_prefix + "')");
  // Weights: uniform in [-max, max], their total scaled to max_total.
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> w(-o.max_weight, o.max_weight);
  float total = 0.0f;
  for (std::size_t i = 0; i < identity.size(); ++i) {
    out.weights.push_back(w(rng));
    total += std::abs(out.weights.back());
  }
  if (total > o.max_total)
    for (float& x : out.weights) x *= o.max_total / total;
  for (std::size_t i = 0; i < identity.size(); ++i)
    for (std::size_t v = 0; v < base.vertex_count(); ++v) {
      out.mesh.positions[v] += out.weights[i] * identity[i]->position_deltas[v];
      if (!identity[i]->normal_deltas.empty() && v < out.mesh.normals.size()) out.mesh.normals[v] += out.weights[i] * identity[i]->normal_deltas[v];
    }
  for (vec3& n : out.mesh.normals)
    if (glm::dot(n, n) > 0.0f) n = glm::normalize(n);
  return out;
}

}  // namespace anima::face
