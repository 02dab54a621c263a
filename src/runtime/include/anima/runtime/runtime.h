#pragma once
// Runtime pose pipeline: the per-frame jobs a character update runs, over caller-owned spans.
//
//   SamplingContext  per-instance key cursors for one raw Clip: forward playback finds each
//                    track's key interval in O(1) amortized, seeks binary-search from the cursor.
//   sample / sample_soa     clip -> local pose (AoS Transform or SoA lane groups)
//   blend_soa               N weighted poses -> one (shortest-arc quaternions, renormalized)
//   local_to_model_soa      SoA locals -> model matrices
//   build_palette           model * inverse bind
//   skin_linear             SIMD linear-blend skinning, optionally multithreaded (TBB)
//   skin_dual_quat          SIMD dual-quaternion skinning (rigid palettes), optionally multithreaded
//
// Every SIMD job has a scalar reference path (SimdPath::kScalar) that the tests compare against.
// Nothing here allocates except SamplingContext::bind (once per instance and clip).
// Sampling follows clip::sample's semantics exactly (glTF interpolation, clamping to
// [0, duration], rest pose for joints without a track).

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "anima/clip/clip.h"
#include "anima/core/math.h"
#include "anima/core/result.h"
#include "anima/skeleton/skeleton.h"
#include "anima/skin/skinning.h"

namespace anima::runtime {

// Which implementation a job runs. kAuto picks the fastest the CPU supports, checked at run time:
// kAvx512 (AVX-512 F/DQ/VL with AVX2 + FMA), else kAvx2 (AVX2 + FMA), else kSse2 (the x86-64
// baseline); other CPUs get kScalar. A job without an AVX-512 version runs its AVX2 one for
// kAvx512, a job without an AVX2 version its SSE2 one. Asking for a path the CPU lacks runs the
// best one it has.
enum class SimdPath : std::uint8_t { kAuto = 0, kScalar = 1, kSse2 = 2, kAvx2 = 3, kAvx512 = 4 };
// Whether a (resolved) path may run AVX2 + FMA code.
constexpr bool has_avx2(SimdPath p) { return p == SimdPath::kAvx2 || p == SimdPath::kAvx512; }
const char* to_string(SimdPath p);
// What kAuto resolves to on this machine.
SimdPath best_path();
// `p` with kAuto resolved and paths this CPU lacks lowered to the best it has.
SimdPath resolve(SimdPath p);

// Four joints in structure-of-arrays form: lane l of group g is joint 4 g + l. Padding lanes
// past the joint count hold the identity transform.
inline constexpr std::size_t kLanes = 4;
struct alignas(16) SoaTransform {
  float tx[kLanes], ty[kLanes], tz[kLanes];
  float qx[kLanes], qy[kLanes], qz[kLanes], qw[kLanes];
  float sx[kLanes], sy[kLanes], sz[kLanes];
};
// Number of SoA groups holding joint_count joints.
constexpr std::size_t soa_size(std::size_t joint_count) { return (joint_count + kLanes - 1) / kLanes; }

// AoS <-> SoA. soa must have soa_size(aos.size()) groups (Error otherwise); to_soa fills padding
// lanes with identity.
Status to_soa(std::span<const Transform> aos, std::span<SoaTransform> soa);
Status from_soa(std::span<const SoaTransform> soa, std::span<Transform> aos);

// Key cursors of one instance playing one clip. Tracks whose key times are identical (importers
// usually key every channel on the same frames) share one cursor, so an update locates each
// distinct time array once instead of once per track. bind() sizes it for a clip (the only
// allocation); sampling another clip through the same context without re-binding gives an
// Error. The clip must not be modified while bound (re-bind after editing it: cursors point into
// its key arrays). A context is used by one thread at a time.
class SamplingContext {
 public:
  SamplingContext() = default;
  explicit SamplingContext(const Clip& clip) { bind(clip); }
  void bind(const Clip& clip);
  // Forgets the cursors (the next sample binary-searches every time array).
  void reset();
  const Clip* bound_clip() const { return clip_; }
  // Bound to this clip object, with as many joint tracks as at bind time.
  bool bound_to(const Clip& clip) const { return clip_ == &clip && track_cursor_.size() == 3 * clip.joints.size(); }
  // Diagnostics: distinct key-time arrays (cursors), and binary searches done since bind/reset
  // (forward playback keeps this at 0).
  std::size_t cursor_count() const { return cursors_.size(); }
  std::size_t searches() const { return searches_; }

