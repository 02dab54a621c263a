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

// A reference job (LinearSkinningJob or DualQuatSkinningJob: the same streams) restricted to
// vertices [begin, end).
template <class Job>
Job sub_job(const Job& job, std::size_t begin, std::size_t end) {
  Job s = job;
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

#if ANIMA_RUNTIME_HAS_AVX2
ANIMA_TARGET_AVX2 inline __m128 cross3_avx(__m128 a, __m128 b) {
  const __m128 a_yzx = _mm_shuffle_ps(a, a, _MM_SHUFFLE(3, 0, 2, 1));
  const __m128 b_yzx = _mm_shuffle_ps(b, b, _MM_SHUFFLE(3, 0, 2, 1));
  const __m128 c = _mm_fmsub_ps(a, b_yzx, _mm_mul_ps(a_yzx, b));
  return _mm_shuffle_ps(c, c, _MM_SHUFFLE(3, 0, 2, 1));
}
// Two cross products at once: (a.lo x b.lo | a.hi x b.hi).
ANIMA_TARGET_AVX2 inline __m256 cross3x2(__m256 a, __m256 b) {
  const __m256 a_yzx = _mm256_shuffle_ps(a, a, _MM_SHUFFLE(3, 0, 2, 1));
  const __m256 b_yzx = _mm256_shuffle_ps(b, b, _MM_SHUFFLE(3, 0, 2, 1));
  const __m256 c = _mm256_fmsub_ps(a, b_yzx, _mm256_mul_ps(a_yzx, b));
  return _mm256_shuffle_ps(c, c, _MM_SHUFFLE(3, 0, 2, 1));
}
// v / |v| (xyz), or `fallback` when v is zero. rsqrt + one Newton step (about 23 bits).
ANIMA_TARGET_AVX2 inline __m128 normalize3(__m128 v, __m128 fallback) {
  const __m128 len2 = _mm_dp_ps(v, v, 0x7F);
  const __m128 e = _mm_rsqrt_ps(len2);
  const __m128 inv = _mm_mul_ps(_mm_mul_ps(_mm_set1_ps(0.5f), e), _mm_fnmadd_ps(_mm_mul_ps(len2, e), e, _mm_set1_ps(3.0f)));
  return _mm_blendv_ps(fallback, _mm_mul_ps(v, inv), _mm_cmpgt_ps(len2, _mm_set1_ps(1e-30f)));
}
// xyz of v into out; lane 3 is written too when `spare`: the next vec3 of the same range follows
// and will be written later (only when outputs do not overlap inputs: see wide_stores).
ANIMA_TARGET_AVX2 inline void put3(vec3& out, __m128 v, bool spare) {
  if (spare) {
    _mm_storeu_ps(&out.x, v);
  } else {
    _mm_storel_pi(reinterpret_cast<__m64*>(&out.x), v);
    _mm_store_ss(&out.z, _mm_movehl_ps(v, v));
  }
}

// AVX2 + FMA: the blended matrix as two 256-bit registers (columns 0|1 and 2|3), two FMAs per
// influence; influences with weight 0 are multiplied in (branch-free; indices past the palette
// count as weight 0 at joint 0). N > 0: a compile-time influence count (the common 4).
template <int N>
ANIMA_TARGET_AVX2 void skin_range_avx2(const skin::LinearSkinningJob& job, std::size_t begin, std::size_t end, bool wide) {
  const std::uint32_t palette_size = static_cast<std::uint32_t>(job.palette.size());
  const std::uint32_t inf = N > 0 ? std::uint32_t(N) : job.influences;
  const bool do_normals = !job.out_normals.empty();
  const bool do_tangents = !job.out_tangents.empty();
  const float* pal = &job.palette[0][0][0];
  const float* weights = job.weights.data();
  const std::uint16_t* joints = job.joints.data();
  for (std::size_t v = begin; v < end; ++v) {
    __m256 m01 = _mm256_setzero_ps(), m23 = _mm256_setzero_ps();
    const std::size_t base = v * inf;
    for (std::uint32_t i = 0; i < inf; ++i) {
      const std::uint32_t j = joints[base + i];
      const bool inside = j < palette_size;
      const float* m = pal + 16 * static_cast<std::size_t>(inside ? j : 0u);
      const __m256 w = _mm256_set1_ps(inside ? weights[base + i] : 0.0f);
      m01 = _mm256_fmadd_ps(_mm256_loadu_ps(m), w, m01);
      m23 = _mm256_fmadd_ps(_mm256_loadu_ps(m + 8), w, m23);
    }
    const __m128 c0 = _mm256_castps256_ps128(m01), c1 = _mm256_extractf128_ps(m01, 1);
    const __m128 c2 = _mm256_castps256_ps128(m23), c3 = _mm256_extractf128_ps(m23, 1);
    const bool spare = wide && v + 1 < end;
    const float* p = &job.in_positions[v].x;
    const __m128 pos = _mm_fmadd_ps(c0, _mm_broadcast_ss(p), _mm_fmadd_ps(c1, _mm_broadcast_ss(p + 1), _mm_fmadd_ps(c2, _mm_broadcast_ss(p + 2), c3)));
    put3(job.out_positions[v], pos, spare);
    if (do_normals) {
      // Cofactor columns c1 x c2, c2 x c0 (two at once), c0 x c1.
      const __m256 k01 = cross3x2(_mm256_set_m128(c2, c1), _mm256_set_m128(c0, c2));
      const __m128 k0 = _mm256_castps256_ps128(k01), k1 = _mm256_extractf128_ps(k01, 1), k2 = cross3_avx(c0, c1);
      const float* n = &job.in_normals[v].x;
      const __m128 nrm = _mm_fmadd_ps(k0, _mm_broadcast_ss(n), _mm_fmadd_ps(k1, _mm_broadcast_ss(n + 1), _mm_mul_ps(k2, _mm_broadcast_ss(n + 2))));
      const __m128 in = _mm_setr_ps(n[0], n[1], n[2], 0.0f);
      put3(job.out_normals[v], normalize3(nrm, in), spare);
    }
    if (do_tangents) {
      const vec4& tin = job.in_tangents[v];
      const __m128 t = _mm_fmadd_ps(c0, _mm_set1_ps(tin.x), _mm_fmadd_ps(c1, _mm_set1_ps(tin.y), _mm_mul_ps(c2, _mm_set1_ps(tin.z))));
      const __m128 r = normalize3(t, _mm_setr_ps(tin.x, tin.y, tin.z, 0.0f));
      alignas(16) float f[4];
      _mm_store_ps(f, r);
      job.out_tangents[v] = vec4(f[0], f[1], f[2], tin.w);
    }
  }
}
#endif

#if ANIMA_RUNTIME_HAS_AVX2
// q.xyz x (q.xyz x v + q.w v) * 2 + v: v rotated by the unit quaternion q (x, y, z, w lanes).
ANIMA_TARGET_AVX2 inline __m128 rotate_q(__m128 q, __m128 v) {
  const __m128 qw = _mm_shuffle_ps(q, q, _MM_SHUFFLE(3, 3, 3, 3));
  const __m128 t = _mm_fmadd_ps(qw, v, cross3_avx(q, v));
  return _mm_fmadd_ps(_mm_set1_ps(2.0f), cross3_avx(q, t), v);
}

// Dual-quaternion skinning of a palette whose scale parts are uniform scales (rigid rigs). Per
// vertex the real parts of the influences are transposed so that their dots with the pivot
// (the first influence with weight) come out of four FMAs at once; the signed weights then scale
// (real | dual) with one 256-bit FMA each. Zero weights are multiplied in (branch-free).
template <int N>
ANIMA_TARGET_AVX2 void skin_dq_range_avx2(const skin::DualQuatSkinningJob& job, std::size_t begin, std::size_t end, bool wide) {
  static_assert(sizeof(skin::DualQuat) == 32, "real and dual quaternions back to back");
  const std::uint32_t palette_size = static_cast<std::uint32_t>(job.palette.size());
  const std::uint32_t inf = N > 0 ? std::uint32_t(N) : job.influences;
  const bool do_normals = !job.out_normals.empty();
  const bool do_tangents = !job.out_tangents.empty();
  const float* weights = job.weights.data();
  const std::uint16_t* joints = job.joints.data();
  const float* pal = &job.palette[0].dq.real.x;
  constexpr std::size_t kStride = sizeof(skin::DualQuatBone) / sizeof(float);
  for (std::size_t v = begin; v < end; ++v) {
    const std::size_t base = v * inf;
    // The pivot: the first influence with weight (weights are usually sorted: influence 0).
    std::uint32_t first = 0;
    while (first < inf && !(weights[base + first] != 0.0f && joints[base + first] < palette_size)) ++first;
    const bool spare = wide && v + 1 < end;
    if (first == inf) {  // no influence: the vertex stays where it is
      job.out_positions[v] = job.in_positions[v];
      if (do_normals) job.out_normals[v] = job.in_normals[v];
      if (do_tangents) job.out_tangents[v] = job.in_tangents[v];
      continue;
    }
    const __m128 pivot = _mm_loadu_ps(pal + kStride * joints[base + first]);
    __m256 acc = _mm256_setzero_ps();
    __m128 scale_acc = _mm_setzero_ps(), weight_acc = _mm_setzero_ps();  // the blended uniform scale
    for (std::uint32_t i0 = 0; i0 < inf; i0 += 4) {
      const float* b[4];
      float w[4];  // kept in registers: a vector load of four scalar stores would stall forwarding
      for (std::uint32_t k = 0; k < 4; ++k) {
        const std::uint32_t i = i0 + k;
        const bool ok_i = i < inf && joints[base + (i < inf ? i : 0)] < palette_size;
        b[k] = pal + kStride * (ok_i ? joints[base + i] : 0u);
        w[k] = ok_i ? weights[base + i] : 0.0f;
      }
      __m128 r0 = _mm_loadu_ps(b[0]), r1 = _mm_loadu_ps(b[1]), r2 = _mm_loadu_ps(b[2]), r3 = _mm_loadu_ps(b[3]);
      __m128 x = r0, y = r1, z = r2, ww = r3;
      _MM_TRANSPOSE4_PS(x, y, z, ww);
      const __m128 dots = _mm_fmadd_ps(_mm_shuffle_ps(pivot, pivot, 0x00), x,
                                       _mm_fmadd_ps(_mm_shuffle_ps(pivot, pivot, 0x55), y,
                                                    _mm_fmadd_ps(_mm_shuffle_ps(pivot, pivot, 0xAA), z,
                                                                 _mm_mul_ps(_mm_shuffle_ps(pivot, pivot, 0xFF), ww))));
      const __m128 w4 = _mm_setr_ps(w[0], w[1], w[2], w[3]);
      const __m128 signed_w = _mm_xor_ps(w4, _mm_and_ps(_mm_cmplt_ps(dots, _mm_setzero_ps()), _mm_set1_ps(-0.0f)));
      const __m256 sw = _mm256_set_m128(signed_w, signed_w);
      // Scale s of each influence (scale[0][0], 8 floats after the dual quaternion).
      const __m128 sc = _mm_setr_ps(b[0][8], b[1][8], b[2][8], b[3][8]);
      scale_acc = _mm_fmadd_ps(w4, sc, scale_acc);
      weight_acc = _mm_add_ps(weight_acc, w4);
      acc = _mm256_fmadd_ps(_mm256_loadu_ps(b[0]), _mm256_permute_ps(sw, 0x00), acc);
      acc = _mm256_fmadd_ps(_mm256_loadu_ps(b[1]), _mm256_permute_ps(sw, 0x55), acc);
      acc = _mm256_fmadd_ps(_mm256_loadu_ps(b[2]), _mm256_permute_ps(sw, 0xAA), acc);
      acc = _mm256_fmadd_ps(_mm256_loadu_ps(b[3]), _mm256_permute_ps(sw, 0xFF), acc);
    }
    __m128 r = _mm256_castps256_ps128(acc), d = _mm256_extractf128_ps(acc, 1);
    const __m128 len2 = _mm_dp_ps(r, r, 0xFF);
    const __m128 e = _mm_rsqrt_ps(len2);
    const __m128 inv = _mm_mul_ps(_mm_mul_ps(_mm_set1_ps(0.5f), e), _mm_fnmadd_ps(_mm_mul_ps(len2, e), e, _mm_set1_ps(3.0f)));
    r = _mm_mul_ps(r, inv);
    d = _mm_mul_ps(d, inv);
    // t = 2 (r.w d.xyz - d.w r.xyz + r.xyz x d.xyz)
    const __m128 rw = _mm_shuffle_ps(r, r, _MM_SHUFFLE(3, 3, 3, 3)), dw = _mm_shuffle_ps(d, d, _MM_SHUFFLE(3, 3, 3, 3));
    const __m128 t = _mm_mul_ps(_mm_set1_ps(2.0f), _mm_add_ps(_mm_fmsub_ps(rw, d, _mm_mul_ps(dw, r)), cross3_avx(r, d)));
    // Blended scale, divided by the weight sum as the reference does.
    alignas(16) float sa[4], wa[4];
    _mm_store_ps(sa, scale_acc);
    _mm_store_ps(wa, weight_acc);
    const float total = (wa[0] + wa[1]) + (wa[2] + wa[3]);
    float scale = (sa[0] + sa[1]) + (sa[2] + sa[3]);
    if (total > 0.0f && total != 1.0f) scale /= total;
    const float* p = &job.in_positions[v].x;
    const __m128 pin = _mm_mul_ps(_mm_setr_ps(p[0], p[1], p[2], 0.0f), _mm_set1_ps(scale));
    put3(job.out_positions[v], _mm_add_ps(rotate_q(r, pin), t), spare);
    if (do_normals) {
      // Renormalized like the reference: inputs need not be unit (morphed normals are not).
      const float* n = &job.in_normals[v].x;
      const __m128 nin = _mm_setr_ps(n[0], n[1], n[2], 0.0f);
      put3(job.out_normals[v], normalize3(rotate_q(r, nin), nin), spare);
    }
    if (do_tangents) {
      const vec4& tin = job.in_tangents[v];
      const __m128 t_in = _mm_setr_ps(tin.x, tin.y, tin.z, 0.0f);
      alignas(16) float f[4];
      _mm_store_ps(f, normalize3(rotate_q(r, t_in), t_in));
      job.out_tangents[v] = vec4(f[0], f[1], f[2], tin.w);
    }
  }
}
#endif

// 16-byte stores of a vec3 spill into the next element: allowed when no output stream overlaps
// an input stream (skinning in place then still reads every input before it is overwritten).
template <class Job>
bool wide_stores(const Job& job) {
  auto overlap = [](auto out, auto in) {
    if (out.empty() || in.empty()) return false;
    const auto* o0 = reinterpret_cast<const std::uint8_t*>(out.data());
    const auto* i0 = reinterpret_cast<const std::uint8_t*>(in.data());
    return o0 < i0 + in.size_bytes() && i0 < o0 + out.size_bytes();
  };
  for (auto out : {std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(job.out_positions.data()), job.out_positions.size_bytes()),
                   std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(job.out_normals.data()), job.out_normals.size_bytes())})
    for (auto in : {std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(job.in_positions.data()), job.in_positions.size_bytes()),
                    std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(job.in_normals.data()), job.in_normals.size_bytes()),
                    std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(job.in_tangents.data()), job.in_tangents.size_bytes())})
      if (overlap(out, in)) return false;
  return true;
}

