// SoA pose jobs: blend, local-to-model, palette.
#include <cmath>
#include <string>

#include "anima/runtime/runtime.h"
#include "simd.h"

namespace anima::runtime {
namespace {

inline Transform lane(const SoaTransform& s, std::size_t l) {
  Transform x;
  x.translation = vec3(s.tx[l], s.ty[l], s.tz[l]);
  x.rotation = quat(s.qw[l], s.qx[l], s.qy[l], s.qz[l]);
  x.scale = vec3(s.sx[l], s.sy[l], s.sz[l]);
  return x;
}

inline void set_lane(SoaTransform& s, std::size_t l, const Transform& x) {
  s.tx[l] = x.translation.x; s.ty[l] = x.translation.y; s.tz[l] = x.translation.z;
  s.qx[l] = x.rotation.x; s.qy[l] = x.rotation.y; s.qz[l] = x.rotation.z; s.qw[l] = x.rotation.w;
  s.sx[l] = x.scale.x; s.sy[l] = x.scale.y; s.sz[l] = x.scale.z;
}

constexpr float kMinTotalWeight = 1e-6f;

}  // namespace

Status blend_soa(std::span<const BlendInput> inputs, std::span<const SoaTransform> rest,
                 std::span<SoaTransform> out, SimdPath path) {
  const std::size_t groups = out.size();
  if (rest.size() != groups)
    return make_error("runtime::blend_soa: rest pose has " + std::to_string(rest.size()) + " groups, output " +
                      std::to_string(groups));
  float total = 0.0f;
  int first = -1;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const float w = inputs[i].weight;
    if (!std::isfinite(w) || w < 0.0f)
      return make_error("runtime::blend_soa: input " + std::to_string(i) + " has weight " + std::to_string(w) +
                        " (weights must be finite and >= 0)");
    if (inputs[i].pose.size() != groups)
      return make_error("runtime::blend_soa: input " + std::to_string(i) + " has " +
                        std::to_string(inputs[i].pose.size()) + " groups, output " + std::to_string(groups));
    if (w > 0.0f) {
      total += w;
      if (first < 0) first = static_cast<int>(i);
    }
  }
  if (!(total >= kMinTotalWeight)) {
    for (std::size_t g = 0; g < groups; ++g) out[g] = rest[g];
    return ok();
  }
  const float inv_total = 1.0f / total;
  if (path == SimdPath::kAuto) path = best_path();
#if ANIMA_RUNTIME_HAS_SSE2
  if (path == SimdPath::kSse2) {
    using namespace simd;
    for (std::size_t g = 0; g < groups; ++g) {
      const SoaTransform& ref = inputs[static_cast<std::size_t>(first)].pose[g];
      const Quat4 rq{_mm_load_ps(ref.qx), _mm_load_ps(ref.qy), _mm_load_ps(ref.qz), _mm_load_ps(ref.qw)};
      __m128 tx = _mm_setzero_ps(), ty = tx, tz = tx, sx = tx, sy = tx, sz = tx;
      Quat4 q{tx, tx, tx, tx};
      for (const BlendInput& in : inputs) {
        if (!(in.weight > 0.0f)) continue;
        const SoaTransform& p = in.pose[g];
        const __m128 w = _mm_set1_ps(in.weight);
        tx = _mm_add_ps(tx, _mm_mul_ps(_mm_load_ps(p.tx), w));
        ty = _mm_add_ps(ty, _mm_mul_ps(_mm_load_ps(p.ty), w));
        tz = _mm_add_ps(tz, _mm_mul_ps(_mm_load_ps(p.tz), w));
        sx = _mm_add_ps(sx, _mm_mul_ps(_mm_load_ps(p.sx), w));
        sy = _mm_add_ps(sy, _mm_mul_ps(_mm_load_ps(p.sy), w));
        sz = _mm_add_ps(sz, _mm_mul_ps(_mm_load_ps(p.sz), w));
        const Quat4 pq{_mm_load_ps(p.qx), _mm_load_ps(p.qy), _mm_load_ps(p.qz), _mm_load_ps(p.qw)};
        const __m128 flip = _mm_and_ps(_mm_cmplt_ps(dot(rq, pq), _mm_setzero_ps()), _mm_set1_ps(-0.0f));
        q = add(q, scale(pq, _mm_xor_ps(w, flip)));
      }
      const __m128 inv = _mm_set1_ps(inv_total);
      SoaTransform& o = out[g];
      _mm_store_ps(o.tx, _mm_mul_ps(tx, inv)); _mm_store_ps(o.ty, _mm_mul_ps(ty, inv)); _mm_store_ps(o.tz, _mm_mul_ps(tz, inv));
      _mm_store_ps(o.sx, _mm_mul_ps(sx, inv)); _mm_store_ps(o.sy, _mm_mul_ps(sy, inv)); _mm_store_ps(o.sz, _mm_mul_ps(sz, inv));
      q = normalize(q);
      _mm_store_ps(o.qx, q.x); _mm_store_ps(o.qy, q.y); _mm_store_ps(o.qz, q.z); _mm_store_ps(o.qw, q.w);
    }
    return ok();
  }
#endif
  for (std::size_t g = 0; g < groups; ++g)
    for (std::size_t l = 0; l < kLanes; ++l) {
      const quat ref = lane(inputs[static_cast<std::size_t>(first)].pose[g], l).rotation;
      vec3 t(0.0f), s(0.0f);
      quat q(0.0f, 0.0f, 0.0f, 0.0f);
      for (const BlendInput& in : inputs) {
        if (!(in.weight > 0.0f)) continue;
        const Transform x = lane(in.pose[g], l);
        t += x.translation * in.weight;
        s += x.scale * in.weight;
        const float w = glm::dot(ref, x.rotation) < 0.0f ? -in.weight : in.weight;
        q = q + x.rotation * w;
      }
      set_lane(out[g], l, {t * inv_total, glm::normalize(q), s * inv_total});
    }
  return ok();
}

