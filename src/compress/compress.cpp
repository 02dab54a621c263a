#include "anima/compress/compress.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define ANIMA_COMPRESS_AVX2 1
#define ANIMA_COMPRESS_TARGET_AVX2 __attribute__((target("avx2,fma")))
#else
#define ANIMA_COMPRESS_AVX2 0
#endif

namespace anima {
namespace {

constexpr std::uint32_t kMagic = 0x504d4341;  // "ACMP"
constexpr std::uint32_t kLayoutVersion = 3;
// Frames per segment: each animated track narrows its range per segment (8 bits per bound and
// component, relative to the track range), so keys spend their bits on the segment's spread only.
constexpr std::uint32_t kSegmentFrames = 16;
constexpr std::uint32_t kSegmentBytes = 6;
constexpr std::uint8_t kSegmented = 0x80;  // AnimTrack::type flag: the track has segment bounds
constexpr std::uint8_t kAllKept = 0x40;    // AnimTrack::type flag: every grid key kept, no bitset
// AnimTrack::type flag: a bit rate per segment (one byte each) instead of the track's one, and
// per 64-frame word the bit offset of its first key within the track's keys (plus one entry past
// the last word: the track's length in bits), so any key is found with at most four popcounts.
// Such a track has no ranks.
constexpr std::uint8_t kSegRates = 0x20;
constexpr std::uint32_t kSegmentsPerWord = 64 / kSegmentFrames;
static_assert(64 % kSegmentFrames == 0 && kSegmentFrames == 16);
// Bounds of a track without segments: the whole track range.
constexpr std::uint8_t kFullRange[kSegmentBytes] = {0, 0, 0, 255, 255, 255};
constexpr std::uint32_t kMaxSamples = 65535;
constexpr std::uint64_t kMaxCells = 4u << 20;  // samples x joints the builder accepts (~1 GB)
constexpr int kRawBits = 32;

enum TrackType : std::uint8_t { kT = 0, kR = 1, kS = 2 };
enum TrackKind : std::uint8_t { kDefault = 0, kConstant = 1, kAnimated = 2 };

struct Header {
  std::uint32_t magic, version, joint_count, sample_count;
  float sample_rate, duration;
  std::uint32_t name_len, const_count, anim_count;
  std::uint32_t off_kinds, off_const, off_anim, off_bitsets, off_ranks, off_segs, off_rates, off_woffs, off_stream,
      total;
};

// Keys of animated track i start in the stream where track i - 1's end: sample() walks the
// tracks in order anyway, so no per-track offset is stored.
struct AnimTrack {
  std::uint16_t kept;
  std::uint8_t bits;
  std::uint8_t type;
  float min[3];
  float ext[3];
};
static_assert(sizeof(AnimTrack) == 28);

// ---- quantization shared by builder and sampler (the builder evaluates what sample decodes) ----

inline std::uint32_t max_code(int bits) { return bits >= 32 ? 0xffffffffu : ((1u << bits) - 1u); }

inline std::uint32_t quantize(float v, float mn, float ext, int bits) {
  if (bits == kRawBits) return std::bit_cast<std::uint32_t>(v);
  if (!(ext > 0.0f)) return 0;
  const double q = std::round((double(v) - mn) / ext * max_code(bits));
  return std::uint32_t(std::clamp(q, 0.0, double(max_code(bits))));
}

// 1 / (2^bits - 1): a table so that decoding multiplies instead of dividing.
struct InverseSteps {
  float v[33];
  constexpr InverseSteps() : v{} {
    for (int b = 1; b < 32; ++b) v[b] = 1.0f / float((1u << b) - 1u);
  }
};
constexpr InverseSteps kInverseSteps;

inline float dequantize(std::uint32_t code, float mn, float ext, int bits) {
  if (bits == kRawBits) return std::bit_cast<float>(code);
  return mn + float(code) * (ext * kInverseSteps.v[bits]);
}

// Smallest-three: drop the largest |component| (made positive), keep the other three in order.
inline int largest_index(const quat& q) {
  const float a[4] = {std::abs(q.x), std::abs(q.y), std::abs(q.z), std::abs(q.w)};
  int best = 0;
  for (int i = 1; i < 4; ++i)
    if (a[i] > a[best]) best = i;
  return best;
}

inline void smallest_three(const quat& q, int largest, float out[3]) {
  const float c[4] = {q.x, q.y, q.z, q.w};
  const float sign = c[largest] < 0.0f ? -1.0f : 1.0f;
  int k = 0;
  for (int i = 0; i < 4; ++i)
    if (i != largest) out[k++] = c[i] * sign;
}

// Where the three kept components go, by the index of the dropped one.
constexpr std::uint8_t kKeptSlots[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};

[[gnu::always_inline]] inline quat from_smallest_three(int largest, const float s[3]) {
  float c[4];
  const float sum = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
  c[kKeptSlots[largest][0]] = s[0];
  c[kKeptSlots[largest][1]] = s[1];
  c[kKeptSlots[largest][2]] = s[2];
  // Unit length by construction unless quantization pushed the three past 1: renormalize then only.
  c[largest] = std::sqrt(std::max(0.0f, 1.0f - sum));
  const quat q(c[3], c[0], c[1], c[2]);
  return sum > 1.0f ? q * (1.0f / std::sqrt(sum)) : q;
}

inline quat from_xyz_positive_w(const float v[3]) {
  const float w = std::sqrt(std::max(0.0f, 1.0f - v[0] * v[0] - v[1] * v[1] - v[2] * v[2]));
  return glm::normalize(quat(w, v[0], v[1], v[2]));
}

[[gnu::always_inline]] inline quat nlerp(const quat& a, const quat& b, float t) {
  const float d = glm::dot(a, b);
  const quat bb = d < 0.0f ? -b : b;
  const quat q(a.w + (bb.w - a.w) * t, a.x + (bb.x - a.x) * t, a.y + (bb.y - a.y) * t, a.z + (bb.z - a.z) * t);
  return q * (1.0f / std::sqrt(glm::dot(q, q)));
}

// ---- bit stream ----

// Population count without a libgcc call (the build targets baseline x86-64, no POPCNT).
[[gnu::always_inline]] inline std::uint32_t popcount64(std::uint64_t v) {
  v = v - ((v >> 1) & 0x5555555555555555ull);
  v = (v & 0x3333333333333333ull) + ((v >> 2) & 0x3333333333333333ull);
  v = (v + (v >> 4)) & 0x0f0f0f0f0f0f0f0full;
  return std::uint32_t((v * 0x0101010101010101ull) >> 56);
}

inline std::uint64_t read_bits(const std::uint8_t* stream, std::uint64_t bit, int count) {
  std::uint64_t word;
  std::memcpy(&word, stream + (bit >> 3), 8);
  word >>= (bit & 7);
  return count >= 64 ? word : (word & ((std::uint64_t(1) << count) - 1));
}

struct BitWriter {
  std::vector<std::uint8_t> bytes;
  std::uint64_t bit = 0;
  void put(std::uint64_t value, int count) {
    for (int i = 0; i < count; ++i, ++bit) {
      if ((bit >> 3) >= bytes.size()) bytes.push_back(0);
      if ((value >> i) & 1u) bytes[bit >> 3] |= std::uint8_t(1u << (bit & 7));
    }
  }
};

inline int key_bits(int type, int bits) { return 3 * bits + (type == kR ? 2 : 0); }

// Range of component c inside a segment: [lo, lo + ext], from the segment's two 8-bit bounds.
inline void segment_range(const float mn[3], const float ext[3], const std::uint8_t* seg, int c, float& lo, float& e) {
  const float step = ext[c] * (1.0f / 255.0f);
  lo = mn[c] + float(seg[c]) * step;
  e = float(seg[3 + c]) * step;
}

inline bool valid_bits(unsigned bits) { return (bits >= 1 && bits <= 20) || bits == kRawBits; }

// The three components of the key at bit `at` of the stream (after the 2-bit largest index for
// rotations), quantized with `bits` inside segment bounds `seg`. Up to 18 bits a component, one
// 64-bit load holds the whole key (2 + 54 bits plus a shift of at most 7).
[[gnu::always_inline]] inline void decode3(const std::uint8_t* stream, std::uint64_t at, const std::uint8_t* seg,
                                           const AnimTrack& a, int bits, bool rotation, float out[3], int& largest) {
  std::uint64_t word;
  std::memcpy(&word, stream + (at >> 3), 8);
  word >>= (at & 7);
  largest = int(word & 3);
  const int skip = rotation ? 2 : 0;
  if (bits <= 18) {
    word >>= skip;
    const std::uint64_t mask = (std::uint64_t(1) << bits) - 1;
    for (int c = 0; c < 3; ++c) {
      float lo, e;
      segment_range(a.min, a.ext, seg, c, lo, e);
      out[c] = dequantize(std::uint32_t((word >> (c * bits)) & mask), lo, e, bits);
    }
  } else {
    for (int c = 0; c < 3; ++c) {
      float lo, e;
      segment_range(a.min, a.ext, seg, c, lo, e);
      out[c] = dequantize(std::uint32_t(read_bits(stream, at + skip + std::uint64_t(c) * bits, bits)), lo, e, bits);
    }
  }
}

[[gnu::always_inline]] inline vec3 decode_vec(const std::uint8_t* stream, std::uint64_t at, const std::uint8_t* seg,
                                              const AnimTrack& a, int bits) {
  float v[3];
  int unused;
  decode3(stream, at, seg, a, bits, false, v, unused);
  return vec3(v[0], v[1], v[2]);
}

[[gnu::always_inline]] inline quat decode_quat(const std::uint8_t* stream, std::uint64_t at, const std::uint8_t* seg,
                                               const AnimTrack& a, int bits) {
  float v[3];
  int largest;
  decode3(stream, at, seg, a, bits, true, v, largest);
  return from_smallest_three(largest, v);
}

// Bit offset (within its track) of the kept key at frame k of a per-segment-rate track: the
// word's offset plus the keys of the word's earlier segments and of k's segment before k.
// `word` is the key bitset word of k (all ones when every key is kept).
[[gnu::always_inline]] inline std::uint64_t seg_key_offset(std::uint64_t word, const std::uint32_t* woffs,
                                                          const std::uint8_t* rates, int type, std::uint32_t k) {
  const std::uint32_t w = k >> 6, lane_k = (k >> 4) & 3;
  const std::uint64_t below = word & ((std::uint64_t(1) << (k & 63)) - 1);
  // Kept keys below k per 16-frame lane of the word (SWAR popcount stopped at 16-bit sums).
  std::uint64_t v = below - ((below >> 1) & 0x5555555555555555ull);
  v = (v & 0x3333333333333333ull) + ((v >> 2) & 0x3333333333333333ull);
  v = (v + (v >> 4)) & 0x0f0f0f0f0f0f0f0full;
  v = (v + (v >> 8)) & 0x00ff00ff00ff00ffull;
  const std::uint8_t* r = rates + w * kSegmentsPerWord;
  std::uint64_t off = woffs[w];
  for (std::uint32_t l = 0; l <= lane_k; ++l) off += ((v >> (16 * l)) & 0xffu) * std::uint64_t(key_bits(type, r[l]));
  return off;
}

const Header& header(const std::uint8_t* d) { return *reinterpret_cast<const Header*>(d); }

// ---- affine helpers for the builder's metric ----

struct Affine {
  glm::mat3 m{1.0f};  // rotation * scale
  vec3 t{0.0f};
};

inline Affine to_affine(const Transform& x) {
  Affine a;
  a.m = glm::mat3_cast(x.rotation);
  a.m[0] *= x.scale.x;
  a.m[1] *= x.scale.y;
  a.m[2] *= x.scale.z;
  a.t = x.translation;
  return a;
}

inline Affine mul(const Affine& a, const Affine& b) { return {a.m * b.m, a.m * b.t + a.t}; }

// Largest displacement of the three virtual vertices (origin + d * column).
inline float vertex_error(const Affine& a, const Affine& b, float d) {
  const vec3 dt = a.t - b.t;
  float e = 0.0f;
  for (int c = 0; c < 3; ++c) e = std::max(e, glm::length(dt + d * (a.m[c] - b.m[c])));
  return e;
}

inline float vertex_error(const mat4& a, const mat4& b, float d) {
  const vec3 dt = vec3(a[3]) - vec3(b[3]);
  float e = 0.0f;
  for (int c = 0; c < 3; ++c) e = std::max(e, glm::length(dt + d * (vec3(a[c]) - vec3(b[c]))));
  return e;
}

Status check_options(const compress::Options& o) {
  auto bad = [](float v) { return !std::isfinite(v) || !(v > 0.0f); };
  if (bad(o.error_cm)) return make_error("error bound must be a finite number > 0 cm, got " + std::to_string(o.error_cm), "error_cm");
  if (bad(o.unit_m)) return make_error("unit must be a finite number > 0 m, got " + std::to_string(o.unit_m), "unit_m");
  if (bad(o.vertex_distance_cm))
    return make_error("virtual vertex distance must be finite and > 0 cm", "vertex_distance_cm");
  if (!std::isfinite(o.sample_rate_hz) || o.sample_rate_hz < 0.0f || o.sample_rate_hz > 10000.0f)
    return make_error("sample rate must be 0 (auto) or in (0, 10000] Hz", "sample_rate_hz");
  return ok();
}

template <class V>
void add_intervals(const Keyframes<V>& k, std::vector<float>& out) {
  for (std::size_t i = 1; i < k.times.size(); ++i) out.push_back(k.times[i] - k.times[i - 1]);
}

template <class V>
void add_times(const Keyframes<V>& k, std::vector<float>& out) {
  out.insert(out.end(), k.times.begin(), k.times.end());
}

// The source's frame rate: the lowest common rate whose frames carry (nearly) every key time.
// Sparse exports (keys on every other frame, a few off-frame keys) still land on their real rate
// that way, where the key spacing alone would say half of it. Keys off any common grid: the
// lowest common rate at or above both 30 Hz and the median key rate.
float source_rate(const Clip& clip) {
  static constexpr float kRates[] = {24, 25, 30, 48, 50, 60, 90, 100, 120, 240};
  std::vector<float> times, intervals;
  for (const JointTrack& t : clip.joints) {
    add_times(t.translation, times);
    add_times(t.rotation, times);
    add_times(t.scale, times);
    add_intervals(t.translation, intervals);
    add_intervals(t.rotation, intervals);
    add_intervals(t.scale, intervals);
  }
  if (intervals.empty()) return 30.0f;
  for (float r : kRates) {
    std::size_t on = 0;
    for (float t : times) on += std::abs(double(t) * r - std::round(double(t) * r)) < 0.01;
    if (double(on) >= 0.99 * double(times.size())) return r;
  }
  std::nth_element(intervals.begin(), intervals.begin() + std::ptrdiff_t(intervals.size() / 2), intervals.end());
  const float median_rate = 1.0f / intervals[intervals.size() / 2];
  for (float r : kRates)  // 1% slack: "Frame Time: 0.008333" is 120 Hz, not 120.005
    if (r >= 30.0f && r >= 0.99f * median_rate) return r;
  return 240.0f;
}


// ---- builder ----

// One track being decided: its kind, and for animated tracks the dequantized value of every
// grid key (valid where kept) plus the integer codes written out at the end.
struct TrackState {
  TrackKind kind = kAnimated;
  int bits = kRawBits;
  float mn[3] = {0, 0, 0}, ext[3] = {0, 0, 0};
  vec3 constant_v{0.0f};
  quat constant_q{1, 0, 0, 0};
  std::vector<std::uint8_t> kept;    // per grid frame
  std::vector<vec3> vdec;            // decoded translation / scale per frame
  std::vector<quat> qdec;            // decoded rotation per frame
  std::vector<std::uint32_t> codes;  // 3 per frame (+ largest index for rotations in codes_idx)
  std::vector<std::uint8_t> largest;
  std::vector<std::uint8_t> segs;    // kSegmentBytes per segment
  std::vector<float> st;             // 3 source values per frame (smallest-three for rotations)
  std::vector<std::uint8_t> seg_bits;  // bit rate per segment (all `bits` unless seg_rates)
  bool segmented = false;
  bool seg_rates = false;
};

class Builder {
 public:
  Builder(const Clip& clip, const Skeleton& skel, const compress::Options& o, float bound_units, float d_units,
          std::uint32_t n, float rate)
      : clip_(clip), skel_(skel), opt_(o), bound_(bound_units), d_(d_units), n_(n), rate_(rate),
        j_count_(skel.joint_count()) {}

