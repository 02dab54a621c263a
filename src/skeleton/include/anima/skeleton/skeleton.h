#pragma once
// Skeleton: the immutable joint hierarchy every pose refers to.
// Joints are stored parent-before-child (parents[j] < j, roots have -1), which lets
// local-to-model run as one forward loop. Built once from raw data, then shared read-only
// between any number of instances and threads.

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/core/math.h"
#include "anima/core/result.h"

namespace anima {

class Skeleton {
 public:
  static constexpr int kNoParent = -1;
  static constexpr std::size_t kMaxJoints = 1024;

  Skeleton() = default;

  // Validates and builds: equal lengths, 1..kMaxJoints joints, parents[j] in [-1, j), unique
  // non-empty names, finite rest transforms. Errors name the offending joint.
  static Result<Skeleton> create(std::vector<std::string> names, std::vector<int> parents,
                                 std::vector<Transform> rest_pose);

  std::size_t joint_count() const { return names_.size(); }
  std::span<const std::string> names() const { return names_; }
  std::span<const int> parents() const { return parents_; }
  std::span<const Transform> rest_pose() const { return rest_pose_; }
  const std::string& name(std::size_t joint) const { return names_[joint]; }
  int parent(std::size_t joint) const { return parents_[joint]; }

  // Index of the joint with this name, or -1.
  int find(std::string_view name) const;

  // Joint count along the longest root-to-leaf chain.
  std::size_t depth() const;

 private:
  std::vector<std::string> names_;
  std::vector<int> parents_;
  std::vector<Transform> rest_pose_;
};

namespace skeleton {

// Local-to-model job: model[j] = model[parent[j]] * local[j], roots get root * local[j].
// local and model must both have skeleton.joint_count() elements (checked: returns an Error).
// No allocation.
Status local_to_model(const Skeleton& skeleton, std::span<const Transform> local,
                      std::span<mat4> model, const mat4& root = mat4(1.0f));

// Inverse of local_to_model for one pose: locals whose model transforms are `model`.
Status model_to_local(const Skeleton& skeleton, std::span<const mat4> model,
                      std::span<Transform> local, const mat4& root = mat4(1.0f));

}  // namespace skeleton
}  // namespace anima
