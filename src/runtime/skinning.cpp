// SIMD / multithreaded linear-blend skinning, and binding clips to skeletons by joint name.
#include <cmath>
#include <string>
#include <unordered_map>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "anima/runtime/runtime.h"
#include "simd.h"

namespace anima::runtime {
namespace {

// The reference job restricted to vertices [begin, end).
skin::LinearSkinningJob sub_job(const skin::LinearSkinningJob& job, std::size_t begin, std::size_t end) {
  skin::LinearSkinningJob s = job;
  const std::size_t count = end - begin, inf = job.influences;
  s.joints = job.joints.subspan(begin * inf, count * inf);
  s.weights = job.weights.subspan(begin * inf, count * inf);
  s.in_positions = job.in_positions.subspan(begin, count);
  s.out_positions = job.out_positions.subspan(begin, count);
  if (!job.out_normals.empty()) {
    s.in_normals = job.in_normals.subspan(begin, count);
    s.out_normals = job.out_normals.subspan(begin, count);
  }
  if (!job.out_tangents.empty()) {
    s.in_tangents = job.in_tangents.subspan(begin, count);
    s.out_tangents = job.out_tangents.subspan(begin, count);
  }
  return s;
}

#if ANIMA_RUNTIME_HAS_SSE2
inline __m128 cross3(__m128 a, __m128 b) {
  const __m128 a_yzx = _mm_shuffle_ps(a, a, _MM_SHUFFLE(3, 0, 2, 1));
  const __m128 b_yzx = _mm_shuffle_ps(b, b, _MM_SHUFFLE(3, 0, 2, 1));
  const __m128 c = _mm_sub_ps(_mm_mul_ps(a, b_yzx), _mm_mul_ps(a_yzx, b));
  return _mm_shuffle_ps(c, c, _MM_SHUFFLE(3, 0, 2, 1));
}

inline float dot3(__m128 a) {
  alignas(16) float f[4];
  _mm_store_ps(f, _mm_mul_ps(a, a));
  return f[0] + f[1] + f[2];
}

inline void store3(vec3& out, __m128 v) {
  alignas(16) float f[4];
  _mm_store_ps(f, v);
  out = vec3(f[0], f[1], f[2]);
}

// One vertex range; the job is validated by the caller.
void skin_range_sse2(const skin::LinearSkinningJob& job, std::size_t begin, std::size_t end) {
  const std::size_t palette_size = job.palette.size();
  const std::uint32_t inf = job.influences;
  const bool do_normals = !job.out_normals.empty();
  const bool do_tangents = !job.out_tangents.empty();
  const float* pal = &job.palette[0][0][0];
  for (std::size_t v = begin; v < end; ++v) {
    __m128 c0 = _mm_setzero_ps(), c1 = c0, c2 = c0, c3 = c0;
    const std::size_t base = v * inf;
    for (std::uint32_t i = 0; i < inf; ++i) {
      const float w = job.weights[base + i];
      const std::uint16_t j = job.joints[base + i];
      if (w == 0.0f || j >= palette_size) continue;
      const float* m = pal + 16 * static_cast<std::size_t>(j);
      const __m128 ww = _mm_set1_ps(w);
      c0 = _mm_add_ps(c0, _mm_mul_ps(_mm_loadu_ps(m), ww));
      c1 = _mm_add_ps(c1, _mm_mul_ps(_mm_loadu_ps(m + 4), ww));
      c2 = _mm_add_ps(c2, _mm_mul_ps(_mm_loadu_ps(m + 8), ww));
      c3 = _mm_add_ps(c3, _mm_mul_ps(_mm_loadu_ps(m + 12), ww));
    }
    const vec3& p = job.in_positions[v];
    const __m128 pos = _mm_add_ps(_mm_add_ps(_mm_mul_ps(c0, _mm_set1_ps(p.x)), _mm_mul_ps(c1, _mm_set1_ps(p.y))),
                                  _mm_add_ps(_mm_mul_ps(c2, _mm_set1_ps(p.z)), c3));
    store3(job.out_positions[v], pos);
    if (do_normals) {
      // Cofactor matrix columns (det * inverse-transpose); normalizing removes det.
      const vec3& nin = job.in_normals[v];
      const __m128 nrm = _mm_add_ps(_mm_add_ps(_mm_mul_ps(cross3(c1, c2), _mm_set1_ps(nin.x)),
                                               _mm_mul_ps(cross3(c2, c0), _mm_set1_ps(nin.y))),
                                    _mm_mul_ps(cross3(c0, c1), _mm_set1_ps(nin.z)));
      const float len2 = dot3(nrm);
      if (len2 > 0.0f) store3(job.out_normals[v], _mm_div_ps(nrm, _mm_set1_ps(std::sqrt(len2))));
      else job.out_normals[v] = nin;
    }
    if (do_tangents) {
      const vec4& tin = job.in_tangents[v];
      const __m128 t = _mm_add_ps(_mm_add_ps(_mm_mul_ps(c0, _mm_set1_ps(tin.x)), _mm_mul_ps(c1, _mm_set1_ps(tin.y))),
                                  _mm_mul_ps(c2, _mm_set1_ps(tin.z)));
      const float len2 = dot3(t);
      vec3 out(tin);
      if (len2 > 0.0f) store3(out, _mm_div_ps(t, _mm_set1_ps(std::sqrt(len2))));
      job.out_tangents[v] = vec4(out, tin.w);
    }
  }
}
#endif

void skin_range(const skin::LinearSkinningJob& job, std::size_t begin, std::size_t end, SimdPath path) {
#if ANIMA_RUNTIME_HAS_SSE2
  if (simd::is_sse2(path)) return skin_range_sse2(job, begin, end);
#endif
  // Validated already; run() re-validates the sub-range, which cannot fail.
  (void)sub_job(job, begin, end).run();
}

std::string strip_spaces(std::string_view s) {
  std::string r;
  r.reserve(s.size());
  for (char c : s)
    if (c != ' ') r.push_back(c);
  return r;
}

}  // namespace

Status skin_linear(const skin::LinearSkinningJob& job, const SkinningOptions& options) {
  ANIMA_CHECK(job.validate());
  const SimdPath path = resolve(options.path);
  const std::size_t n = job.in_positions.size();
  if (!options.parallel || n <= options.grain) {
    skin_range(job, 0, n, path);
    return ok();
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, options.grain == 0 ? 1 : options.grain),
                    [&](const tbb::blocked_range<std::size_t>& r) { skin_range(job, r.begin(), r.end(), path); });
  return ok();
}