  void resample() {
    raw_local_.resize(std::size_t(n_) * j_count_);
    raw_aff_.resize(raw_local_.size());
    raw_model_.resize(raw_local_.size());
    comp_model_.resize(raw_local_.size());
    for (std::uint32_t f = 0; f < n_; ++f) {
      std::span<Transform> loc(&raw_local_[std::size_t(f) * j_count_], j_count_);
      (void)clip::sample(clip_, skel_, time_of(f), loc);
      for (std::size_t j = 0; j < j_count_; ++j) {
        Transform& x = loc[j];
        x.rotation = glm::normalize(x.rotation);
        raw_aff_[idx(f, j)] = to_affine(x);
        const int p = skel_.parent(j);
        raw_model_[idx(f, j)] = p < 0 ? raw_aff_[idx(f, j)] : mul(raw_model_[idx(f, std::size_t(p))], raw_aff_[idx(f, j)]);
      }
    }
    // Subtrees (descendants in increasing index order) and levels / heights for the budget split.
    subtree_.assign(j_count_, {});
    level_.assign(j_count_, 0);
    height_.assign(j_count_, 0);
    for (std::size_t j = 0; j < j_count_; ++j) {
      const int p = skel_.parent(j);
      if (p >= 0) level_[j] = level_[std::size_t(p)] + 1;
    }
    for (std::size_t j = j_count_; j-- > 0;) {
      for (int a = skel_.parent(j), below = 1; a >= 0; a = skel_.parent(std::size_t(a)), ++below) {
        subtree_[std::size_t(a)].push_back(std::uint32_t(j));
        height_[std::size_t(a)] = std::max(height_[std::size_t(a)], below);
      }
    }
    for (auto& s : subtree_) std::reverse(s.begin(), s.end());
    tmp_.resize(j_count_);
  }

  float time_of(std::uint32_t f) const {
    return n_ <= 1 ? 0.0f : (f == n_ - 1 ? clip_.duration_s : float(f) / rate_);
  }

  // Decides every track, joint by joint from the root down.
  void build(float bound_scale) {
    tracks_.assign(j_count_ * 3, {});
    for (std::size_t j = 0; j < j_count_; ++j) decide_joint(j, bound_scale);
  }

  std::vector<TrackState> tracks_;

  const std::vector<Transform>& raw_local() const { return raw_local_; }

 private:
  std::size_t idx(std::uint32_t f, std::size_t j) const { return std::size_t(f) * j_count_ + j; }

  // Local transform of joint j at frame f under the current states of its three tracks.
  Transform local_at(std::size_t j, std::uint32_t f) const {
    Transform x;
    const Transform& rest = skel_.rest_pose()[j];
    const TrackState* s = &tracks_[j * 3];
    x.translation = vec_at(s[kT], f, rest.translation, raw_local_[idx(f, j)].translation);
    x.rotation = quat_at(s[kR], f, rest.rotation, raw_local_[idx(f, j)].rotation);
    x.scale = vec_at(s[kS], f, rest.scale, raw_local_[idx(f, j)].scale);
    return x;
  }

  // Neighbouring kept keys of frame f (f itself when kept).
  void neighbours(const TrackState& s, std::uint32_t f, std::uint32_t& a, std::uint32_t& b) const {
    a = f;
    while (!s.kept[a]) --a;
    b = f;
    while (!s.kept[b]) ++b;
  }

  vec3 vec_at(const TrackState& s, std::uint32_t f, const vec3& rest, const vec3& raw) const {
    if (s.kind == kDefault) return rest;
    if (s.kind == kConstant) return s.constant_v;
    if (s.vdec.empty()) return raw;
    std::uint32_t a, b;
    neighbours(s, f, a, b);
    if (a == b) return s.vdec[a];
    const float t = float(f - a) / float(b - a);
    return s.vdec[a] + (s.vdec[b] - s.vdec[a]) * t;
  }

  quat quat_at(const TrackState& s, std::uint32_t f, const quat& rest, const quat& raw) const {
    if (s.kind == kDefault) return rest;
    if (s.kind == kConstant) return s.constant_q;
    if (s.qdec.empty()) return raw;
    std::uint32_t a, b;
    neighbours(s, f, a, b);
    if (a == b) return s.qdec[a];
    return nlerp(s.qdec[a], s.qdec[b], float(f - a) / float(b - a));
  }

  // Max error over joint j's subtree for frames [f0, f1] with j under its current state,
  // ancestors compressed, descendants raw. Stops early once above `limit`.
  float subtree_error(std::size_t j, std::uint32_t f0, std::uint32_t f1, float limit) {
    float worst = 0.0f;
    const int p = skel_.parent(j);
    for (std::uint32_t f = f0; f <= f1; ++f) {
      const Affine lj = to_affine(local_at(j, f));
      tmp_[j] = p < 0 ? lj : mul(comp_model_[idx(f, std::size_t(p))], lj);
      worst = std::max(worst, vertex_error(tmp_[j], raw_model_[idx(f, j)], d_));
      for (std::uint32_t k : subtree_[j]) {
        tmp_[k] = mul(tmp_[std::size_t(skel_.parent(k))], raw_aff_[idx(f, k)]);
        worst = std::max(worst, vertex_error(tmp_[k], raw_model_[idx(f, k)], d_));
      }
      if (worst > limit) return worst;
    }
    return worst;
  }

  float full_error(std::size_t j, float limit) { return subtree_error(j, 0, n_ - 1, limit); }

  // Source values, ranges and segment bounds of an animated track (after `segmented` is set).
  void prepare_track(std::size_t j, int type) {
    TrackState& s = tracks_[j * 3 + type];
    s.codes.assign(std::size_t(n_) * 3, 0);
    s.st.assign(std::size_t(n_) * 3, 0.0f);
    s.seg_bits.assign((n_ + kSegmentFrames - 1) / kSegmentFrames, std::uint8_t(kRawBits));
    if (type == kR) {
      s.largest.assign(n_, 0);
      s.qdec.resize(n_);
      for (std::uint32_t f = 0; f < n_; ++f) {
        const quat& q = raw_local_[idx(f, j)].rotation;
        s.largest[f] = std::uint8_t(largest_index(q));
        smallest_three(q, s.largest[f], &s.st[std::size_t(f) * 3]);
      }
    } else {
      s.vdec.resize(n_);
      for (std::uint32_t f = 0; f < n_; ++f) {
        const vec3& v = type == kT ? raw_local_[idx(f, j)].translation : raw_local_[idx(f, j)].scale;
        for (int c = 0; c < 3; ++c) s.st[f * 3 + c] = v[c];
      }
    }
    range(s.st, s);
  }

