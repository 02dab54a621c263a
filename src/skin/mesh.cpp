#include "anima/skin/mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "anima/skin/asset.h"

namespace anima {
namespace {
template <class V>
Status check_stream(const std::vector<V>& s, std::size_t n, const char* what, const std::string& where) {
  if (!s.empty() && s.size() != n)
    return make_error(std::string(what) + " has " + std::to_string(s.size()) + " elements for " +
                          std::to_string(n) + " vertices",
                      where);
  return ok();
}
}  // namespace

Status SkinnedMesh::validate(std::size_t joint_count) const {
  const std::string where = "mesh '" + name + "'";
  const std::size_t n = vertex_count();
  if (n == 0) return make_error("mesh has no vertices", where);
  for (const vec3& p : positions)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return make_error("vertex position is not finite", where);
  ANIMA_CHECK(check_stream(normals, n, "normal stream", where));
  ANIMA_CHECK(check_stream(tangents, n, "tangent stream", where));
  ANIMA_CHECK(check_stream(uvs, n, "uv stream", where));
  ANIMA_CHECK(check_stream(colors, n, "colour stream", where));
  if (influences_per_vertex > kMaxInfluences)
    return make_error(std::to_string(influences_per_vertex) + " influences per vertex, at most 8", where);
  if (joints.size() != n * influences_per_vertex || weights.size() != n * influences_per_vertex)
    return make_error("joint/weight streams do not have vertex_count x influences entries", where);
  for (std::size_t v = 0; v < n; ++v) {
    float sum = 0.0f;
    for (std::uint32_t i = 0; i < influences_per_vertex; ++i) {
      const std::size_t k = v * influences_per_vertex + i;
      if (!std::isfinite(weights[k]) || weights[k] < 0.0f)
        return make_error("vertex " + std::to_string(v) + " has an invalid weight", where);
      if (weights[k] > 0.0f && joints[k] >= joint_count)
        return make_error("vertex " + std::to_string(v) + " refers to joint " + std::to_string(joints[k]) +
                              ", the skeleton has " + std::to_string(joint_count),
                          where);
      sum += weights[k];
    }
    if (influences_per_vertex > 0 && std::abs(sum - 1.0f) > 1e-3f)
      return make_error("weights of vertex " + std::to_string(v) + " sum to " + std::to_string(sum), where);
  }
  if (influences_per_vertex > 0 && inverse_bind.size() != joint_count)
    return make_error(std::to_string(inverse_bind.size()) + " inverse bind matrices for " +
                          std::to_string(joint_count) + " joints",
                      where);
  if (indices.size() % 3 != 0) return make_error("index count is not a multiple of 3", where);
  for (std::size_t i = 0; i < indices.size(); ++i)
    if (indices[i] >= n)
      return make_error("index " + std::to_string(i) + " = " + std::to_string(indices[i]) + " is out of range (" +
                            std::to_string(n) + " vertices)",
                        where);
  for (const Submesh& s : submeshes)
    if (static_cast<std::size_t>(s.first_index) + s.index_count > indices.size())
      return make_error("submesh index range exceeds the index buffer", where);
  for (const MorphTarget& t : morph_targets) {
    const std::string tw = where + " morph target '" + t.name + "'";
    ANIMA_CHECK(check_stream(t.position_deltas, n, "position deltas", tw));
    ANIMA_CHECK(check_stream(t.normal_deltas, n, "normal deltas", tw));
    ANIMA_CHECK(check_stream(t.tangent_deltas, n, "tangent deltas", tw));
  }
  if (!default_morph_weights.empty() && default_morph_weights.size() != morph_targets.size())
    return make_error("default morph weights do not match the morph target count", where);
  return ok();
}

std::size_t normalize_influences(SkinnedMesh& mesh, std::uint32_t max_influences) {
  const std::uint32_t in = mesh.influences_per_vertex;
  if (in == 0) return 0;
  const std::uint32_t out = std::min(in, max_influences);
  const std::size_t n = mesh.vertex_count();
  std::vector<std::uint16_t> joints(n * out, 0);
  std::vector<float> weights(n * out, 0.0f);
  std::size_t changed = 0;
  for (std::size_t v = 0; v < n; ++v) {
    std::array<std::pair<float, std::uint16_t>, 64> w{};
    const std::uint32_t m = std::min<std::uint32_t>(in, 64);
    for (std::uint32_t i = 0; i < m; ++i) {
      const float x = mesh.weights[v * in + i];
      w[i] = {std::isfinite(x) && x > 0.0f ? x : 0.0f, mesh.joints[v * in + i]};
    }
    std::stable_sort(w.begin(), w.begin() + m, [](auto& a, auto& b) { return a.first > b.first; });
    float sum = 0.0f;
    for (std::uint32_t i = 0; i < out; ++i) sum += w[i].first;
    bool was_exact = std::abs(sum - 1.0f) < 1e-6f;
    for (std::uint32_t i = out; i < m; ++i) was_exact = was_exact && w[i].first == 0.0f;
    if (!was_exact) ++changed;
    for (std::uint32_t i = 0; i < out; ++i) {
      weights[v * out + i] = sum > 0.0f ? w[i].first / sum : (i == 0 ? 1.0f : 0.0f);
      joints[v * out + i] = w[i].first > 0.0f || (sum == 0.0f && i == 0) ? w[i].second : 0;
    }
  }
  mesh.influences_per_vertex = out;
  mesh.joints = std::move(joints);
  mesh.weights = std::move(weights);
  return changed;
}

Status Asset::validate() const {
  const std::size_t nj = skeleton.joint_count();
  if (nj == 0) return make_error("asset has no skeleton", {}, source);
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    if (auto s = meshes[m].validate(nj); !s) return s.error().in_file(source);
    for (const Submesh& sm : meshes[m].submeshes)
      if (sm.material >= static_cast<int>(materials.size()))
        return make_error("submesh refers to missing material " + std::to_string(sm.material),
                          "mesh '" + meshes[m].name + "'", source);
  }
  for (const Clip& c : clips) {
    if (auto s = c.validate(skeleton); !s) return s.error().in_file(source);
    for (const MorphWeightTrack& w : c.morph_weights)
      if (w.mesh >= meshes.size() || w.target_count != meshes[w.mesh].morph_targets.size())
        return make_error("morph weight track does not match its mesh's morph targets", "clip '" + c.name + "'", source);
  }
  for (const Material& mat : materials)
    for (int img : {mat.base_color_image, mat.normal_image, mat.metallic_roughness_image, mat.specular_image,
                    mat.wrinkle_image})
      if (img >= static_cast<int>(images.size()))
        return make_error("material refers to missing image " + std::to_string(img), "material '" + mat.name + "'",
                          source);
  for (const Image& im : images)
    if (im.width < 0 || im.height < 0 ||
        im.rgba8.size() != static_cast<std::size_t>(im.width) * static_cast<std::size_t>(im.height) * 4)
      return make_error("image pixel data does not match its size", "image '" + im.name + "'", source);
  return ok();
}

int Asset::find_clip(const std::string& name_or_index) const {
  for (std::size_t i = 0; i < clips.size(); ++i)
    if (clips[i].name == name_or_index) return static_cast<int>(i);
  if (!name_or_index.empty() && std::all_of(name_or_index.begin(), name_or_index.end(), ::isdigit)) {
    const unsigned long i = std::stoul(name_or_index);
    if (i < clips.size()) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace anima
