#include "anima/skin/skinning.h"

namespace anima::skin {

Status build_palette(std::span<const mat4> model, std::span<const mat4> inverse_bind, std::span<mat4> palette) {
  if (model.size() != inverse_bind.size() || palette.size() != model.size())
    return make_error("build_palette: model (" + std::to_string(model.size()) + "), inverse bind (" +
                      std::to_string(inverse_bind.size()) + ") and palette (" + std::to_string(palette.size()) +
                      ") must have the same size");
  for (std::size_t j = 0; j < model.size(); ++j) palette[j] = model[j] * inverse_bind[j];
  return ok();
}

Status LinearSkinningJob::validate() const {
  const std::size_t n = in_positions.size();
  if (influences == 0 || influences > SkinnedMesh::kMaxInfluences)
    return make_error("LinearSkinningJob: influences must be 1..8");
  if (joints.size() != n * influences || weights.size() != n * influences)
    return make_error("LinearSkinningJob: joints/weights must have vertex_count x influences entries");
  if (out_positions.size() != n) return make_error("LinearSkinningJob: out_positions has the wrong size");
  if (!out_normals.empty() && in_normals.size() != n)
    return make_error("LinearSkinningJob: normals requested but in_normals has the wrong size");
  if (!out_normals.empty() && out_normals.size() != n)
    return make_error("LinearSkinningJob: out_normals has the wrong size");
  if (!out_tangents.empty() && (in_tangents.size() != n || out_tangents.size() != n))
    return make_error("LinearSkinningJob: tangent spans have the wrong size");
  if (palette.empty()) return make_error("LinearSkinningJob: empty palette");
  return ok();
}

Status LinearSkinningJob::run() const {
  ANIMA_CHECK(validate());
  const std::size_t n = in_positions.size();
  const std::size_t palette_size = palette.size();
  const bool do_normals = !out_normals.empty();
  const bool do_tangents = !out_tangents.empty();
  for (std::size_t v = 0; v < n; ++v) {
    mat4 m(0.0f);
    const std::size_t base = v * influences;
    for (std::uint32_t i = 0; i < influences; ++i) {
      const float w = weights[base + i];
      const std::uint16_t j = joints[base + i];
      if (w == 0.0f || j >= palette_size) continue;
      m += palette[j] * w;
    }
    out_positions[v] = vec3(m * vec4(in_positions[v], 1.0f));
    if (do_normals || do_tangents) {
      const vec3 c0(m[0]), c1(m[1]), c2(m[2]);
      if (do_normals) {
        // Cofactor matrix = det * inverse-transpose; the normalize removes det's magnitude.
        const glm::mat3 cof(glm::cross(c1, c2), glm::cross(c2, c0), glm::cross(c0, c1));
        const vec3 nrm = cof * in_normals[v];
        const float len2 = glm::dot(nrm, nrm);
        out_normals[v] = len2 > 0.0f ? nrm / std::sqrt(len2) : in_normals[v];
      }
      if (do_tangents) {
        const vec3 t = glm::mat3(c0, c1, c2) * vec3(in_tangents[v]);
        const float len2 = glm::dot(t, t);
        out_tangents[v] = vec4(len2 > 0.0f ? t / std::sqrt(len2) : vec3(in_tangents[v]), in_tangents[v].w);
      }
    }
  }
  return ok();
}

LinearSkinningJob make_skinning_job(const SkinnedMesh& mesh, std::span<const mat4> palette,
                                    std::span<vec3> out_positions, std::span<vec3> out_normals,
                                    std::span<vec4> out_tangents) {
  LinearSkinningJob job;
  job.palette = palette;
  job.influences = mesh.influences_per_vertex;
  job.joints = mesh.joints;
  job.weights = mesh.weights;
  job.in_positions = mesh.positions;
  job.in_normals = mesh.normals;
  job.in_tangents = mesh.tangents;
  job.out_positions = out_positions;
  job.out_normals = out_normals;
  job.out_tangents = out_tangents;
  return job;
}

}  // namespace anima::skin