  // Quantizes segments [g0, g1) of a prepared track at `bits`, filling codes and decoded values.
  void quantize_segments(TrackState& s, int type, std::uint32_t g0, std::uint32_t g1, int bits) const {
    for (std::uint32_t g = g0; g < g1; ++g) {
      s.seg_bits[g] = std::uint8_t(bits);
      const std::uint8_t* seg = &s.segs[std::size_t(g) * kSegmentBytes];
      float lo[3], e[3];
      for (int c = 0; c < 3; ++c) segment_range(s.mn, s.ext, seg, c, lo[c], e[c]);
      for (std::uint32_t f = g * kSegmentFrames; f < std::min(n_, (g + 1) * kSegmentFrames); ++f) {
        float v[3];
        for (int c = 0; c < 3; ++c) {
          s.codes[f * 3 + c] = quantize(s.st[f * 3 + c], lo[c], e[c], bits);
          v[c] = dequantize(s.codes[f * 3 + c], lo[c], e[c], bits);
        }
        if (type == kR) s.qdec[f] = from_smallest_three(s.largest[f], v);
        else s.vdec[f] = vec3(v[0], v[1], v[2]);
      }
    }
  }

  // Quantizes a prepared animated track at `bits` throughout (all keys kept).
  void quantize_track(std::size_t j, int type, int bits) {
    TrackState& s = tracks_[j * 3 + type];
    s.bits = bits;
    quantize_segments(s, type, 0, std::uint32_t(s.seg_bits.size()), bits);
  }

  void range(const std::vector<float>& st, TrackState& s) const {
    for (int c = 0; c < 3; ++c) {
      float lo = st[c], hi = st[c];
      for (std::uint32_t f = 0; f < n_; ++f) {
        lo = std::min(lo, st[f * 3 + c]);
        hi = std::max(hi, st[f * 3 + c]);
      }
      s.mn[c] = lo;
      s.ext[c] = hi - lo;
    }
    // Segment bounds: rounded outwards to the 8-bit grid of the track range.
    const std::uint32_t segments = (n_ + kSegmentFrames - 1) / kSegmentFrames;
    s.segs.clear();
    for (std::uint32_t g = 0; g < segments; ++g) s.segs.insert(s.segs.end(), kFullRange, kFullRange + kSegmentBytes);
    for (std::uint32_t g = 0; s.segmented && g < segments; ++g) {
      for (int c = 0; c < 3; ++c) {
        if (!(s.ext[c] > 0.0f)) continue;
        float lo = std::numeric_limits<float>::infinity(), hi = -lo;
        for (std::uint32_t f = g * kSegmentFrames; f < std::min(n_, (g + 1) * kSegmentFrames); ++f) {
          lo = std::min(lo, st[f * 3 + c]);
          hi = std::max(hi, st[f * 3 + c]);
        }
        const double a = std::floor((double(lo) - s.mn[c]) / s.ext[c] * 255.0);
        const double b = std::ceil((double(hi) - s.mn[c]) / s.ext[c] * 255.0);
        const int qa = int(std::clamp(a, 0.0, 255.0));
        const int qb = int(std::clamp(b, double(qa), 255.0));
        std::uint8_t* seg = &s.segs[std::size_t(g) * kSegmentBytes];
        seg[c] = std::uint8_t(qa);
        seg[3 + c] = std::uint8_t(qb - qa);
      }
    }
  }

  static std::size_t track_bytes(const TrackState& s, int type, std::uint32_t n) {
    if (s.kind == kDefault) return 0;
    if (s.kind == kConstant) return 12;
    std::size_t kept = 0;
    for (auto k : s.kept) kept += k;
    const std::size_t words = (n + 63) / 64;
    const std::size_t segments = (n + kSegmentFrames - 1) / kSegmentFrames;
    const bool all = kept == n;
    std::size_t key_total = 0;
    if (s.seg_rates) {
      for (std::uint32_t f = 0; f < n; ++f)
        if (s.kept[f]) key_total += std::size_t(key_bits(type, s.seg_bits[f / kSegmentFrames]));
    } else {
      key_total = kept * std::size_t(key_bits(type, s.bits));
    }
    return sizeof(AnimTrack) + (all ? 0 : words * (s.seg_rates ? 8 : 10)) +
           (s.segmented ? segments * kSegmentBytes : 0) + (s.seg_rates ? segments + (words + 1) * 4 : 0) +
           (key_total + 7) / 8;
  }

  void decide_joint(std::size_t j, float bound_scale) {
    // Budget: a joint at level L whose subtree is H levels deep may bring its subtree's error up
    // to sqrt((L + 1) / (L + H + 1)) of the bound, leaving the rest to the joints below it (the
    // square root favours ancestors, whose errors are the most expensive to avoid; measured
    // 2-4% smaller than the linear split on the pab and CMU clips).
    const float limit = bound_ * bound_scale * std::sqrt(float(level_[j] + 1) / float(level_[j] + height_[j] + 1));
    TrackState* s = &tracks_[j * 3];
    const JointTrack& raw = clip_.joints[j];
    for (int t = 0; t < 3; ++t) {
      s[t] = {};
      s[t].kept.assign(n_, 1);
    }
    // Tracks the raw clip leaves empty hold the rest pose: exactly representable.
    if (raw.translation.empty()) s[kT].kind = kDefault;
    if (raw.rotation.empty()) s[kR].kind = kDefault;
    if (raw.scale.empty()) s[kS].kind = kDefault;

    // 1. Default, then constant (first-frame value, stored as floats), one track at a time.
    const int order[3] = {kR, kT, kS};
    for (int t : order) {
      if (s[t].kind != kAnimated) continue;
      TrackState saved = s[t];
      s[t].kind = kDefault;
      if (full_error(j, limit) <= limit) continue;
      s[t].kind = kConstant;
      if (t == kR) {
        quat q = raw_local_[idx(0, j)].rotation;
        if (q.w < 0.0f) q = -q;
        const float v[3] = {q.x, q.y, q.z};
        s[t].constant_q = from_xyz_positive_w(v);
      } else {
        s[t].constant_v = t == kT ? raw_local_[idx(0, j)].translation : raw_local_[idx(0, j)].scale;
      }
      if (full_error(j, limit) <= limit) continue;
      s[t] = std::move(saved);
    }

    // 2. + 3. Quantize, then remove keys; try a few splits of the budget between the two and
    // keep the smallest.
    bool any_animated = false;
    for (int t = 0; t < 3; ++t) any_animated |= s[t].kind == kAnimated;
    if (!any_animated) {
      commit(j);
      return;
    }
    const float base = full_error(j, limit);
    TrackState best[3];
    std::size_t best_bytes = SIZE_MAX;
    for (int variant = 0; variant < 9; ++variant) {
      const float beta = (variant % 3 == 0) ? 0.35f : (variant % 3 == 1 ? 0.7f : 1.0f);
      for (int t = 0; t < 3; ++t) {
        s[t].segmented = variant >= 3;
        s[t].seg_rates = variant >= 6;
      }
      if (variant >= 3 && n_ <= kSegmentFrames) break;  // one segment: the track range already is its range
      for (int t = 0; t < 3; ++t)
        if (s[t].kind == kAnimated) prepare_track(j, t);
      const float qlimit = base + (limit - base) * beta;
      choose_bits(j, qlimit);
      if (variant >= 6) choose_segment_bits(j, qlimit);
      reduce_keys(j, limit);
      // Removing a few keys can cost more (the kept-key bitset) than it saves: put them back
      // when that is smaller and still verified.
      for (int t = 0; t < 3; ++t) {
        if (s[t].kind != kAnimated) continue;
        std::vector<std::uint8_t> reduced = s[t].kept;
        const std::size_t reduced_bytes = track_bytes(s[t], t, n_);
        s[t].kept.assign(n_, 1);
        if (track_bytes(s[t], t, n_) >= reduced_bytes || full_error(j, limit) > limit) s[t].kept = std::move(reduced);
      }
      std::size_t bytes = 0;
      for (int t = 0; t < 3; ++t) bytes += track_bytes(s[t], t, n_);
      if (bytes < best_bytes) {
        best_bytes = bytes;
        for (int t = 0; t < 3; ++t) best[t] = s[t];
      }
      for (int t = 0; t < 3; ++t)
        if (s[t].kind == kAnimated) {
          s[t].kept.assign(n_, 1);
          s[t].vdec.clear();
          s[t].qdec.clear();
        }
    }
    for (int t = 0; t < 3; ++t) s[t] = std::move(best[t]);
    commit(j);
  }

  static constexpr int kBitRates[] = {3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, kRawBits};
  static constexpr int kRateCount = int(sizeof(kBitRates) / sizeof(int));

  void choose_bits(std::size_t j, float qlimit) {
    TrackState* s = &tracks_[j * 3];
    auto set_all = [&](int ri) {
      for (int t = 0; t < 3; ++t)
        if (s[t].kind == kAnimated) quantize_track(j, t, kBitRates[ri]);
    };
    // Common rate by binary search (error falls with bits, rechecked below), then lower each
    // track on its own while the joint still meets the limit.
    int lo = 0, hi = kRateCount - 1;
    while (lo < hi) {
      const int mid = (lo + hi) / 2;
      set_all(mid);
      if (full_error(j, qlimit) <= qlimit) hi = mid;
      else lo = mid + 1;
    }
    set_all(lo);
    int rate[3] = {lo, lo, lo};
    while (full_error(j, qlimit) > qlimit && rate[0] < kRateCount - 1) {
      for (int t = 0; t < 3; ++t) rate[t] = std::min(rate[t] + 1, kRateCount - 1);
      set_all(rate[0]);
    }
    for (int t : {kR, kT, kS}) {
      if (s[t].kind != kAnimated) continue;
      while (rate[t] > 0) {
        quantize_track(j, t, kBitRates[rate[t] - 1]);
        if (full_error(j, qlimit) > qlimit) {
          quantize_track(j, t, kBitRates[rate[t]]);
          break;
        }
        --rate[t];
      }
    }
  }

  // Per segment, lower each track's rate below the track's own while the segment's frames stay
  // within the limit (all keys kept: a frame's error depends on its own keys only).
  void choose_segment_bits(std::size_t j, float qlimit) {
    TrackState* s = &tracks_[j * 3];
    const std::uint32_t segments = (n_ + kSegmentFrames - 1) / kSegmentFrames;
    int track_rate[3] = {0, 0, 0};
    for (int t = 0; t < 3; ++t)
      if (s[t].kind == kAnimated)
        while (kBitRates[track_rate[t]] != s[t].bits) ++track_rate[t];
    for (std::uint32_t g = 0; g < segments; ++g) {
      const std::uint32_t f0 = g * kSegmentFrames, f1 = std::min(n_, f0 + kSegmentFrames) - 1;
      for (int t : {kR, kT, kS}) {
        if (s[t].kind != kAnimated) continue;
        int r = track_rate[t];
        while (r > 0) {
          quantize_segments(s[t], t, g, g + 1, kBitRates[r - 1]);
          if (subtree_error(j, f0, f1, qlimit) > qlimit) {
            quantize_segments(s[t], t, g, g + 1, kBitRates[r]);
            break;
          }
          --r;
        }
      }
    }
  }

  // Greedy key removal, left to right per track: a key goes when interpolating its neighbours
  // keeps the subtree within the limit on every frame the change touches.
  void reduce_keys(std::size_t j, float limit) {
    constexpr std::uint32_t kMaxGap = 255;
    TrackState* s = &tracks_[j * 3];
    for (int t : {kR, kT, kS}) {
      if (s[t].kind != kAnimated || n_ < 3) continue;
      std::uint32_t prev = 0;
      for (std::uint32_t f = 1; f + 1 < n_; ++f) {
        if (f + 1 - prev > kMaxGap) {
          prev = f;
          continue;
        }
        s[t].kept[f] = 0;
        if (subtree_error(j, prev + 1, f, limit) > limit) {
          s[t].kept[f] = 1;
          prev = f;
        }
      }
    }
  }

  void commit(std::size_t j) {
    const int p = skel_.parent(j);
    for (std::uint32_t f = 0; f < n_; ++f) {
      const Affine lj = to_affine(local_at(j, f));
      comp_model_[idx(f, j)] = p < 0 ? lj : mul(comp_model_[idx(f, std::size_t(p))], lj);
    }
  }