// Whether every bone's scale/shear part is a uniform scale s * I (rigid rigs: s = 1; rigs whose
// importer folded a uniform unit scale into the root: any s): the SIMD path's case.
bool uniform_scale_palette(std::span<const skin::DualQuatBone> palette) {
  for (const skin::DualQuatBone& b : palette) {
    const float sc = b.scale[0][0];
    const float tol = 1e-5f * std::max(1.0f, std::abs(sc));
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r)
        if (!(std::abs(b.scale[c][r] - (c == r ? sc : 0.0f)) <= tol)) return false;
  }
  return true;
}

void skin_range(const skin::LinearSkinningJob& job, std::size_t begin, std::size_t end, SimdPath path, bool wide) {
#if ANIMA_RUNTIME_HAS_AVX2
  if (path == SimdPath::kAvx2) {
    if (job.influences == 4) return skin_range_avx2<4>(job, begin, end, wide);
    return skin_range_avx2<0>(job, begin, end, wide);
  }
#endif
  (void)wide;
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
  const bool wide = wide_stores(job);
  const std::size_t n = job.in_positions.size();
  if (!options.parallel || n <= options.grain) {
    skin_range(job, 0, n, path, wide);
    return ok();
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, options.grain == 0 ? 1 : options.grain),
                    [&](const tbb::blocked_range<std::size_t>& r) { skin_range(job, r.begin(), r.end(), path, wide); });
  return ok();
}

Status skin_dual_quat(const skin::DualQuatSkinningJob& job, const SkinningOptions& options) {
  ANIMA_CHECK(job.validate());
  const SimdPath path = resolve(options.path);
  const std::size_t n = job.in_positions.size();
  const bool fast = path == SimdPath::kAvx2 && uniform_scale_palette(job.palette);
  const bool wide = wide_stores(job);
  auto range = [&](std::size_t b, std::size_t e) {
#if ANIMA_RUNTIME_HAS_AVX2
    if (fast) return job.influences == 4 ? skin_dq_range_avx2<4>(job, b, e, wide) : skin_dq_range_avx2<0>(job, b, e, wide);
#endif
    (void)sub_job(job, b, e).run();  // validated already: cannot fail
  };
  (void)fast;
  if (!options.parallel || n <= options.grain) {
    range(0, n);
    return ok();
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, options.grain == 0 ? 1 : options.grain),
                    [&](const tbb::blocked_range<std::size_t>& r) { range(r.begin(), r.end()); });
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
