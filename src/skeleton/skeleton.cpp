#include "anima/skeleton/skeleton.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>

namespace anima {
namespace {
bool finite(const Transform& t) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(t.translation[i]) || !std::isfinite(t.scale[i])) return false;
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(t.rotation[i])) return false;
  return true;
}
}  // namespace

Result<Skeleton> Skeleton::create(std::vector<std::string> names, std::vector<int> parents,
                                  std::vector<Transform> rest_pose) {
  if (names.empty()) return make_error("skeleton has no joints");
  if (names.size() > kMaxJoints)
    return make_error("skeleton has " + std::to_string(names.size()) + " joints, at most " +
                      std::to_string(kMaxJoints) + " are supported");
  if (parents.size() != names.size() || rest_pose.size() != names.size())
    return make_error("skeleton arrays differ in length (names " + std::to_string(names.size()) +
                      ", parents " + std::to_string(parents.size()) + ", rest pose " +
                      std::to_string(rest_pose.size()) + ")");
  std::unordered_set<std::string_view> seen;
  for (std::size_t j = 0; j < names.size(); ++j) {
    const std::string where = "joint " + std::to_string(j) + " '" + names[j] + "'";
    if (names[j].empty()) return make_error("joint has an empty name", where);
    if (!seen.insert(names[j]).second) return make_error("duplicate joint name", where);
    if (parents[j] < kNoParent || parents[j] >= static_cast<int>(j))
      return make_error("parent index " + std::to_string(parents[j]) +
                            " is not an earlier joint (joints must be parent-before-child)",
                        where);
    if (!finite(rest_pose[j])) return make_error("rest transform is not finite", where);
  }
  Skeleton s;
  s.names_ = std::move(names);
  s.parents_ = std::move(parents);
  s.rest_pose_ = std::move(rest_pose);
  return s;
}

int Skeleton::find(std::string_view name) const {
  auto it = std::find(names_.begin(), names_.end(), name);
  return it == names_.end() ? -1 : static_cast<int>(it - names_.begin());
}

std::size_t Skeleton::depth() const {
  std::vector<std::size_t> d(joint_count(), 1);
  std::size_t best = 0;
  for (std::size_t j = 0; j < joint_count(); ++j) {
    if (parents_[j] >= 0) d[j] = d[parents_[j]] + 1;
    best = std::max(best, d[j]);
  }
  return best;
}

namespace skeleton {

Status local_to_model(const Skeleton& skeleton, std::span<const Transform> local,
                      std::span<mat4> model, const mat4& root) {
  const std::size_t n = skeleton.joint_count();
  if (local.size() != n || model.size() != n)
    return make_error("local_to_model: local (" + std::to_string(local.size()) + ") and model (" +
                      std::to_string(model.size()) + ") must both have " + std::to_string(n) +
                      " elements");
  const auto parents = skeleton.parents();
  for (std::size_t j = 0; j < n; ++j) {
    const int p = parents[j];
    model[j] = (p < 0 ? root : model[p]) * local[j].to_matrix();
  }
  return ok();
}

Status model_to_local(const Skeleton& skeleton, std::span<const mat4> model,
                      std::span<Transform> local, const mat4& root) {
  const std::size_t n = skeleton.joint_count();
  if (local.size() != n || model.size() != n)
    return make_error("model_to_local: spans must have " + std::to_string(n) + " elements");
  const mat4 root_inverse = glm::inverse(root);
  const auto parents = skeleton.parents();
  for (std::size_t j = 0; j < n; ++j) {
    const int p = parents[j];
    local[j] = decompose((p < 0 ? root_inverse : glm::inverse(model[p])) * model[j]);
  }
  return ok();
}

}  // namespace skeleton
}  // namespace anima