  const Clip& clip_;
  const Skeleton& skel_;
  compress::Options opt_;
  float bound_, d_;
  std::uint32_t n_;
  float rate_;
  std::size_t j_count_;
  std::vector<Transform> raw_local_;
  std::vector<Affine> raw_aff_, raw_model_, comp_model_, tmp_;
  std::vector<std::vector<std::uint32_t>> subtree_;
  std::vector<int> level_, height_;
};

std::size_t align8(std::size_t v) { return (v + 7) & ~std::size_t(7); }

CompressedClip serialize(const Clip& clip, const std::vector<TrackState>& tracks, std::uint32_t joints,
                         std::uint32_t n, float rate) {
  std::vector<float> consts;
  std::vector<AnimTrack> anims;
  std::vector<std::uint64_t> bitsets;
  std::vector<std::uint16_t> ranks;
  std::vector<std::uint32_t> woffs;
  std::vector<std::uint8_t> kinds, segs, rates;
  BitWriter stream;
  const std::uint32_t words = (n + 63) / 64;
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    const TrackState& s = tracks[i];
    const int type = int(i % 3);
    kinds.push_back(s.kind);
    if (s.kind == kConstant) {
      if (type == kR) {
        quat q = s.constant_q;
        consts.insert(consts.end(), {q.x, q.y, q.z});
      } else {
        consts.insert(consts.end(), {s.constant_v.x, s.constant_v.y, s.constant_v.z});
      }
    } else if (s.kind == kAnimated) {
      AnimTrack a{};
      a.bits = std::uint8_t(s.bits);
      a.type = std::uint8_t(type | (s.segmented ? kSegmented : 0) | (s.seg_rates ? kSegRates : 0));
      for (int c = 0; c < 3; ++c) {
        a.min[c] = s.mn[c];
        a.ext[c] = s.ext[c];
      }
      std::uint32_t kept = 0;
      const bool all = std::all_of(s.kept.begin(), s.kept.end(), [](std::uint8_t k) { return k != 0; });
      if (all) a.type |= kAllKept;
      const std::size_t first_word = bitsets.size();
      if (!all) bitsets.resize(first_word + words, 0);
      const std::uint64_t track_start = stream.bit;
      double bit_sum = 0;
      for (std::uint32_t f = 0; f < n; ++f) {
        if (s.seg_rates && f % 64 == 0) woffs.push_back(std::uint32_t(stream.bit - track_start));
        if (!s.kept[f]) continue;
        const int bits = s.seg_rates ? s.seg_bits[f / kSegmentFrames] : s.bits;
        if (!all) bitsets[first_word + f / 64] |= std::uint64_t(1) << (f % 64);
        if (type == kR) stream.put(s.largest[f], 2);
        for (int c = 0; c < 3; ++c) stream.put(s.codes[f * 3 + c], bits);
        bit_sum += bits;
        ++kept;
      }
      if (s.seg_rates) {
        woffs.push_back(std::uint32_t(stream.bit - track_start));
        rates.insert(rates.end(), s.seg_bits.begin(), s.seg_bits.end());
        // For stats only: the mean rate of the kept keys.
        a.bits = std::uint8_t(std::clamp(int(std::lround(bit_sum / std::max(kept, 1u))), 1, 20));
        if (std::all_of(s.seg_bits.begin(), s.seg_bits.end(), [](std::uint8_t b) { return b == kRawBits; })) a.bits = kRawBits;
      }
      std::uint16_t before = 0;
      for (std::uint32_t w = 0; !all && !s.seg_rates && w < words; ++w) {
        ranks.push_back(before);
        before = std::uint16_t(before + std::popcount(bitsets[first_word + w]));
      }
      a.kept = std::uint16_t(kept);
      anims.push_back(a);
      if (s.segmented) segs.insert(segs.end(), s.segs.begin(), s.segs.end());
    }
  }
  Header h{};
  h.magic = kMagic;
  h.version = kLayoutVersion;
  h.joint_count = joints;
  h.sample_count = n;
  h.sample_rate = rate;
  h.duration = clip.duration_s;
  h.name_len = std::uint32_t(clip.name.size());
  h.const_count = std::uint32_t(consts.size() / 3);
  h.anim_count = std::uint32_t(anims.size());
  std::size_t at = sizeof(Header) + clip.name.size();
  h.off_kinds = std::uint32_t(at);
  at = align8(at + kinds.size());
  h.off_const = std::uint32_t(at);
  at = align8(at + consts.size() * 4);
  h.off_anim = std::uint32_t(at);
  at = align8(at + anims.size() * sizeof(AnimTrack));
  h.off_bitsets = std::uint32_t(at);
  at += bitsets.size() * 8;
  h.off_ranks = std::uint32_t(at);
  at += ranks.size() * 2;
  h.off_segs = std::uint32_t(at);
  at += segs.size();
  h.off_rates = std::uint32_t(at);
  at += rates.size();
  if (!woffs.empty()) at = (at + 3) & ~std::size_t(3);
  h.off_woffs = std::uint32_t(at);
  at += woffs.size() * 4;
  h.off_stream = std::uint32_t(at);
  at += stream.bytes.size() + 8;  // 8 bytes of slack: read_bits loads whole words
  h.total = std::uint32_t(at);
  auto data = std::make_unique<std::uint8_t[]>(at);
  std::memset(data.get(), 0, at);
  std::memcpy(data.get(), &h, sizeof h);
  std::memcpy(data.get() + sizeof h, clip.name.data(), clip.name.size());
  std::memcpy(data.get() + h.off_kinds, kinds.data(), kinds.size());
  if (!consts.empty()) std::memcpy(data.get() + h.off_const, consts.data(), consts.size() * 4);
  if (!anims.empty()) std::memcpy(data.get() + h.off_anim, anims.data(), anims.size() * sizeof(AnimTrack));
  if (!bitsets.empty()) std::memcpy(data.get() + h.off_bitsets, bitsets.data(), bitsets.size() * 8);
  if (!ranks.empty()) std::memcpy(data.get() + h.off_ranks, ranks.data(), ranks.size() * 2);
  if (!segs.empty()) std::memcpy(data.get() + h.off_segs, segs.data(), segs.size());
  if (!rates.empty()) std::memcpy(data.get() + h.off_rates, rates.data(), rates.size());
  if (!woffs.empty()) std::memcpy(data.get() + h.off_woffs, woffs.data(), woffs.size() * 4);
  if (!stream.bytes.empty()) std::memcpy(data.get() + h.off_stream, stream.bytes.data(), stream.bytes.size());
  return CompressedClip::adopt(std::move(data), at);
}

}  // namespace

// ---- decode plan (sample_soa) ----

// Built once per clip by adopt() from a block the builder made or from_bytes validated: what
// sample() finds by walking the kinds and tables at every call, resolved up front. Animated
// tracks are decoded four at a time in dense batches (rotations apart from translations and
// scales), whatever joints they belong to, and their results stored to their SoA lanes.
struct CompressedClip::Plan {
  struct Track {                     // one animated track, in block order
    const std::uint64_t* bitset;     // key bitset (null: every key kept)
    const std::uint16_t* ranks;      // per-word ranks (uniform-rate tracks with a bitset)
    const std::uint8_t* segs;        // segment bounds (null: the track range, kFullRange)
    const std::uint8_t* rates;       // per-segment bit rates (null: one rate)
    const std::uint32_t* woffs;      // per-word bit offsets (per-segment rates)
    std::uint64_t base;              // first bit of the track's keys in the stream
    std::uint32_t key_bits;          // uniform rate: bits per key
    std::uint8_t rate;               // uniform rate
    std::uint8_t rotation;
  };
  // Four animated tracks of one kind. lo / scale / raw: the dequantization of lanes whose range
  // and rate do not change from key to key (no segment bounds, one rate); the others' are
  // computed per key from mn and step (the track min and extent / 255, as segment_range does).
  struct alignas(16) Batch {
    float mn[3][4], step[3][4], lo[3][4], scale[3][4];
    std::int32_t raw[4];
    std::uint32_t track[4];
    std::uint32_t dest[4];           // float index of the lane's first component in the output
    std::uint8_t rotation, lane_count, dynamic;  // dynamic: some lane has segments or rates
  };
  std::vector<Track> tracks;
  std::vector<Batch> batches;        // rotations first
  // The output's floats before the animated lanes go in: constant tracks' values where
  // const_mask is all ones, the rest pose elsewhere.
  std::vector<float> const_values;
  std::vector<std::int32_t> const_mask;
  std::uint32_t soa_groups = 0;
  const std::uint8_t* stream = nullptr;
};

void CompressedClip::PlanDeleter::operator()(const Plan* p) const { delete p; }

namespace {

constexpr std::uint32_t kChannelFloat[3] = {0, 12, 28};  // where a channel starts in a SoaTransform (floats)
static_assert(sizeof(runtime::SoaTransform) == 40 * sizeof(float));

std::unique_ptr<CompressedClip::Plan> build_plan(const std::uint8_t* d) {
  using Plan = CompressedClip::Plan;
  auto p = std::make_unique<Plan>();
  const Header& h = header(d);
  const std::uint8_t* kinds = d + h.off_kinds;
  const float* consts = reinterpret_cast<const float*>(d + h.off_const);
  const auto* anims = reinterpret_cast<const AnimTrack*>(d + h.off_anim);
  const std::uint32_t words = (h.sample_count + 63) / 64, segments = (h.sample_count + kSegmentFrames - 1) / kSegmentFrames;
  p->stream = d + h.off_stream;
  p->soa_groups = std::uint32_t(runtime::soa_size(h.joint_count));
  p->const_values.assign(std::size_t(p->soa_groups) * 40, 0.0f);
  p->const_mask.assign(p->const_values.size(), 0);
  std::uint32_t ci = 0;
  std::size_t seg_at = 0, word_at = 0, rank_at = 0, rate_at = 0, woff_at = 0;
  std::uint64_t stream_at = 0;
  std::vector<Plan::Batch> batches[2];  // vectors, rotations
  for (std::uint32_t j = 0; j < h.joint_count; ++j)
    for (int type = 0; type < 3; ++type) {
      const std::uint32_t dest = (j / 4) * 40 + kChannelFloat[type] + j % 4;
      const std::uint8_t kind = kinds[j * 3 + std::uint32_t(type)];
      if (kind == kDefault) continue;
      if (kind == kConstant) {
        const float* v = consts + 3 * ci++;
        float c[4] = {v[0], v[1], v[2], 0.0f};
        if (type == kR) {
          const quat q = from_xyz_positive_w(v);
          c[0] = q.x, c[1] = q.y, c[2] = q.z, c[3] = q.w;
        }
        for (int k = 0; k < (type == kR ? 4 : 3); ++k) {
          p->const_values[dest + 4 * std::uint32_t(k)] = c[k];
          p->const_mask[dest + 4 * std::uint32_t(k)] = -1;
        }
        continue;
      }
      const AnimTrack& a = anims[p->tracks.size()];
      Plan::Track t{};
      const bool per_seg = (a.type & kSegRates) != 0;
      if (!(a.type & kAllKept)) {
        t.bitset = reinterpret_cast<const std::uint64_t*>(d + h.off_bitsets) + word_at;
        word_at += words;
        if (!per_seg) {
          t.ranks = reinterpret_cast<const std::uint16_t*>(d + h.off_ranks) + rank_at;
          rank_at += words;
        }
      }
      if (a.type & kSegmented) {
        t.segs = d + h.off_segs + seg_at;
        seg_at += std::size_t(segments) * kSegmentBytes;
      }
      t.base = stream_at;
      t.rotation = type == kR;
      if (per_seg) {
        t.rates = d + h.off_rates + rate_at;
        t.woffs = reinterpret_cast<const std::uint32_t*>(d + h.off_woffs) + woff_at;
        rate_at += segments;
        woff_at += words + 1;
        stream_at += t.woffs[words];
      } else {
        t.rate = a.bits;
        t.key_bits = std::uint32_t(key_bits(type, a.bits));
        stream_at += std::uint64_t(a.kept) * t.key_bits;
      }
      std::vector<Plan::Batch>& list = batches[type == kR];
      if (list.empty() || list.back().lane_count == 4) {
        list.push_back(Plan::Batch{});
        list.back().rotation = type == kR;
      }
      Plan::Batch& b = list.back();
      const int l = b.lane_count++;
      b.track[l] = std::uint32_t(p->tracks.size());
      b.dest[l] = dest;
      const bool dynamic = t.segs || t.rates;
      b.dynamic |= dynamic;
      for (int c = 0; c < 3; ++c) {
        b.mn[c][l] = a.min[c];
        b.step[c][l] = a.ext[c] * (1.0f / 255.0f);
        if (!dynamic) {  // segment_range on kFullRange, then dequantize's scale
          b.lo[c][l] = b.mn[c][l] + float(kFullRange[c]) * b.step[c][l];
          b.scale[c][l] = (float(kFullRange[3 + c]) * b.step[c][l]) * kInverseSteps.v[t.rate];
        }
      }
      b.raw[l] = !dynamic && t.rate == kRawBits ? -1 : 0;
      p->tracks.push_back(t);
    }
  p->batches = std::move(batches[1]);
  p->batches.insert(p->batches.end(), batches[0].begin(), batches[0].end());
  return p;
}

}  // namespace