  // Internal to the sampling jobs: the located interval of each cursor for the current time.
  struct Located {
    std::uint32_t i = 0;  // key index
    float t0 = 0.0f;      // times[i]
    float dt = 0.0f;      // times[i + 1] - times[i]
    float u = 0.0f;       // (t - t0) / dt, computed once for every track sharing the cursor
    bool single = true;   // before the first / after the last key: just key i
  };
  void locate_all(float t);
  // Cursor of track 3 * joint + channel (0 translation, 1 rotation, 2 scale); kNoTrack if empty.
  static constexpr std::uint32_t kNoTrack = 0xFFFFFFFFu;
  const Located* located(std::size_t track) const {
    const std::uint32_t c = track_cursor_[track];
    return c == kNoTrack ? nullptr : &located_[c];
  }
  // For SoA group g and channel c: whether all four joints exist and have LINEAR tracks (the
  // SIMD sampler's branch-free case).
  bool linear_group(std::size_t group, std::size_t channel) const { return group_linear_[3 * group + channel] != 0; }

 private:
  const Clip* clip_ = nullptr;
  std::vector<std::uint32_t> track_cursor_;        // 3 per joint
  std::vector<const std::vector<float>*> times_;   // per cursor: the shared key times
  std::vector<std::uint32_t> cursors_;             // per cursor: key interval
  std::vector<Located> located_;                   // per cursor: result for the current time
  std::vector<std::uint8_t> group_linear_;         // 3 per SoA group
  std::size_t searches_ = 0;
};

// clip::sample through the context's cursors: the same values (bit-identical: same formulas).
// Errors when the context is bound to another clip or sizes differ.
Status sample(const Clip& clip, const Skeleton& skeleton, float time_s, SamplingContext& context,
              std::span<Transform> out_local);

// Sampling into SoA groups (out has soa_size(joint_count) groups). kSse2 interpolates four joints
// at once (slerp with polynomial acos/sin, within 1e-6 of kScalar, which calls clip's formulas).
Status sample_soa(const Clip& clip, const Skeleton& skeleton, float time_s, SamplingContext& context,
                  std::span<SoaTransform> out, SimdPath path = SimdPath::kAuto);

// One input of a blend: a SoA pose and its weight (>= 0; 0 skips the pose).
struct BlendInput {
  std::span<const SoaTransform> pose;
  float weight = 0.0f;
};
// Weighted average of poses: translations and scales by normalized weights; rotations summed
// with each quaternion's sign flipped onto the first contributing pose's hemisphere (shortest
// arc), then renormalized. When the weights sum to less than 1e-6 the output is `rest`.
// Every pose, rest and out have the same group count.
Status blend_soa(std::span<const BlendInput> inputs, std::span<const SoaTransform> rest,
                 std::span<SoaTransform> out, SimdPath path = SimdPath::kAuto);

// skeleton::local_to_model from SoA locals: model[j] = model[parent] * local[j] (root for roots).
// Bit-identical to the scalar path (same operation order).
Status local_to_model_soa(const Skeleton& skeleton, std::span<const SoaTransform> local,
                          std::span<mat4> model, const mat4& root = mat4(1.0f),
                          SimdPath path = SimdPath::kAuto);

// palette[j] = model[j] * inverse_bind[j] (as skin::build_palette).
Status build_palette(std::span<const mat4> model, std::span<const mat4> inverse_bind,
                     std::span<mat4> palette, SimdPath path = SimdPath::kAuto);

// Linear-blend skinning of the job's streams, same contract and results (within 1e-5) as
// skin::LinearSkinningJob::run. With parallel = true, vertex ranges of `grain` vertices run on
// TBB's worker threads (the calling thread joins in).
struct SkinningOptions {
  SimdPath path = SimdPath::kAuto;
  bool parallel = false;
  std::size_t grain = 2048;
};
Status skin_linear(const skin::LinearSkinningJob& job, const SkinningOptions& options = {});

// Dual-quaternion skinning, same contract and results (within 1e-5) as
// skin::DualQuatSkinningJob::run. kAvx2 and kAvx512 run a SIMD path when every bone's scale part is a
// uniform scale (rigid rigs, and rigs with a unit scale folded into the root); palettes with
// non-uniform scale or shear, and the other paths, run the reference job (over TBB ranges when
// parallel).
Status skin_dual_quat(const skin::DualQuatSkinningJob& job, const SkinningOptions& options = {});

// A clip authored for another skeleton (same joint names up to spaces: "Bip01 HeadNub" ==
// "Bip01HeadNub"), re-indexed for `target`. Target joints the clip does not animate get empty
// tracks (rest pose); clip joints the target lacks are dropped. Errors when no joint matches.
Result<Clip> bind_clip_by_name(const Clip& clip, const Skeleton& clip_skeleton, const Skeleton& target);

}  // namespace anima::runtime
