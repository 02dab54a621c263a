// Foot contacts from the foot joint's path through the clip (model space of the clip).
#include "anima/graph/foot_contacts.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "anima/runtime/pose.h"

namespace anima::graph {

Result<std::vector<FootContact>> find_foot_contacts(const ClipSet& clips, ClipId clip, int foot, int toe, bool loop,
                                                    const FootContactOptions& o) {
  const Skeleton& sk = clips.skeleton();
  const std::string where = "graph::find_foot_contacts";
  if (clip >= clips.size()) return make_error("no clip " + std::to_string(clip), where);
  const int joints = static_cast<int>(sk.joint_count());
  if (foot < 0 || foot >= joints) return make_error("foot joint " + std::to_string(foot) + " is not a joint", where);
  if (toe < -1 || toe >= joints) return make_error("toe joint " + std::to_string(toe) + " is not a joint", where);
  if (!(o.sample_rate_hz > 0.0f) || !(o.height_tolerance_m > 0.0f) || !(o.speed_tolerance_mps > 0.0f) ||
      !(o.unit_m > 0.0f) || !(o.min_contact_s >= 0.0f))
    return make_error("rates, tolerances and the unit must be positive", where);
  const float d = clips[clip].duration_s;
  const std::size_t n = std::max<std::size_t>(8, static_cast<std::size_t>(std::ceil(d * o.sample_rate_hz)));
  const float dt = d / static_cast<float>(n);
  // The ankle's (and toe's) position at n + 1 times over the clip.
  std::vector<runtime::SoaTransform> pose(runtime::soa_size(sk.joint_count()));
  std::vector<mat4> model(sk.joint_count());
  std::vector<vec3> ankle(n + 1), ball(toe >= 0 ? n + 1 : 0);
  for (std::size_t k = 0; k <= n; ++k) {
    ANIMA_CHECK(clips.sample(clip, std::min(d, dt * static_cast<float>(k)), nullptr, pose));
    ANIMA_CHECK(runtime::local_to_model_soa(sk, pose, model));
    ankle[k] = vec3(model[static_cast<std::size_t>(foot)][3]) * o.unit_m;
    if (toe >= 0) ball[k] = vec3(model[static_cast<std::size_t>(toe)][3]) * o.unit_m;
  }
  // Planted samples: low and still (central differences; a loop's ends are one cycle apart, so
  // their neighbours come from the other end, shifted by the cycle's root motion).
  std::vector<char> planted(n, 0);
  for (const std::vector<vec3>* path : {&ankle, &ball}) {
    const std::vector<vec3>& at = *path;
    if (at.empty()) continue;
    float lowest = at[0].y;
    for (const vec3& p : at) lowest = std::min(lowest, p.y);
    const vec3 cycle = at[n] - at[0];  // a planted foot at both ends has moved by the root's stride
    for (std::size_t k = 0; k < n; ++k) {
      const vec3 next = at[k + 1];
      const vec3 prev = k > 0 ? at[k - 1] : (loop ? at[n - 1] - cycle : at[0]);
      const float span = (k > 0 || loop) ? 2.0f * dt : dt;
      const vec3 v = (next - prev) / span;
      if (at[k].y <= lowest + o.height_tolerance_m && std::hypot(v.x, v.z) <= o.speed_tolerance_mps) planted[k] = 1;
    }
  }
  // Stretches of planted samples (wrapping on a loop).
  std::vector<FootContact> out;
  const bool all = std::all_of(planted.begin(), planted.end(), [](char c) { return c != 0; });
  if (all) return std::vector<FootContact>{FootContact{0.0f, d}};
  std::size_t start = 0;
  if (loop)  // begin after a lift, so no stretch is cut by the clip's end
    while (planted[start]) ++start;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = (start + i) % n;
    if (!planted[k] || (planted[(k + n - 1) % n] && (loop || k > 0))) continue;  // not a touch-down
    std::size_t len = 0;
    while (len < n && planted[(k + len) % n] && (loop || k + len < n)) ++len;
    if (static_cast<float>(len) * dt < o.min_contact_s) continue;
    out.push_back(FootContact{static_cast<float>(k) * dt, std::fmod(static_cast<float>(k + len) * dt, d)});
  }
  std::sort(out.begin(), out.end(), [](const FootContact& a, const FootContact& b) { return a.down_s < b.down_s; });
  return out;
}

Result<std::size_t> set_foot_down_markers(ClipSet& clips, ClipId clip, int left, int right, const FootContactOptions& o,
                                          int left_toe, int right_toe) {
  ANIMA_TRY(const auto l, find_foot_contacts(clips, clip, left, left_toe, true, o));
  ANIMA_TRY(const auto r, find_foot_contacts(clips, clip, right, right_toe, true, o));
  const std::string where = "clip '" + (clip < clips.size() ? clips[clip].name : std::string("?")) + "'";
  if (l.empty() || r.empty())
    return make_error(std::string("the ") + (l.empty() ? "left" : "right") + " foot never touches down", where);
  // Touch-downs in time order, from the left foot's first.
  struct Down {
    float t;
    bool left;
  };
  std::vector<Down> downs;
  for (const FootContact& c : l) downs.push_back({c.down_s, true});
  for (const FootContact& c : r) downs.push_back({c.down_s, false});
  std::sort(downs.begin(), downs.end(), [](const Down& a, const Down& b) { return a.t < b.t; });
  std::size_t first = 0;
  while (!downs[first].left) ++first;
  std::vector<float> markers;
  const float d = clips[clip].duration_s;
  for (std::size_t i = 0; i < downs.size(); ++i) {
    const Down& x = downs[(first + i) % downs.size()];
    if (i > 0 && x.left == downs[(first + i - 1) % downs.size()].left)
      return make_error("the feet do not alternate (two touch-downs of one foot in a row)", where);
    markers.push_back(x.t + (first + i >= downs.size() ? d : 0.0f));  // past the end: the next cycle
  }
  ANIMA_CHECK(clips.set_sync_markers(clip, markers));
  return markers.size();
}

}  // namespace anima::graph