// ---- CompressedClip ----

void SamplingContext::bind(const CompressedClip& clip) {
  clip_ = clip.empty() ? nullptr : clip.bytes().data();
  cursors_.assign(clip.empty() ? 0 : header(clip_).anim_count, Cursor{});
  lanes_.assign(clip.plan() ? clip.plan()->batches.size() : 0, LaneCache{});
}

CompressedClip CompressedClip::adopt(std::unique_ptr<std::uint8_t[]> data, std::size_t size) {
  CompressedClip c;
  c.data_ = std::move(data);
  c.size_ = size;
  if (c.data_ && size >= sizeof(Header)) c.plan_.reset(build_plan(c.data_.get()).release());
  return c;
}

Result<CompressedClip> CompressedClip::from_bytes(std::span<const std::uint8_t> bytes) {
  const std::string where = "compressed clip";
  auto fail = [&](const std::string& what) { return make_error(what, where); };
  if (bytes.size() < sizeof(Header)) return fail("block of " + std::to_string(bytes.size()) + " bytes is shorter than its header");
  Header h;
  std::memcpy(&h, bytes.data(), sizeof h);
  if (h.magic != kMagic) return fail("bad magic (not a compressed clip)");
  if (h.version != kLayoutVersion) return fail("layout version " + std::to_string(h.version) + ", expected " + std::to_string(kLayoutVersion));
  if (h.total != bytes.size()) return fail("header says " + std::to_string(h.total) + " bytes, block has " + std::to_string(bytes.size()));
  if (h.joint_count == 0 || h.joint_count > (1u << 20)) return fail("joint count " + std::to_string(h.joint_count) + " out of range");
  if (h.sample_count == 0 || h.sample_count > kMaxSamples) return fail("sample count " + std::to_string(h.sample_count) + " out of range");
  if (!std::isfinite(h.duration) || h.duration < 0.0f || !std::isfinite(h.sample_rate) || h.sample_rate < 0.0f ||
      (h.sample_count > 1 && !(h.sample_rate > 0.0f)))
    return fail("duration or sample rate is not a finite number >= 0");
  const std::uint64_t total = h.total;
  auto inside = [&](std::uint64_t off, std::uint64_t len, std::uint64_t align) {
    return off % align == 0 && off <= total && len <= total - off;
  };
  const std::uint64_t tracks = 3ull * h.joint_count;
  if (h.off_kinds != sizeof(Header) + std::uint64_t(h.name_len) || !inside(h.off_kinds, tracks, 1))
    return fail("name or track kinds outside the block");
  const std::uint8_t* d = bytes.data();
  std::uint64_t consts = 0, anims = 0;
  for (std::uint64_t i = 0; i < tracks; ++i) {
    const std::uint8_t k = d[h.off_kinds + i];
    if (k > kAnimated) return fail("track " + std::to_string(i) + " has kind " + std::to_string(k));
    consts += k == kConstant;
    anims += k == kAnimated;
  }
  if (consts != h.const_count || anims != h.anim_count) return fail("track counts disagree with the track kinds");
  if (!inside(h.off_const, consts * 12, 4) || !inside(h.off_anim, anims * sizeof(AnimTrack), 4))
    return fail("constant or animated track table outside the block");
  for (std::uint64_t i = 0; i < consts * 3; ++i) {
    float v;
    std::memcpy(&v, d + h.off_const + 4 * i, 4);
    if (!std::isfinite(v)) return fail("constant value " + std::to_string(i) + " is not finite");
  }
  // Per animated track: its flags, bit rate, ranges and kept keys, in the order sample() walks them.
  std::uint64_t bitset_tracks = 0, rank_tracks = 0, seg_tracks = 0, rate_tracks = 0, stream_bits = 0;
  std::vector<AnimTrack> list(anims);
  if (anims) std::memcpy(list.data(), d + h.off_anim, anims * sizeof(AnimTrack));
  std::uint64_t ai = 0;
  for (std::uint64_t i = 0; i < tracks; ++i) {
    if (d[h.off_kinds + i] != kAnimated) continue;
    const AnimTrack& a = list[ai];
    const std::string at = "animated track " + std::to_string(ai++);
    if ((a.type & 3) != i % 3 || (a.type & ~std::uint8_t(3 | kSegmented | kAllKept | kSegRates)) != 0)
      return fail(at + ": bad type flags");
    if (!valid_bits(a.bits)) return fail(at + ": bit rate " + std::to_string(a.bits));
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(a.min[c]) || !std::isfinite(a.ext[c]) || a.ext[c] < 0.0f) return fail(at + ": range is not finite");
    if (a.type & kAllKept) {
      if (a.kept != h.sample_count) return fail(at + ": all keys kept but " + std::to_string(a.kept) + " counted");
    } else {
      ++bitset_tracks;
      rank_tracks += (a.type & kSegRates) == 0;
    }
    if (a.type & kSegmented) ++seg_tracks;
    if (a.type & kSegRates) ++rate_tracks;
    else stream_bits += std::uint64_t(a.kept) * std::uint64_t(key_bits(a.type & 3, a.bits));
  }
  // Per track: bitset words and segments follow from the sample count.
  const std::uint64_t words = (h.sample_count + 63) / 64, segments = (h.sample_count + kSegmentFrames - 1) / kSegmentFrames;
  if (!inside(h.off_bitsets, bitset_tracks * words * 8, 8) || !inside(h.off_ranks, rank_tracks * words * 2, 2) ||
      !inside(h.off_segs, seg_tracks * segments * kSegmentBytes, 1) ||
      !inside(h.off_rates, rate_tracks * segments, 1) ||
      !inside(h.off_woffs, rate_tracks * (words + 1) * 4, rate_tracks ? 4 : 1))
    return fail("bitsets, ranks, segments, rates or word offsets outside the block");
  // Bitsets: frame 0 kept (the sampler walks back to it), nothing past the last frame, ranks
  // equal to the popcounts before each word, and the kept count to the total. Per-segment rates:
  // valid rates, and word offsets equal to the key bits before each word (the last entry the
  // track's length, which is what the stream must hold).
  std::uint64_t b = 0, rb = 0, rr = 0;
  for (const AnimTrack& a : list) {
    const bool all = (a.type & kAllKept) != 0, per_seg = (a.type & kSegRates) != 0;
    std::uint64_t before = 0, offset = 0;
    const std::uint8_t* rates = d + h.off_rates + rr * segments;
    if (per_seg)
      for (std::uint64_t g = 0; g < segments; ++g)
        if (!valid_bits(rates[g])) return fail("a segment bit rate is " + std::to_string(rates[g]));
    for (std::uint64_t w = 0; w < words; ++w) {
      std::uint64_t bits = ~std::uint64_t(0);
      if (!all) std::memcpy(&bits, d + h.off_bitsets + 8 * (b * words + w), 8);
      const std::uint64_t used = h.sample_count - 64 * w;
      if (used < 64) bits &= all ? ((std::uint64_t(1) << used) - 1) : ~std::uint64_t(0);
      if (!all) {
        if (w == 0 && !(bits & 1)) return fail("a key bitset does not keep frame 0");
        if (used < 64 && (bits >> used) != 0) return fail("a key bitset keeps frames past the end");
        if (!per_seg) {
          std::uint16_t rank;
          std::memcpy(&rank, d + h.off_ranks + 2 * (rb * words + w), 2);
          if (rank != before) return fail("a key rank disagrees with its bitset");
        }
      }
      if (per_seg) {
        std::uint32_t woff;
        std::memcpy(&woff, d + h.off_woffs + 4 * (rr * (words + 1) + w), 4);
        if (woff != offset) return fail("a word offset disagrees with the segment rates");
        for (std::uint64_t g = 0; g < kSegmentsPerWord && w * kSegmentsPerWord + g < segments; ++g)
          offset += std::uint64_t(std::popcount((bits >> (16 * g)) & 0xffffu)) *
                    std::uint64_t(key_bits(a.type & 3, rates[w * kSegmentsPerWord + g]));
      }
      before += std::uint64_t(std::popcount(bits));
    }
    if (before != a.kept) return fail("a kept-key count disagrees with its bitset");
    if (per_seg) {
      std::uint32_t woff;
      std::memcpy(&woff, d + h.off_woffs + 4 * (rr * (words + 1) + words), 4);
      if (woff != offset) return fail("a track length disagrees with the segment rates");
      stream_bits += offset;
      ++rr;
    }
    if (!all) {
      ++b;
      rb += !per_seg;
    }
  }
  if (!inside(h.off_stream, (stream_bits + 7) / 8 + 8, 1)) return fail("key stream outside the block");
  auto data = std::make_unique<std::uint8_t[]>(bytes.size());
  std::memcpy(data.get(), bytes.data(), bytes.size());
  return adopt(std::move(data), bytes.size());
}

std::string_view CompressedClip::name() const {
  if (empty()) return {};
  return {reinterpret_cast<const char*>(data_.get()) + sizeof(Header), header(data_.get()).name_len};
}
float CompressedClip::duration_s() const { return empty() ? 0.0f : header(data_.get()).duration; }
float CompressedClip::sample_rate_hz() const { return empty() ? 0.0f : header(data_.get()).sample_rate; }
std::uint32_t CompressedClip::sample_count() const { return empty() ? 0 : header(data_.get()).sample_count; }
std::uint32_t CompressedClip::joint_count() const { return empty() ? 0 : header(data_.get()).joint_count; }

CompressedClip::Stats CompressedClip::stats() const {
  Stats st;
  if (empty()) return st;
  const Header& h = header(data_.get());
  const std::uint8_t* kinds = data_.get() + h.off_kinds;
  for (std::uint32_t i = 0; i < h.joint_count * 3; ++i) {
    if (kinds[i] == kDefault) ++st.default_tracks;
    else if (kinds[i] == kConstant) ++st.constant_tracks;
    else ++st.animated_tracks;
  }
  const auto* anims = reinterpret_cast<const AnimTrack*>(data_.get() + h.off_anim);
  double bits = 0;
  for (std::uint32_t a = 0; a < h.anim_count; ++a) {
    st.kept_keys += anims[a].kept;
    st.segment_rate_tracks += (anims[a].type & kSegRates) != 0;
    bits += anims[a].bits;
  }
  st.grid_keys = std::uint64_t(h.anim_count) * h.sample_count;
  st.mean_bits = h.anim_count ? float(bits / h.anim_count) : 0.0f;
  return st;
}