Status local_to_model_soa(const Skeleton& skeleton, std::span<const SoaTransform> local, std::span<mat4> model,
                          const mat4& root, SimdPath path) {
  const std::size_t n = skeleton.joint_count();
  if (local.size() != soa_size(n) || model.size() != n)
    return make_error("runtime::local_to_model_soa: local has " + std::to_string(local.size()) + " groups and model " +
                      std::to_string(model.size()) + " matrices; the skeleton needs " + std::to_string(soa_size(n)) +
                      " and " + std::to_string(n));
  const auto parents = skeleton.parents();
  if (path == SimdPath::kAuto) path = best_path();
#if ANIMA_RUNTIME_HAS_SSE2
  if (path == SimdPath::kSse2) {
    // Pass 1: every local matrix, four at a time, written where its model matrix goes.
    // Pass 2: the hierarchy in place (parents come first, so model[p] is final when j reads it).
    const __m128 one = _mm_set1_ps(1.0f), two = _mm_set1_ps(2.0f), zero = _mm_setzero_ps();
    for (std::size_t g = 0; g < local.size(); ++g) {
      const SoaTransform& s = local[g];
      const __m128 qx = _mm_load_ps(s.qx), qy = _mm_load_ps(s.qy), qz = _mm_load_ps(s.qz), qw = _mm_load_ps(s.qw);
      const __m128 qxx = _mm_mul_ps(qx, qx), qyy = _mm_mul_ps(qy, qy), qzz = _mm_mul_ps(qz, qz);
      const __m128 qxz = _mm_mul_ps(qx, qz), qxy = _mm_mul_ps(qx, qy), qyz = _mm_mul_ps(qy, qz);
      const __m128 qwx = _mm_mul_ps(qw, qx), qwy = _mm_mul_ps(qw, qy), qwz = _mm_mul_ps(qw, qz);
      const __m128 sx = _mm_load_ps(s.sx), sy = _mm_load_ps(s.sy), sz = _mm_load_ps(s.sz);
      __m128 c0[4] = {_mm_mul_ps(_mm_sub_ps(one, _mm_mul_ps(two, _mm_add_ps(qyy, qzz))), sx),
                      _mm_mul_ps(_mm_mul_ps(two, _mm_add_ps(qxy, qwz)), sx),
                      _mm_mul_ps(_mm_mul_ps(two, _mm_sub_ps(qxz, qwy)), sx), _mm_mul_ps(zero, sx)};
      __m128 c1[4] = {_mm_mul_ps(_mm_mul_ps(two, _mm_sub_ps(qxy, qwz)), sy),
                      _mm_mul_ps(_mm_sub_ps(one, _mm_mul_ps(two, _mm_add_ps(qxx, qzz))), sy),
                      _mm_mul_ps(_mm_mul_ps(two, _mm_add_ps(qyz, qwx)), sy), _mm_mul_ps(zero, sy)};
      __m128 c2[4] = {_mm_mul_ps(_mm_mul_ps(two, _mm_add_ps(qxz, qwy)), sz),
                      _mm_mul_ps(_mm_mul_ps(two, _mm_sub_ps(qyz, qwx)), sz),
                      _mm_mul_ps(_mm_sub_ps(one, _mm_mul_ps(two, _mm_add_ps(qxx, qyy))), sz), _mm_mul_ps(zero, sz)};
      __m128 c3[4] = {_mm_load_ps(s.tx), _mm_load_ps(s.ty), _mm_load_ps(s.tz), one};
      _MM_TRANSPOSE4_PS(c0[0], c0[1], c0[2], c0[3]);
      _MM_TRANSPOSE4_PS(c1[0], c1[1], c1[2], c1[3]);
      _MM_TRANSPOSE4_PS(c2[0], c2[1], c2[2], c2[3]);
      _MM_TRANSPOSE4_PS(c3[0], c3[1], c3[2], c3[3]);
      for (std::size_t l = 0; l < kLanes; ++l) {
        const std::size_t j = g * kLanes + l;
        if (j >= n) break;
        float* m = &model[j][0][0];
        _mm_storeu_ps(m, c0[l]);
        _mm_storeu_ps(m + 4, c1[l]);
        _mm_storeu_ps(m + 8, c2[l]);
        _mm_storeu_ps(m + 12, c3[l]);
      }
    }
    for (std::size_t j = 0; j < n; ++j) {
      const int p = parents[j];
      simd::mat4_mul(p < 0 ? &root[0][0] : &model[static_cast<std::size_t>(p)][0][0], &model[j][0][0], &model[j][0][0]);
    }
    return ok();
  }
#endif
  for (std::size_t j = 0; j < n; ++j) {
    const int p = parents[j];
    model[j] = (p < 0 ? root : model[static_cast<std::size_t>(p)]) * lane(local[j / kLanes], j % kLanes).to_matrix();
  }
  return ok();
}

Status build_palette(std::span<const mat4> model, std::span<const mat4> inverse_bind, std::span<mat4> palette,
                     SimdPath path) {
  if (model.size() != inverse_bind.size() || palette.size() != model.size())
    return make_error("runtime::build_palette: model (" + std::to_string(model.size()) + "), inverse bind (" +
                      std::to_string(inverse_bind.size()) + ") and palette (" + std::to_string(palette.size()) +
                      ") must have the same size");
  if (path == SimdPath::kAuto) path = best_path();
#if ANIMA_RUNTIME_HAS_SSE2
  if (path == SimdPath::kSse2) {
    for (std::size_t j = 0; j < model.size(); ++j)
      simd::mat4_mul(&model[j][0][0], &inverse_bind[j][0][0], &palette[j][0][0]);
    return ok();
  }
#endif
  for (std::size_t j = 0; j < model.size(); ++j) palette[j] = model[j] * inverse_bind[j];
  return ok();
}

}  // namespace anima::runtime
