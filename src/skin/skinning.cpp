#include "anima/skin/skinning.h"

#include <cmath>
#include <string>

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
        out_normals[v] = len2 >= kMinSkinnedLength2 ? nrm / std::sqrt(len2) : in_normals[v];
      }
      if (do_tangents) {
        const vec3 t = glm::mat3(c0, c1, c2) * vec3(in_tangents[v]);
        const float len2 = glm::dot(t, t);
        out_tangents[v] = vec4(len2 >= kMinSkinnedLength2 ? t / std::sqrt(len2) : vec3(in_tangents[v]), in_tangents[v].w);
      }
    }
  }
  return ok();
}

DualQuat to_dual_quat(const quat& r, const vec3& t) {
  DualQuat d;
  d.real = r;
  d.dual = quat(0.0f, 0.5f * t.x, 0.5f * t.y, 0.5f * t.z) * r;
  return d;
}

vec3 translation_of(const DualQuat& d) {
  // t = 2 * dual * conj(real)
  const quat t = d.dual * glm::conjugate(d.real);
  return 2.0f * vec3(t.x, t.y, t.z);
}

Status build_dual_quat_palette(std::span<const mat4> palette, std::span<DualQuatBone> out) {
  if (palette.size() != out.size())
    return make_error("build_dual_quat_palette: palette (" + std::to_string(palette.size()) + ") and output (" +
                      std::to_string(out.size()) + ") must have the same size");
  for (std::size_t j = 0; j < palette.size(); ++j) {
    const glm::mat3 m(palette[j]);
    // Rotation from the orthonormalized columns (the decomposition's), the rest is S = R^T M.
    const Transform x = decompose(palette[j]);
    const quat r = glm::normalize(x.rotation);
    out[j].dq = to_dual_quat(r, vec3(palette[j][3]));
    out[j].scale = glm::transpose(glm::mat3_cast(r)) * m;
  }
  return ok();
}

Status DualQuatSkinningJob::validate() const {
  LinearSkinningJob shape;  // same stream rules
  static const mat4 one(1.0f);
  shape.palette = std::span<const mat4>(&one, 1);
  shape.influences = influences;
  shape.joints = joints;
  shape.weights = weights;
  shape.in_positions = in_positions;
  shape.in_normals = in_normals;
  shape.in_tangents = in_tangents;
  shape.out_positions = out_positions;
  shape.out_normals = out_normals;
  shape.out_tangents = out_tangents;
  if (auto st = shape.validate(); !st) {
    std::string what = st.error().what;
    if (what.rfind("LinearSkinningJob", 0) == 0) what.replace(0, 17, "DualQuatSkinningJob");
    return make_error(what);
  }
  if (palette.empty()) return make_error("DualQuatSkinningJob: empty palette");
  return ok();
}

Status DualQuatSkinningJob::run() const {
  ANIMA_CHECK(validate());
  const std::size_t n = in_positions.size();
  const bool do_normals = !out_normals.empty();
  const bool do_tangents = !out_tangents.empty();
  for (std::size_t v = 0; v < n; ++v) {
    quat real(0.0f, 0.0f, 0.0f, 0.0f), dual(0.0f, 0.0f, 0.0f, 0.0f);
    glm::mat3 s(0.0f);
    const std::size_t base = v * influences;
    quat pivot(0.0f, 0.0f, 0.0f, 0.0f);  // hemisphere of the first influence
    float total = 0.0f;
    for (std::uint32_t i = 0; i < influences; ++i) {
      const float w = weights[base + i];
      const std::uint16_t j = joints[base + i];
      if (w == 0.0f || j >= palette.size()) continue;
      const DualQuatBone& b = palette[j];
      if (total == 0.0f) pivot = b.dq.real;
      const float sw = glm::dot(pivot, b.dq.real) < 0.0f ? -w : w;
      real = real + b.dq.real * sw;
      dual = dual + b.dq.dual * sw;
      s += b.scale * w;
      total += w;
    }
    const float real_len2 = glm::dot(real, real);
    if (!(real_len2 >= kMinSkinnedLength2)) {  // no influence: the vertex stays where it is
      out_positions[v] = in_positions[v];
      if (do_normals) out_normals[v] = in_normals[v];
      if (do_tangents) out_tangents[v] = in_tangents[v];
      continue;
    }
    const float len = std::sqrt(real_len2);
    real = real * (1.0f / len);
    dual = dual * (1.0f / len);
    // The blended dual part is not exactly orthogonal to the real part; translation from the
    // normalized pair as 2 * dual * conj(real) keeps the rigid result exact for one influence.
    const quat tq = dual * glm::conjugate(real);
    const vec3 t = 2.0f * vec3(tq.x, tq.y, tq.z);
    if (total > 0.0f && total != 1.0f) s *= 1.0f / total;
    out_positions[v] = real * (s * in_positions[v]) + t;
    if (do_normals) {
      const vec3 c0 = s[0], c1 = s[1], c2 = s[2];
      const glm::mat3 cof(glm::cross(c1, c2), glm::cross(c2, c0), glm::cross(c0, c1));
      const vec3 nrm = real * (cof * in_normals[v]);
      const float len2 = glm::dot(nrm, nrm);
      out_normals[v] = len2 >= kMinSkinnedLength2 ? nrm / std::sqrt(len2) : in_normals[v];
    }
    if (do_tangents) {
      const vec3 tg = real * (s * vec3(in_tangents[v]));
      const float len2 = glm::dot(tg, tg);
      out_tangents[v] = vec4(len2 >= kMinSkinnedLength2 ? tg / std::sqrt(len2) : vec3(in_tangents[v]), in_tangents[v].w);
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