namespace compress {

Result<CompressedClip> compress_clip(const Clip& clip, const Skeleton& skeleton, const Options& options) {
  const std::string where = "clip '" + clip.name + "'";
  if (auto s = check_options(options); !s) return s.error();
  if (auto s = clip.validate(skeleton); !s) return s.error();
  if (clip.key_count() == 0) return make_error("clip has no keys: nothing to compress", where);
  if (!std::isfinite(clip.duration_s) || clip.duration_s < 0.0f)
    return make_error("duration is not a finite number >= 0", where);

  float rate = options.sample_rate_hz;
  if (rate == 0.0f) rate = source_rate(clip);
  const double frames = std::round(double(clip.duration_s) * rate);
  if (frames + 1 > kMaxSamples)
    return make_error("clip needs " + std::to_string(std::uint64_t(frames + 1)) + " samples at " +
                          std::to_string(rate) + " Hz, more than the " + std::to_string(kMaxSamples) + " supported",
                      where);
  const std::uint32_t n = std::uint32_t(frames) + 1;
  // The builder keeps a few transforms per (sample, joint), and the layout addresses keys with
  // 32-bit bit offsets: refuse what would not fit rather than exhaust memory or wrap around.
  const std::uint64_t cells = std::uint64_t(n) * skeleton.joint_count();
  if (cells > kMaxCells || cells * 3 * (3 * kRawBits + 2) > 0xffffffffull)
    return make_error("clip too large to compress: " + std::to_string(n) + " samples x " +
                          std::to_string(skeleton.joint_count()) + " joints (at most " + std::to_string(kMaxCells) +
                          " sample-joints)",
                      where);
  const float grid_rate = n > 1 ? float(n - 1) / clip.duration_s : rate;

  const float to_units = 1.0f / (100.0f * options.unit_m);  // cm -> file units
  Builder b(clip, skeleton, options, options.error_cm * to_units, options.vertex_distance_cm * to_units, n, grid_rate);
  b.resample();
  // The builder's own measure and sample()'s decode differ by float rounding only; a small margin
  // absorbs it, and the final check with measure_error() decides.
  for (float scale : {0.98f, 0.9f, 0.75f, 0.5f}) {
    b.build(scale);
    CompressedClip c = serialize(clip, b.tracks_, std::uint32_t(skeleton.joint_count()), n, grid_rate);
    ANIMA_TRY(ErrorStats e, measure_error(clip, c, skeleton, options));
    if (e.max_cm <= options.error_cm) return c;
  }
  return make_error("could not meet the error bound of " + std::to_string(options.error_cm) +
                        " cm (float precision of the source data?)",
                    where);
}

namespace {

// Shared by both sample() overloads; ctx (when not null) is bound to this clip.
Status sample_impl(const CompressedClip& clip, const Skeleton& skeleton, float time_s, std::span<Transform> out_local,
                   SamplingContext::Cursor* cursors) {
  if (clip.empty()) return make_error("compressed clip is empty", "compress::sample");
  const std::uint8_t* d = clip.bytes().data();
  const Header& h = header(d);
  if (h.joint_count != skeleton.joint_count() || out_local.size() != h.joint_count)
    return make_error("clip has " + std::to_string(h.joint_count) + " joints, skeleton " +
                          std::to_string(skeleton.joint_count()) + ", output " + std::to_string(out_local.size()),
                      "compress::sample");
  const float t = std::isfinite(time_s) ? std::clamp(time_s, 0.0f, h.duration) : 0.0f;
  const float pos = std::min(t * h.sample_rate, float(h.sample_count - 1));
  const std::uint32_t f = std::min(std::uint32_t(pos), h.sample_count - 1);
  const std::uint8_t* kinds = d + h.off_kinds;
  const float* consts = reinterpret_cast<const float*>(d + h.off_const);
  const auto* anims = reinterpret_cast<const AnimTrack*>(d + h.off_anim);
  const auto* bitsets = reinterpret_cast<const std::uint64_t*>(d + h.off_bitsets);
  const auto* ranks = reinterpret_cast<const std::uint16_t*>(d + h.off_ranks);
  const std::uint8_t* stream = d + h.off_stream;
  const std::uint8_t* segs = d + h.off_segs;
  const std::uint8_t* rates = d + h.off_rates;
  const auto* woffs = reinterpret_cast<const std::uint32_t*>(d + h.off_woffs);
  const std::uint32_t words = (h.sample_count + 63) / 64, segments = (h.sample_count + kSegmentFrames - 1) / kSegmentFrames;
  std::uint32_t ci = 0, ai = 0;
  std::size_t seg_at = 0, word_at = 0, rank_at = 0, rate_at = 0, woff_at = 0;
  std::uint64_t stream_at = 0;
  const auto rest = skeleton.rest_pose();
  for (std::uint32_t j = 0; j < h.joint_count; ++j) {
    Transform& x = out_local[j];
    x = rest[j];
    for (int type = 0; type < 3; ++type) {
      const std::uint8_t kind = kinds[j * 3 + type];
      if (kind == kDefault) continue;
      if (kind == kConstant) {
        const float* v = consts + 3 * ci++;
        if (type == kR) x.rotation = from_xyz_positive_w(v);
        else (type == kT ? x.translation : x.scale) = vec3(v[0], v[1], v[2]);
        continue;
      }
      const AnimTrack& a = anims[ai];
      const bool per_seg = (a.type & kSegRates) != 0;
      const std::uint64_t* bits = bitsets + word_at;
      const std::uint16_t* rk = ranks + rank_at;
      if (!(a.type & kAllKept)) {
        word_at += words;
        if (!per_seg) rank_at += words;
      }
      const std::uint8_t* sg = segs + seg_at;
      if (a.type & kSegmented) seg_at += std::size_t(segments) * kSegmentBytes;
      const std::uint8_t* rt = rates + rate_at;
      const std::uint32_t* wo = woffs + woff_at;
      const std::uint64_t base = stream_at;
      if (per_seg) {
        rate_at += segments;
        woff_at += words + 1;
        stream_at += wo[words];
      } else {
        stream_at += std::uint64_t(a.kept) * key_bits(type, a.bits);
      }
      SamplingContext::Cursor* cur = cursors ? &cursors[ai] : nullptr;
      ++ai;
      // The cached pair still brackets the time: reuse its decoded keys (forward playback stays
      // between the same two keys for several frames).
      if (cur && cur->k0 <= pos && pos <= float(cur->k1) && cur->k0 != cur->k1) {
        const float alpha = (pos - float(cur->k0)) / float(cur->k1 - cur->k0);
        if (type == kR) {
          const quat q0(cur->v0.w, cur->v0.x, cur->v0.y, cur->v0.z), q1(cur->v1.w, cur->v1.x, cur->v1.y, cur->v1.z);
          x.rotation = alpha <= 0.0f ? q0 : (alpha >= 1.0f ? q1 : nlerp(q0, q1, alpha));
        } else {
          const vec3 v0(cur->v0), v1(cur->v1);
          (type == kT ? x.translation : x.scale) = alpha <= 0.0f ? v0 : (alpha >= 1.0f ? v1 : v0 + (v1 - v0) * alpha);
        }
        continue;
      }
      // Last kept key at or before f (frame 0 is always kept), and the next one.
      std::uint32_t k0 = f, r0 = f, k1 = f;
      if (a.type & kAllKept) {
        if (f + 1 < h.sample_count && pos > float(f)) k1 = f + 1;
      } else {
      std::uint32_t w = f >> 6;
      std::uint64_t m = bits[w] & ((f & 63) == 63 ? ~std::uint64_t(0) : ((std::uint64_t(1) << ((f & 63) + 1)) - 1));
      while (m == 0) m = bits[--w];
      k0 = w * 64 + 63 - std::uint32_t(std::countl_zero(m));
      if (!per_seg) r0 = rk[w] + popcount64(m) - 1;
      k1 = k0;
      if (k0 + 1 < h.sample_count && pos > float(k0)) {
        std::uint32_t w1 = (k0 + 1) >> 6;
        std::uint64_t m1 = bits[w1] & ~((std::uint64_t(1) << ((k0 + 1) & 63)) - 1);
        while (m1 == 0 && ++w1 < words) m1 = bits[w1];
        if (m1 != 0) k1 = w1 * 64 + std::uint32_t(std::countr_zero(m1));
      }
      }
      const float alpha = k1 == k0 ? 0.0f : (pos - float(k0)) / float(k1 - k0);
      // Bit positions and rates of the two keys.
      std::uint64_t at0, at1;
      int b0 = a.bits, b1 = a.bits;
      if (!per_seg) {
        at0 = base + std::uint64_t(r0) * key_bits(type, a.bits);
        at1 = at0 + key_bits(type, a.bits);
      } else {
        const bool all = (a.type & kAllKept) != 0;
        b0 = rt[k0 >> 4];
        b1 = rt[k1 >> 4];
        at0 = base + seg_key_offset(all ? ~std::uint64_t(0) : bits[k0 >> 6], wo, rt, type, k0);
        at1 = (k1 >> 4) == (k0 >> 4) ? at0 + key_bits(type, b0)
                                     : base + seg_key_offset(all ? ~std::uint64_t(0) : bits[k1 >> 6], wo, rt, type, k1);
      }
      const std::uint8_t* sg0 = (a.type & kSegmented) ? sg + (k0 / kSegmentFrames) * kSegmentBytes : kFullRange;
      const std::uint8_t* sg1 = (a.type & kSegmented) ? sg + (k1 / kSegmentFrames) * kSegmentBytes : kFullRange;
      if (type == kR) {
        const quat q0 = decode_quat(stream, at0, sg0, a, b0);
        const quat q1 = k1 == k0 ? q0 : decode_quat(stream, at1, sg1, a, b1);
        x.rotation = alpha <= 0.0f ? q0 : (alpha >= 1.0f ? q1 : nlerp(q0, q1, alpha));
        if (cur) *cur = {k0, k1, vec4(q0.x, q0.y, q0.z, q0.w), vec4(q1.x, q1.y, q1.z, q1.w)};
      } else {
        const vec3 v0 = decode_vec(stream, at0, sg0, a, b0);
        const vec3 v1 = k1 == k0 ? v0 : decode_vec(stream, at1, sg1, a, b1);
        (type == kT ? x.translation : x.scale) = alpha <= 0.0f ? v0 : (alpha >= 1.0f ? v1 : v0 + (v1 - v0) * alpha);
        if (cur) *cur = {k0, k1, vec4(v0, 0.0f), vec4(v1, 0.0f)};
      }
    }
  }
  return ok();
}

}  // namespace

Status sample(const CompressedClip& clip, const Skeleton& skeleton, float time_s, std::span<Transform> out_local) {
  return sample_impl(clip, skeleton, time_s, out_local, nullptr);
}

Status sample(const CompressedClip& clip, const Skeleton& skeleton, float time_s, SamplingContext& context,
              std::span<Transform> out_local) {
  if (!context.bound_to(clip))
    return make_error("sampling context is not bound to this clip (call bind first)", "compress::sample");
  return sample_impl(clip, skeleton, time_s, out_local, context.cursors().data());
}

namespace {

using runtime::SimdPath;
using runtime::SoaTransform;
using Plan = CompressedClip::Plan;
using LaneCache = SamplingContext::LaneCache;

// One key of each lane of a batch, read out of the stream: codes, the dropped component of a
// rotation and, for lanes whose range or rate changes per segment, their dequantization.
struct alignas(16) KeyLanes {
  std::int32_t code[3][4];
  std::int32_t largest[4];
  float lo[3][4], scale[3][4];
  std::int32_t raw[4];
};

struct alignas(16) BatchScratch {
  KeyLanes key[2];
  std::int32_t miss[4];   // lanes whose keys changed
  std::int32_t shift[4];  // of those, lanes whose new first key is the cached second one
};

[[gnu::always_inline]] inline void read_key(const std::uint8_t* stream, std::uint64_t at, int bits, bool rotation,
                                            const std::uint8_t* seg, const Plan::Batch& b, KeyLanes& k, int l) {
  std::uint64_t word;
  std::memcpy(&word, stream + (at >> 3), 8);
  word >>= (at & 7);
  k.largest[l] = int(word & 3);
  const int skip = rotation ? 2 : 0;
  if (bits <= 18) {
    word >>= skip;
    const std::uint64_t mask = (std::uint64_t(1) << bits) - 1;
    k.code[0][l] = std::int32_t(word & mask);
    k.code[1][l] = std::int32_t((word >> bits) & mask);
    k.code[2][l] = std::int32_t((word >> (2 * bits)) & mask);
  } else {
    for (int c = 0; c < 3; ++c)
      k.code[c][l] = std::int32_t(std::uint32_t(read_bits(stream, at + skip + std::uint64_t(c) * bits, bits)));
  }
  if (seg) {  // segment_range + dequantize's scale, as sample() computes them
    for (int c = 0; c < 3; ++c) {
      const float step = b.step[c][l];
      k.lo[c][l] = b.mn[c][l] + float(seg[c]) * step;
      k.scale[c][l] = (float(seg[3 + c]) * step) * kInverseSteps.v[bits];
    }
    k.raw[l] = bits == kRawBits ? -1 : 0;
  }
}

// Per lane of a batch: reuse the cached keys when they bracket the time, else find the two keys
// (as sample_impl does) and read them; when playback moved on by one interval, the cached second
// key is the new first one and only the second is read. Returns bit 0: some lane needs its first
// key decoded, bit 1: some lane changed keys.
[[gnu::always_inline]] inline int locate_batch(const Plan& plan, const Plan::Batch& b, std::uint32_t n,
                                               std::uint32_t f, float pos, LaneCache& cache, BatchScratch& s) {
  const std::uint32_t words = (n + 63) / 64;
  int any = 0;
  for (int l = 0; l < b.lane_count; ++l) {
    const bool cached = cache.k0[l] != cache.k1[l];
    if (cached && float(std::uint32_t(cache.k0[l])) <= pos && pos <= float(std::uint32_t(cache.k1[l]))) {
      s.miss[l] = 0;
      s.shift[l] = 0;
      continue;
    }
    s.miss[l] = -1;
    any |= 2;
    const Plan::Track& t = plan.tracks[b.track[l]];
    const int type = t.rotation ? kR : kT;  // kT and kS key the same way
    std::uint32_t k0 = f, r0 = f, k1 = f;
    if (!t.bitset) {
      if (f + 1 < n && pos > float(f)) k1 = f + 1;
    } else {
      const std::uint64_t* bits = t.bitset;
      std::uint32_t w = f >> 6;
      std::uint64_t m = bits[w] & ((f & 63) == 63 ? ~std::uint64_t(0) : ((std::uint64_t(1) << ((f & 63) + 1)) - 1));
      while (m == 0) m = bits[--w];
      k0 = w * 64 + 63 - std::uint32_t(std::countl_zero(m));
      if (!t.rates) r0 = t.ranks[w] + popcount64(m) - 1;
      k1 = k0;
      if (k0 + 1 < n && pos > float(k0)) {
        std::uint32_t w1 = (k0 + 1) >> 6;
        std::uint64_t m1 = bits[w1] & ~((std::uint64_t(1) << ((k0 + 1) & 63)) - 1);
        while (m1 == 0 && ++w1 < words) m1 = bits[w1];
        if (m1 != 0) k1 = w1 * 64 + std::uint32_t(std::countr_zero(m1));
      }
    }
    std::uint64_t at0, at1;
    int b0 = t.rate, b1 = t.rate;
    if (!t.rates) {
      at0 = t.base + std::uint64_t(r0) * t.key_bits;
      at1 = at0 + t.key_bits;
    } else {
      b0 = t.rates[k0 >> 4];
      b1 = t.rates[k1 >> 4];
      at0 = t.base + seg_key_offset(t.bitset ? t.bitset[k0 >> 6] : ~std::uint64_t(0), t.woffs, t.rates, type, k0);
      at1 = (k1 >> 4) == (k0 >> 4)
                ? at0 + std::uint64_t(key_bits(type, b0))
                : t.base + seg_key_offset(t.bitset ? t.bitset[k1 >> 6] : ~std::uint64_t(0), t.woffs, t.rates, type, k1);
    }
    const bool dynamic = t.segs || t.rates;
    const std::uint8_t* sg0 = t.segs ? t.segs + (k0 / kSegmentFrames) * kSegmentBytes : (dynamic ? kFullRange : nullptr);
    const std::uint8_t* sg1 = t.segs ? t.segs + (k1 / kSegmentFrames) * kSegmentBytes : (dynamic ? kFullRange : nullptr);
    const bool shift = cached && std::uint32_t(cache.k1[l]) == k0;
    s.shift[l] = shift ? -1 : 0;
    if (!shift) {
      read_key(plan.stream, at0, b0, t.rotation, sg0, b, s.key[0], l);
      any |= 1;
    }
    read_key(plan.stream, k1 == k0 ? at0 : at1, k1 == k0 ? b0 : b1, t.rotation, k1 == k0 ? sg0 : sg1, b, s.key[1], l);
    cache.k0[l] = std::int32_t(k0);
    cache.k1[l] = std::int32_t(k1);
  }
  return any;
}

// Where a batch's dequantization comes from: the batch (no lane changes per key) or the scratch.
struct Dequant {
  const float (*lo)[4];
  const float (*scale)[4];
  const std::int32_t* raw;
};
inline Dequant dequant_of(const Plan::Batch& b, const KeyLanes& k) {
  return b.dynamic ? Dequant{k.lo, k.scale, k.raw} : Dequant{b.lo, b.scale, b.raw};
}

// ---- scalar reference (sample_impl's formulas, lane by lane) ----

void decode_scalar(const Plan::Batch& b, const KeyLanes& k, const std::int32_t* miss, const std::int32_t* skip,
                   float (*v)[4]) {
  const Dequant q = dequant_of(b, k);
  for (int l = 0; l < b.lane_count; ++l) {
    if (!miss[l] || (skip && skip[l])) continue;
    float s[3];
    for (int c = 0; c < 3; ++c)
      s[c] = q.raw[l] ? std::bit_cast<float>(k.code[c][l]) : q.lo[c][l] + float(k.code[c][l]) * q.scale[c][l];
    if (b.rotation) {
      const quat r = from_smallest_three(k.largest[l], s);
      v[0][l] = r.x, v[1][l] = r.y, v[2][l] = r.z, v[3][l] = r.w;
    } else {
      for (int c = 0; c < 3; ++c) v[c][l] = s[c];
    }
  }
}

void finish_scalar(const Plan::Batch& b, const LaneCache& cache, float pos, float (*r)[4]) {
  for (int l = 0; l < b.lane_count; ++l) {
    const std::uint32_t k0 = std::uint32_t(cache.k0[l]), k1 = std::uint32_t(cache.k1[l]);
    const float alpha = k1 == k0 ? 0.0f : (pos - float(k0)) / float(k1 - k0);
    if (b.rotation) {
      const quat q0(cache.v0[3][l], cache.v0[0][l], cache.v0[1][l], cache.v0[2][l]);
      const quat q1(cache.v1[3][l], cache.v1[0][l], cache.v1[1][l], cache.v1[2][l]);
      const quat q = alpha <= 0.0f ? q0 : (alpha >= 1.0f ? q1 : nlerp(q0, q1, alpha));
      r[0][l] = q.x, r[1][l] = q.y, r[2][l] = q.z, r[3][l] = q.w;
    } else {
      for (int c = 0; c < 3; ++c) {
        const float a = cache.v0[c][l], e = cache.v1[c][l];
        r[c][l] = alpha <= 0.0f ? a : (alpha >= 1.0f ? e : a + (e - a) * alpha);
      }
    }
  }
}

#if defined(__SSE2__)
// ---- SSE2: four tracks at once ----

inline __m128 select4(__m128 mask, __m128 a, __m128 b) { return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b)); }
inline __m128i loadi(const std::int32_t* v) { return _mm_load_si128(reinterpret_cast<const __m128i*>(v)); }
inline __m128 maski(const std::int32_t* m) { return _mm_castsi128_ps(loadi(m)); }

