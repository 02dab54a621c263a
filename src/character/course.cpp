// Stick courses and what they measure on a Character.
#include "anima/character/course.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "anima/character/metrics.h"

namespace anima::character {

LocomotionInput Course::input_at(float t) const {
  LocomotionInput in;
  if (samples.empty()) return in;
  if (t <= samples.front().t) {
    in.stick = samples.front().stick;
    in.jump = samples.front().jump;
    return in;
  }
  for (std::size_t k = 1; k < samples.size(); ++k) {
    const CourseSample& a = samples[k - 1];
    const CourseSample& b = samples[k];
    if (t > b.t) continue;
    const float u = b.t > a.t ? (t - a.t) / (b.t - a.t) : 1.0f;
    in.stick = a.stick + (b.stick - a.stick) * u;
    in.jump = a.jump;
    return in;
  }
  in.stick = samples.back().stick;
  in.jump = samples.back().jump;
  return in;
}

Status validate(const Course& c) {
  if (c.samples.empty()) return make_error("a course needs at least one sample", "samples");
  for (std::size_t k = 0; k < c.samples.size(); ++k) {
    const CourseSample& s = c.samples[k];
    const std::string where = "samples[" + std::to_string(k) + "]";
    if (!std::isfinite(s.t) || s.t < 0.0f || (k > 0 && !(s.t > c.samples[k - 1].t)))
      return make_error("times must be finite, >= 0 and increasing", where + ".t");
    if (!std::isfinite(s.stick.x) || !std::isfinite(s.stick.y) || std::abs(s.stick.x) > 1.0f || std::abs(s.stick.y) > 1.0f)
      return make_error("the stick must be in [-1, 1] on both axes", where + ".stick");
  }
  return ok();
}

Course default_course() {
  // Forward is +y on the stick; the character starts facing +z.
  Course c;
  auto at = [&](float t, vec2 stick, bool jump = false) { c.samples.push_back({t, stick, jump}); };
  at(0.0f, vec2(0.0f));         // stand
  at(1.0f, vec2(0.0f));
  at(1.01f, vec2(0.0f, 1.0f));  // full push from rest: the start, up to a run
  at(3.5f, vec2(0.0f, 1.0f));
  at(3.51f, vec2(0.0f));        // let go: stop
  at(5.0f, vec2(0.0f));
  at(5.01f, vec2(0.0f, 0.45f)); // a gentle push: a slow walk
  at(8.0f, vec2(0.0f, 0.45f));
  at(9.0f, vec2(0.0f, 1.0f));   // up to a run
  at(11.0f, vec2(0.0f, 1.0f));
  at(11.01f, vec2(0.0f, -1.0f));// reverse at a run: a 180-degree turn
  at(13.5f, vec2(0.0f, -1.0f));
  at(13.51f, vec2(0.0f));       // stop
  at(14.5f, vec2(0.0f));
  at(14.51f, vec2(0.0f), true); // jump from standing
  at(14.7f, vec2(0.0f));
  at(16.5f, vec2(0.0f));
  return c;
}

Course tuning_course() {
  Course c;
  c.samples = {{0.0f, vec2(0.0f)},         {0.5f, vec2(0.0f)},         {0.51f, vec2(0.7f, 0.7f)},
               {2.5f, vec2(0.7f, 0.7f)},    {2.51f, vec2(0.0f)},        {3.5f, vec2(0.0f)},
               {3.51f, vec2(0.0f, 0.6f)},   {5.0f, vec2(-0.5f, -0.3f)}, {6.5f, vec2(-0.5f, -0.3f)},
               {6.51f, vec2(0.0f)},         {8.0f, vec2(0.0f)}};
  return c;
}

namespace {

// A character and its mover (the character keeps a pointer to the mover).
struct Sim {
  std::unique_ptr<Mover> mover;
  std::optional<Character> character;
};

Result<std::unique_ptr<Sim>> make_sim(const CourseSetup& s) {
  auto sim = std::make_unique<Sim>();
  if (s.make_mover) {
    ANIMA_TRY(sim->mover, s.make_mover());
    if (!sim->mover) return make_error("the mover factory made no mover", "character::run_course");
  } else {
    sim->mover = std::make_unique<GroundMover>(s.ground, vec3(0.0f));
  }
  ANIMA_TRY(Character c, Character::create(*s.character, *sim->mover));
  sim->character.emplace(std::move(c));
  return sim;
}

float ground_under(const ik::Ground* ground, const vec3& p) {
  if (!ground) return 0.0f;
  ik::RayHit hit;
  if (!ground->raycast(p + vec3(0.0f, 1.0f, 0.0f), vec3(0.0f, -1.0f, 0.0f), 1e4f, hit)) return std::nanf("");
  return hit.point.y;
}

}  // namespace

Result<CourseMetrics> run_course(const CourseSetup& s, const Course& course, const CourseFrame& on_frame) {
  if (!s.character || !s.character->graph) return make_error("the course setup has no character", "character::run_course");
  if (!(s.fps >= 1.0f && s.fps <= 1000.0f)) return make_error("fps must be in [1, 1000]", "character::run_course");
  ANIMA_CHECK(validate(course));
  const Skeleton& sk = s.character->graph->skeleton();
  for (int f : s.feet)
    if (f < 0 || f >= static_cast<int>(sk.joint_count()))
      return make_error("the foot joints (ankle and toe of each foot) must be joints of the skeleton", "character::run_course");
  const float dt = 1.0f / s.fps;
  const int frames = static_cast<int>(std::floor(course.duration_s() * s.fps)) + 1;
  // The first change of input: the first frame the stick leaves rest. A twin runs the course
  // with the input held at rest from there, for the response latency.
  const float rest = s.character->locomotion.stick.dead_zone;
  int first_change = -1;
  for (int k = 0; k < frames && first_change < 0; ++k)
    if (glm::length(course.input_at(static_cast<float>(k) * dt).stick) > rest) first_change = k;
  ANIMA_TRY(std::unique_ptr<Sim> sim, make_sim(s));
  ANIMA_TRY(std::unique_ptr<Sim> twin, make_sim(s));
  auto scratch = graph::EvaluationScratch::for_graph(*s.character->graph);
  // Planted heights of the foot points: the rest pose's, feet flat.
  std::vector<mat4> rest_model(sk.joint_count());
  ANIMA_CHECK(skeleton::local_to_model(sk, sk.rest_pose(), rest_model));
  std::array<float, 4> planted{};
  for (int i = 0; i < 4; ++i) planted[static_cast<std::size_t>(i)] = rest_model[static_cast<std::size_t>(s.feet[i])][3].y;
  FootSlideMeter slide(planted), steady(planted);
  CourseMetrics m;
  m.frames = frames;
  const float run_mps = s.character->locomotion.gait.run_mps;
  int full_from = -1, rest_from = -1;
  bool twin_running = first_change >= 0, latency_found = false;
  float prev_magnitude = 0.0f, prev_yaw = 0.0f;
  for (int k = 0; k < frames; ++k) {
    const float t = static_cast<float>(k) * dt;
    const LocomotionInput in = course.input_at(t);
    ANIMA_CHECK(sim->character->update(dt, in, scratch));
    const Character& c = *sim->character;
    // Starts and stops: from the first frame the stick goes rest -> full (or full -> rest).
    const float mag = glm::length(in.stick);
    if (full_from < 0 && prev_magnitude <= rest && mag >= 0.95f) full_from = k;
    if (rest_from < 0 && prev_magnitude >= 0.95f && mag <= rest) rest_from = k;
    prev_magnitude = mag;
    const float speed = glm::length(c.asked_velocity());
    if (full_from >= 0 && m.time_to_90pct_run_s < 0.0f && speed >= 0.9f * run_mps)
      m.time_to_90pct_run_s = static_cast<float>(k - full_from + 1) * dt;
    if (rest_from >= 0 && m.stop_time_s < 0.0f && speed < 0.05f) m.stop_time_s = static_cast<float>(k - rest_from + 1) * dt;
    // Turns.
    if (k > 0) m.max_turn_rate_dps = std::max(m.max_turn_rate_dps, std::abs(yaw_difference(prev_yaw, c.yaw())) / dt * 57.29578f);
    prev_yaw = c.yaw();
    // The root on the capsule.
    const vec3 root = vec3(c.model()[0][3]);
    m.capsule_pose_gap_cm = std::max(m.capsule_pose_gap_cm, 100.0f * std::hypot(root.x - c.position().x, root.z - c.position().z));
    // Feet.
    std::array<vec3, 4> points;
    std::array<float, 4> ground;
    for (int i = 0; i < 4; ++i) {
      points[static_cast<std::size_t>(i)] = vec3(c.model()[static_cast<std::size_t>(s.feet[i])][3]);
      ground[static_cast<std::size_t>(i)] = ground_under(s.ground, points[static_cast<std::size_t>(i)]);
    }
    if (c.on_ground()) slide.add(points, ground, t);
    bool blending = false;
    for (const graph::Graph::Layer& layer : s.character->graph->layers())
      blending = blending || c.graph().active_states(layer.machine).size() > 1 || c.graph().inertializing(0);
    if (c.on_ground() && !blending)
      steady.add(points, ground, t);
    else
      steady.break_contacts();
    // Latency: the twin holds the stick at rest from the first change on.
    if (twin_running) {
      LocomotionInput held = in;
      if (k >= first_change) held.stick = vec2(0.0f);
      ANIMA_CHECK(twin->character->update(dt, held, scratch));
      if (k >= first_change && !latency_found) {
        float diff = 0.0f;
        for (std::size_t j = 0; j < sk.joint_count(); ++j)
          diff = std::max(diff, glm::length(vec3(c.model()[j][3]) - vec3(twin->character->model()[j][3])));
        if (diff > 0.001f) {
          m.response_latency_ms = 1000.0f * static_cast<float>(k - first_change + 1) * dt;
          latency_found = true;
          twin_running = false;
        }
      }
    }
    if (on_frame) ANIMA_CHECK(on_frame(k, t, c));
  }
  m.foot_slide_max_cm = 100.0f * slide.max_slide_m();
  m.foot_slide_steady_max_cm = 100.0f * steady.max_slide_m();
  m.foot_slide_worst_t_s = slide.worst_start_s();
  m.foot_slide_worst_point = static_cast<int>(slide.worst_point());
  m.contacts = static_cast<int>(slide.contacts());
  return m;
}

}  // namespace anima::character