Result<Clip> bind_clip_by_name(const Clip& clip, const Skeleton& clip_skeleton, const Skeleton& target) {
  if (clip.joints.size() != clip_skeleton.joint_count())
    return make_error("clip has " + std::to_string(clip.joints.size()) + " tracks, its skeleton " +
                          std::to_string(clip_skeleton.joint_count()) + " joints",
                      "clip '" + clip.name + "'");
  std::unordered_map<std::string, std::size_t> by_name;
  for (std::size_t j = 0; j < clip_skeleton.joint_count(); ++j) by_name.emplace(strip_spaces(clip_skeleton.name(j)), j);
  Clip out;
  out.name = clip.name;
  out.duration_s = clip.duration_s;
  out.joints.resize(target.joint_count());
  std::size_t matched = 0;
  for (std::size_t j = 0; j < target.joint_count(); ++j) {
    const auto it = by_name.find(strip_spaces(target.name(j)));
    if (it == by_name.end()) continue;
    out.joints[j] = clip.joints[it->second];
    ++matched;
  }
  if (matched == 0)
    return make_error("no joint of the target skeleton has a namesake in the clip's skeleton (first target joint '" +
                          (target.joint_count() ? target.name(0) : std::string()) + "')",
                      "clip '" + clip.name + "'");
  return out;
}

}  // namespace anima::runtime