[[gnu::always_inline]] inline void decode_sse2(const Plan::Batch& b, const KeyLanes& k, __m128* v) {
  const Dequant dq = dequant_of(b, k);
  const __m128 raw = maski(dq.raw);
  __m128 s[3];
  for (int c = 0; c < 3; ++c) {
    const __m128i code = loadi(k.code[c]);
    const __m128 q = _mm_add_ps(_mm_load_ps(dq.lo[c]), _mm_mul_ps(_mm_cvtepi32_ps(code), _mm_load_ps(dq.scale[c])));
    s[c] = select4(raw, _mm_castsi128_ps(code), q);
  }
  if (!b.rotation) {
    for (int c = 0; c < 3; ++c) v[c] = s[c];
    return;
  }
  const __m128 one = _mm_set1_ps(1.0f);
  const __m128 sum = _mm_add_ps(_mm_add_ps(_mm_mul_ps(s[0], s[0]), _mm_mul_ps(s[1], s[1])), _mm_mul_ps(s[2], s[2]));
  const __m128 d = _mm_sqrt_ps(_mm_max_ps(_mm_setzero_ps(), _mm_sub_ps(one, sum)));
  const __m128i li = loadi(k.largest);
  const __m128 l0 = _mm_castsi128_ps(_mm_cmpeq_epi32(li, _mm_setzero_si128()));
  const __m128 l1 = _mm_castsi128_ps(_mm_cmpeq_epi32(li, _mm_set1_epi32(1)));
  const __m128 l2 = _mm_castsi128_ps(_mm_cmpeq_epi32(li, _mm_set1_epi32(2)));
  const __m128 l3 = _mm_castsi128_ps(_mm_cmpeq_epi32(li, _mm_set1_epi32(3)));
  v[0] = select4(l0, d, s[0]);
  v[1] = select4(l0, s[0], select4(l1, d, s[1]));
  v[2] = select4(_mm_or_ps(l0, l1), s[1], select4(l2, d, s[2]));
  v[3] = select4(l3, d, s[2]);
  // Past unit length (quantization): renormalize, as from_smallest_three does (rare).
  const __m128 over = _mm_cmpgt_ps(sum, one);
  if (_mm_movemask_ps(over)) {
    const __m128 scale = _mm_div_ps(one, _mm_sqrt_ps(sum));
    for (int c = 0; c < 4; ++c) v[c] = select4(over, _mm_mul_ps(v[c], scale), v[c]);
  }
}

