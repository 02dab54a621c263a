#pragma once
// The face factory (the book's FaceFactory): new faces from a base head and identity morph
// targets (wider jaw, longer nose, fuller lips, ...) mixed with random weights from a seed, kept
// within plausible ranges; the expression and viseme targets carry over to each new face (the
// same topology: their offsets apply on top of the new shape).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "anima/core/result.h"
#include "anima/skin/mesh.h"

namespace anima::face {

struct FactoryOptions {
  // Targets whose name starts with this are identity targets, mixed into the new face; every
  // other target stays a target.
  std::string identity_prefix = "id_";
  float max_weight = 0.8;   // each identity weight in [-max, max] (negative: the opposite shape)
  float max_total = 2.0f;   // the sum of |weights| is scaled down to this (no monster faces)
};

struct GeneratedFace {
  SkinnedMesh mesh;              // the identity mixed in; only the other targets left
  std::vector<float> weights;    // per identity target, in their order in the base
  std::vector<std::string> identity_names;
};

// Fails when the base has no identity targets or they do not match its vertices.
Result<GeneratedFace> generate_face(const SkinnedMesh& base, std::uint64_t seed, const FactoryOptions& options = {});

}  // namespace anima::face
