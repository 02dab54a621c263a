#pragma once
// SSE2 helpers shared by the runtime jobs (internal). Every function mirrors the scalar GLM /
// anima formula it replaces operation for operation, so results match the scalar path
// bit for bit except where a libm call is replaced by a polynomial (acos, sin).
#if defined(__SSE2__)
#define ANIMA_RUNTIME_HAS_SSE2 1
#include <emmintrin.h>
#else
#define ANIMA_RUNTIME_HAS_SSE2 0
#endif
// AVX2 + FMA code is compiled per function (target attributes) and chosen at run time.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define ANIMA_RUNTIME_HAS_AVX2 1
#define ANIMA_TARGET_AVX2 __attribute__((target("avx2,fma")))
#define ANIMA_TARGET_AVX512 __attribute__((target("avx512f,avx512dq,avx512vl,avx2,fma")))
#include <immintrin.h>
#else
#define ANIMA_RUNTIME_HAS_AVX2 0
#define ANIMA_TARGET_AVX2
#define ANIMA_TARGET_AVX512
#endif

#include "anima/runtime/runtime.h"

#if ANIMA_RUNTIME_HAS_SSE2
namespace anima::runtime::simd {

// The SSE2 code serves kSse2 and, where a job has no AVX2 version, kAvx2 and kAvx512.
inline bool is_sse2(SimdPath p) { return p == SimdPath::kSse2 || has_avx2(p); }

struct Quat4 {
  __m128 x, y, z, w;
};

inline __m128 select(__m128 mask, __m128 a, __m128 b) {  // mask ? a : b
  return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
}

// glm's quaternion dot: (w*w' + x*x') + (y*y' + z*z').
inline __m128 dot(const Quat4& a, const Quat4& b) {
  return _mm_add_ps(_mm_add_ps(_mm_mul_ps(a.w, b.w), _mm_mul_ps(a.x, b.x)),
                    _mm_add_ps(_mm_mul_ps(a.y, b.y), _mm_mul_ps(a.z, b.z)));
}

inline Quat4 scale(const Quat4& q, __m128 s) {
  return {_mm_mul_ps(q.x, s), _mm_mul_ps(q.y, s), _mm_mul_ps(q.z, s), _mm_mul_ps(q.w, s)};
}
inline Quat4 add(const Quat4& a, const Quat4& b) {
  return {_mm_add_ps(a.x, b.x), _mm_add_ps(a.y, b.y), _mm_add_ps(a.z, b.z), _mm_add_ps(a.w, b.w)};
}

// glm::normalize(quat): q / sqrt(dot(q, q)), identity for a zero quaternion.
inline Quat4 normalize(const Quat4& q) {
  const __m128 len = _mm_sqrt_ps(dot(q, q));
  const __m128 inv = _mm_div_ps(_mm_set1_ps(1.0f), len);
  const __m128 positive = _mm_cmpgt_ps(len, _mm_setzero_ps());
  return {select(positive, _mm_mul_ps(q.x, inv), _mm_setzero_ps()),
          select(positive, _mm_mul_ps(q.y, inv), _mm_setzero_ps()),
          select(positive, _mm_mul_ps(q.z, inv), _mm_setzero_ps()),
          select(positive, _mm_mul_ps(q.w, inv), _mm_set1_ps(1.0f))};
}

// asin on [0, 0.5] (Cephes asinf polynomial, about 1 ulp).
inline __m128 asin_small(__m128 x) {
  const __m128 z = _mm_mul_ps(x, x);
  __m128 p = _mm_set1_ps(4.2163199048e-2f);
  p = _mm_add_ps(_mm_mul_ps(p, z), _mm_set1_ps(2.4181311049e-2f));
  p = _mm_add_ps(_mm_mul_ps(p, z), _mm_set1_ps(4.5470025998e-2f));
  p = _mm_add_ps(_mm_mul_ps(p, z), _mm_set1_ps(7.4953002686e-2f));
  p = _mm_add_ps(_mm_mul_ps(p, z), _mm_set1_ps(1.6666752422e-1f));
  return _mm_add_ps(_mm_mul_ps(_mm_mul_ps(p, z), x), x);
}

// acos on [0, 1]: 2 asin(sqrt((1 - x) / 2)) above 0.5, pi/2 - asin(x) below (Cephes acosf).
inline __m128 acos_01(__m128 x) {
  const __m128 half = _mm_set1_ps(0.5f);
  const __m128 big = _mm_cmpgt_ps(x, half);
  const __m128 arg = select(big, _mm_sqrt_ps(_mm_mul_ps(half, _mm_sub_ps(_mm_set1_ps(1.0f), x))), x);
  const __m128 a = asin_small(arg);
  return select(big, _mm_add_ps(a, a), _mm_sub_ps(_mm_set1_ps(1.57079632679489662f), a));
}

// sin on [0, pi/2]: odd Taylor polynomial to x^11 (truncation below 6e-8 there).
inline __m128 sin_0_halfpi(__m128 x) {
  const __m128 x2 = _mm_mul_ps(x, x);
  __m128 p = _mm_set1_ps(-2.5052108385e-8f);
  p = _mm_add_ps(_mm_mul_ps(p, x2), _mm_set1_ps(2.7557319224e-6f));
  p = _mm_add_ps(_mm_mul_ps(p, x2), _mm_set1_ps(-1.9841269841e-4f));
  p = _mm_add_ps(_mm_mul_ps(p, x2), _mm_set1_ps(8.3333333333e-3f));
  p = _mm_add_ps(_mm_mul_ps(p, x2), _mm_set1_ps(-1.6666666667e-1f));
  p = _mm_add_ps(_mm_mul_ps(p, x2), _mm_set1_ps(1.0f));
  return _mm_mul_ps(p, x);
}

// anima::slerp_shortest, lane-wise. After the sign flip d >= 0, so theta is in [0, pi/2] and the
// sines' arguments too.
inline Quat4 slerp_shortest(const Quat4& a, Quat4 b, __m128 t) {
  const __m128 zero = _mm_setzero_ps();
  const __m128 neg = _mm_cmplt_ps(dot(a, b), zero);
  const __m128 sign = _mm_and_ps(neg, _mm_set1_ps(-0.0f));
  b = {_mm_xor_ps(b.x, sign), _mm_xor_ps(b.y, sign), _mm_xor_ps(b.z, sign), _mm_xor_ps(b.w, sign)};
  const __m128 one = _mm_set1_ps(1.0f);
  const __m128 d = _mm_min_ps(_mm_max_ps(dot(a, b), _mm_set1_ps(-1.0f)), one);
  const __m128 omt = _mm_sub_ps(one, t);
  // The caller renormalizes; the nlerp branch's own normalize only changes rounding.
  const Quat4 linear = add(scale(a, omt), scale(b, t));
  const __m128 near = _mm_cmpgt_ps(d, _mm_set1_ps(0.9995f));
  if (_mm_movemask_ps(near) == 0xF) return linear;
  const __m128 theta = acos_01(_mm_max_ps(d, zero));
  const __m128 s = sin_0_halfpi(theta);
  const __m128 inv_s = _mm_div_ps(one, s);
  const __m128 wa = _mm_mul_ps(sin_0_halfpi(_mm_mul_ps(omt, theta)), inv_s);
  const __m128 wb = _mm_mul_ps(sin_0_halfpi(_mm_mul_ps(t, theta)), inv_s);
  const Quat4 arc = add(scale(a, wa), scale(b, wb));
  return {select(near, linear.x, arc.x), select(near, linear.y, arc.y), select(near, linear.z, arc.z),
          select(near, linear.w, arc.w)};
}

// Column-major 4x4 product a * b as glm computes it: column i = ((a0 b_i0 + a1 b_i1) + a2 b_i2) + a3 b_i3.
inline void mat4_mul(const float* a, const float* b, float* out) {
  const __m128 a0 = _mm_loadu_ps(a), a1 = _mm_loadu_ps(a + 4), a2 = _mm_loadu_ps(a + 8), a3 = _mm_loadu_ps(a + 12);
  __m128 r[4];
  for (int i = 0; i < 4; ++i) {
    const float* bi = b + 4 * i;
    __m128 c = _mm_add_ps(_mm_mul_ps(a0, _mm_set1_ps(bi[0])), _mm_mul_ps(a1, _mm_set1_ps(bi[1])));
    c = _mm_add_ps(c, _mm_mul_ps(a2, _mm_set1_ps(bi[2])));
    r[i] = _mm_add_ps(c, _mm_mul_ps(a3, _mm_set1_ps(bi[3])));
  }
  // Stored after all loads so out may alias b.
  for (int i = 0; i < 4; ++i) _mm_storeu_ps(out + 4 * i, r[i]);
}

}  // namespace anima::runtime::simd
#endif