inline void finish_sse2(bool rotation, const __m128* a, const __m128* b, const LaneCache& cache, float pos, __m128* r) {
  const __m128 k0 = _mm_cvtepi32_ps(loadi(cache.k0)), k1 = _mm_cvtepi32_ps(loadi(cache.k1));
  const __m128 alpha = _mm_andnot_ps(_mm_cmpeq_ps(k0, k1), _mm_div_ps(_mm_sub_ps(_mm_set1_ps(pos), k0), _mm_sub_ps(k1, k0)));
  const __m128 at0 = _mm_cmple_ps(alpha, _mm_setzero_ps()), at1 = _mm_cmpge_ps(alpha, _mm_set1_ps(1.0f));
  if (rotation) {
    // glm's dot for quat (w, x, y, z): (w w' + x x') + (y y' + z z').
    const __m128 dot = _mm_add_ps(_mm_add_ps(_mm_mul_ps(a[3], b[3]), _mm_mul_ps(a[0], b[0])),
                                  _mm_add_ps(_mm_mul_ps(a[1], b[1]), _mm_mul_ps(a[2], b[2])));
    const __m128 flip = _mm_and_ps(_mm_cmplt_ps(dot, _mm_setzero_ps()), _mm_set1_ps(-0.0f));
    __m128 q[4];
    for (int c = 0; c < 4; ++c) q[c] = _mm_add_ps(a[c], _mm_mul_ps(_mm_sub_ps(_mm_xor_ps(b[c], flip), a[c]), alpha));
    const __m128 len2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(q[3], q[3]), _mm_mul_ps(q[0], q[0])),
                                   _mm_add_ps(_mm_mul_ps(q[1], q[1]), _mm_mul_ps(q[2], q[2])));
    // 1 / sqrt(len2): the estimate and one Newton step (within 3e-7 of the division; shorter
    // latency than sqrt + div on the chain every rotation batch ends with).
    const __m128 e = _mm_rsqrt_ps(len2);
    const __m128 inv = _mm_mul_ps(_mm_mul_ps(_mm_set1_ps(0.5f), e),
                                  _mm_sub_ps(_mm_set1_ps(3.0f), _mm_mul_ps(_mm_mul_ps(len2, e), e)));
    for (int c = 0; c < 4; ++c) r[c] = select4(at0, a[c], select4(at1, b[c], _mm_mul_ps(q[c], inv)));
  } else {
    for (int c = 0; c < 3; ++c)
      r[c] = select4(at0, a[c], select4(at1, b[c], _mm_add_ps(a[c], _mm_mul_ps(_mm_sub_ps(b[c], a[c]), alpha))));
  }
}
#endif

// Copies / clears a multiple of 4 floats (16-byte aligned) with vector moves (no libc call).
inline void copy_floats(float* dst, const float* src, std::size_t count) {
#if defined(__SSE2__)
  for (std::size_t i = 0; i < count; i += 4) _mm_store_ps(dst + i, _mm_load_ps(src + i));
#else
  std::memcpy(dst, src, count * 4);
#endif
}
// out = constant values where the plan has them, else rest (a multiple of 4 floats).
inline void merge_constants(float* out, const float* rest, const Plan& plan, std::size_t count) {
  const float* cv = plan.const_values.data();
  const std::int32_t* cm = plan.const_mask.data();
#if defined(__SSE2__)
  for (std::size_t i = 0; i < count; i += 4) {
    const __m128 m = _mm_castsi128_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(cm + i)));
    _mm_storeu_ps(out + i, _mm_or_ps(_mm_and_ps(m, _mm_loadu_ps(cv + i)), _mm_andnot_ps(m, _mm_loadu_ps(rest + i))));
  }
#else
  for (std::size_t i = 0; i < count; ++i) out[i] = cm[i] ? cv[i] : rest[i];
#endif
}
#if ANIMA_COMPRESS_AVX2
ANIMA_COMPRESS_TARGET_AVX2 void merge_constants_avx(float* out, const float* rest, const Plan& plan, std::size_t count) {
  const float* cv = plan.const_values.data();
  const std::int32_t* cm = plan.const_mask.data();
  std::size_t i = 0;
  for (; i + 8 <= count; i += 8) {
    const __m256 m = _mm256_castsi256_ps(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(cm + i)));
    _mm256_storeu_ps(out + i, _mm256_blendv_ps(_mm256_loadu_ps(rest + i), _mm256_loadu_ps(cv + i), m));
  }
  if (i < count) {
    const __m128 m = _mm_castsi128_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(cm + i)));
    _mm_storeu_ps(out + i, _mm_blendv_ps(_mm_loadu_ps(rest + i), _mm_loadu_ps(cv + i), m));
  }
}
#endif
inline void clear_ints(void* dst, std::size_t count) {
#if defined(__SSE2__)
  for (std::size_t i = 0; i < count; i += 4) _mm_store_si128(reinterpret_cast<__m128i*>(dst) + i / 4, _mm_setzero_si128());
#else
  std::memset(dst, 0, count * 4);
#endif
}

Status sample_soa_impl(const CompressedClip& clip, std::span<const SoaTransform> rest, float time_s,
                       std::span<SoaTransform> out, LaneCache* caches, SimdPath path) {
  if (clip.empty() || !clip.plan()) return make_error("compressed clip is empty", "compress::sample_soa");
  const Plan& plan = *clip.plan();
  const Header& h = header(clip.bytes().data());
  if (rest.size() != plan.soa_groups || out.size() != plan.soa_groups)
    return make_error("clip has " + std::to_string(plan.soa_groups) + " SoA groups, rest " + std::to_string(rest.size()) +
                          ", output " + std::to_string(out.size()),
                      "compress::sample_soa");
  const float t = std::isfinite(time_s) ? std::clamp(time_s, 0.0f, h.duration) : 0.0f;
  const float pos = std::min(t * h.sample_rate, float(h.sample_count - 1));
  const std::uint32_t f = std::min(std::uint32_t(pos), h.sample_count - 1);
  const std::uint32_t n = h.sample_count;
  path = runtime::resolve(path);
  const bool simd = path != SimdPath::kScalar;
  // Default tracks and padding lanes take the rest pose and constant tracks their values, in one
  // vector pass over the output; the animated lanes are stored over them batch by batch.
  float* of = &out[0].tx[0];
#if ANIMA_COMPRESS_AVX2
  if (runtime::has_avx2(path)) merge_constants_avx(of, &rest[0].tx[0], plan, out.size() * 40);
  else
#endif
    merge_constants(of, &rest[0].tx[0], plan, out.size() * 40);
  BatchScratch s;
  LaneCache local;
  clear_ints(&s.key[0].code[0][0], sizeof s / 4);
  clear_ints(&local.v0[0][0], sizeof local / 4);
  alignas(16) float r[4][4];
  for (std::size_t bi = 0; bi < plan.batches.size(); ++bi) {
    const Plan::Batch& b = plan.batches[bi];
    LaneCache& cache = caches ? caches[bi] : local;
    if (!caches) clear_ints(cache.k0, 8);
    if (b.dynamic)
      for (KeyLanes& k : s.key) {
        copy_floats(&k.lo[0][0], &b.lo[0][0], 24);
        copy_floats(reinterpret_cast<float*>(k.raw), reinterpret_cast<const float*>(b.raw), 4);
      }
    const int decode = locate_batch(plan, b, n, f, pos, cache, s);
    const int w = b.rotation ? 4 : 3;
#if defined(__SSE2__)
    if (simd) {
      __m128 v0[4], v1[4], res[4];
      if (!caches) {
        decode_sse2(b, s.key[0], v0);
        decode_sse2(b, s.key[1], v1);
      } else if (decode) {
        __m128 d0[4] = {}, d1[4];
        if (decode & 1) decode_sse2(b, s.key[0], d0);
        decode_sse2(b, s.key[1], d1);
        const __m128 miss = maski(s.miss), shift = maski(s.shift);
        for (int c = 0; c < w; ++c) {
          const __m128 old1 = _mm_load_ps(cache.v1[c]);
          v0[c] = select4(shift, old1, select4(miss, d0[c], _mm_load_ps(cache.v0[c])));
          v1[c] = select4(miss, d1[c], old1);
          _mm_store_ps(cache.v0[c], v0[c]);
          _mm_store_ps(cache.v1[c], v1[c]);
        }
      } else {
        for (int c = 0; c < w; ++c) v0[c] = _mm_load_ps(cache.v0[c]), v1[c] = _mm_load_ps(cache.v1[c]);
      }
      res[3] = _mm_setzero_ps();
      finish_sse2(b.rotation, v0, v1, cache, pos, res);
      for (int c = 0; c < 4; ++c) _mm_store_ps(r[c], res[c]);
    } else
#endif
    {
      (void)simd;
      if (decode) {
        for (int l = 0; l < b.lane_count; ++l)
          if (s.miss[l] && s.shift[l])
            for (int c = 0; c < w; ++c) cache.v0[c][l] = cache.v1[c][l];
        decode_scalar(b, s.key[0], s.miss, s.shift, cache.v0);
        decode_scalar(b, s.key[1], s.miss, nullptr, cache.v1);
      }
      finish_scalar(b, cache, pos, r);
    }
    for (int l = 0; l < b.lane_count; ++l)
      for (int c = 0; c < w; ++c) of[b.dest[l] + 4 * std::uint32_t(c)] = r[c][l];
  }
  return ok();
}

}  // namespace

Status sample_soa(const CompressedClip& clip, std::span<const SoaTransform> rest, float time_s,
                  std::span<SoaTransform> out, SimdPath path) {
  return sample_soa_impl(clip, rest, time_s, out, nullptr, path);
}

Status sample_soa(const CompressedClip& clip, std::span<const SoaTransform> rest, float time_s,
                  SamplingContext& context, std::span<SoaTransform> out, SimdPath path) {
  if (!context.bound_to(clip))
    return make_error("sampling context is not bound to this clip (call bind first)", "compress::sample_soa");
  return sample_soa_impl(clip, rest, time_s, out, context.lane_caches().data(), path);
}

Result<ErrorStats> measure_sampler_error(const Clip& raw, const Skeleton& skeleton, std::uint32_t n, float duration_s,
                                         const PoseSampler& sample_pose, const Options& options, std::size_t max_samples) {
  if (auto s = check_options(options); !s) return s.error();
  const std::size_t jc = skeleton.joint_count();
  if (raw.joints.size() != jc)
    return make_error("raw clip and skeleton disagree on the joint count", "compress::measure_error");
  const std::size_t count = max_samples > 0 ? std::min<std::size_t>(max_samples, n) : n;
  const float d = options.vertex_distance_cm / (100.0f * options.unit_m);
  const float to_cm = 100.0f * options.unit_m;
  const float rate = n > 1 && duration_s > 0.0f ? float(n - 1) / duration_s : 0.0f;
  std::vector<Transform> la(jc), lb(jc);
  std::vector<mat4> ma(jc), mb(jc);
  std::vector<float> all;
  all.reserve(count * jc);
  ErrorStats st;
  for (std::size_t f = 0; f < count; ++f) {
    const float t = (n <= 1 || rate == 0.0f) ? 0.0f : (f + 1 == n ? duration_s : float(f) / rate);
    ANIMA_CHECK(clip::sample(raw, skeleton, t, la));
    ANIMA_CHECK(sample_pose(t, lb));
    ANIMA_CHECK(skeleton::local_to_model(skeleton, la, ma));
    ANIMA_CHECK(skeleton::local_to_model(skeleton, lb, mb));
    for (std::size_t j = 0; j < jc; ++j) {
      const float e = vertex_error(ma[j], mb[j], d) * to_cm;
      all.push_back(e);
      if (e > st.max_cm || st.worst_joint < 0) {
        st.max_cm = std::max(st.max_cm, e);
        if (e >= st.max_cm) {
          st.worst_joint = int(j);
          st.worst_time_s = t;
        }
      }
    }
  }
  st.samples = count;
  if (!all.empty()) {
    const std::size_t k = std::min(all.size() - 1, std::size_t(std::ceil(0.99 * double(all.size()))) - 1);
    std::nth_element(all.begin(), all.begin() + std::ptrdiff_t(k), all.end());
    st.p99_cm = all[k];
  }
  return st;
}

Result<ErrorStats> measure_error(const Clip& raw, const CompressedClip& compressed, const Skeleton& skeleton,
                                 const Options& options, std::size_t max_samples) {
  if (compressed.empty()) return make_error("compressed clip is empty", "compress::measure_error");
  if (compressed.joint_count() != skeleton.joint_count())
    return make_error("raw clip, compressed clip and skeleton disagree on the joint count", "compress::measure_error");
  return measure_sampler_error(
      raw, skeleton, compressed.sample_count(), compressed.duration_s(),
      [&](float t, std::span<Transform> out) { return sample(compressed, skeleton, t, out); }, options, max_samples);
}

float source_rate_hz(const Clip& clip) { return source_rate(clip); }

std::size_t raw_size_bytes(const CompressedClip& c) {
  return std::size_t(c.joint_count()) * c.sample_count() * 10 * sizeof(float);
}

}  // namespace compress
}  // namespace anima
