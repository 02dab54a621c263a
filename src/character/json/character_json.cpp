// Character files: JSON -> Course, errors by JSON path.
#include "anima/character/character_json.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>

#include "anima/core/file.h"
#include "anima/graph/detail/json_reader.h"

namespace anima::character {

namespace {

using json = nlohmann::json;
using json_detail::Node;
using json_detail::Reader;

// A short decimal for messages ("0.5", not "0.500000").
std::string json_number(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", static_cast<double>(v));
  return buf;
}

bool read_course(Reader& r, const Node& top, Course& out) {
  if (!r.object(top, {"samples"})) return false;
  if (!top.has("samples")) return r.fail(top, "missing \"samples\"");
  const Node list = top.at("samples");
  if (!r.array(list)) return false;
  for (std::size_t i = 0; i < list.j.size(); ++i) {
    const Node n = list.at(i);
    CourseSample s;
    if (!r.object(n, {"t", "stick", "jump"})) return false;
    if (!n.has("t")) return r.fail(n, "missing \"t\"");
    if (!r.number(n, "t", s.t) || !r.boolean(n, "jump", s.jump)) return false;
    if (n.has("stick")) {
      const Node st = n.at("stick");
      if (!st.j.is_array() || st.j.size() != 2 || !st.j[0].is_number() || !st.j[1].is_number())
        return r.fail(st, "expected [x, y] (two numbers)");
      s.stick = vec2(st.j[0].get<float>(), st.j[1].get<float>());
    }
    out.samples.push_back(s);
  }
  // The course's own checks, placed where they fail.
  if (Status v = validate(out); !v) return r.fail(Node{top.j, v.error().where}, v.error().what);
  return true;
}


// ---- character descriptions ----

bool vec3_field(Reader& r, const Node& n, const char* key, vec3& out) {
  if (!n.has(key)) return true;
  const Node v = n.at(key);
  if (!v.j.is_array() || v.j.size() != 3 || !v.j[0].is_number() || !v.j[1].is_number() || !v.j[2].is_number())
    return r.fail(v, "expected [x, y, z] (three numbers)");
  out = vec3(v.j[0].get<float>(), v.j[1].get<float>(), v.j[2].get<float>());
  if (!std::isfinite(out.x) || !std::isfinite(out.y) || !std::isfinite(out.z)) return r.fail(v, "the numbers are out of range");
  return true;
}

bool int_field(Reader& r, const Node& n, const char* key, int& out, int lo, int hi) {
  if (!n.has(key)) return true;
  const Node v = n.at(key);
  if (!v.j.is_number_integer() || v.j.get<long long>() < lo || v.j.get<long long>() > hi)
    return r.fail(v, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  out = static_cast<int>(v.j.get<long long>());
  return true;
}

// A number that must lie in [lo, hi] (when present).
bool ranged(Reader& r, const Node& n, const char* key, float& out, float lo, float hi) {
  if (!r.number(n, key, out)) return false;
  if (n.has(key) && !(out >= lo && out <= hi))
    return r.fail(n.at(key), "must be in [" + json_number(lo) + ", " + json_number(hi) + "]");
  return true;
}

bool degrees(Reader& r, const Node& n, const char* key, float& radians, float lo_deg, float hi_deg) {
  float d = radians * 57.2957795f;
  if (!ranged(r, n, key, d, lo_deg, hi_deg)) return false;
  radians = d / 57.2957795f;
  return true;
}

bool path_field(Reader& r, const Node& n, const char* key, std::filesystem::path& out, const std::filesystem::path& base,
                bool required) {
  std::string s;
  if (!r.string(n, key, s, required)) return false;
  if (n.has(key) && s.empty()) return r.fail(n.at(key), "an empty file name");
  if (!s.empty()) out = std::filesystem::path(s).is_absolute() || base.empty() ? std::filesystem::path(s) : base / s;
  return true;
}

bool read_locomotion(Reader& r, const Node& n, CharacterDescription& d) {
  if (!r.object(n, {"walk_clip", "run_clip", "jump_speed_mps", "wall_lookahead_s", "stick", "gait", "jump"}) ||
      !r.string(n, "walk_clip", d.walk_clip, false) || !r.string(n, "run_clip", d.run_clip, false) ||
      !ranged(r, n, "jump_speed_mps", d.jump_speed_mps, 0.0f, 100.0f) || !ranged(r, n, "wall_lookahead_s", d.wall_lookahead_s, 0.0f, 10.0f))
    return false;
  LocomotionSettings& l = d.locomotion;
  if (n.has("stick")) {
    const Node s = n.at("stick");
    if (!r.object(s, {"dead_zone", "rise_per_s", "fall_per_s", "turn_rate_dps", "turn_in_place_deg", "pivot_deg", "pivot_min_magnitude"}) ||
        !r.number(s, "dead_zone", l.stick.dead_zone) || !r.number(s, "rise_per_s", l.stick.rise_per_s) ||
        !r.number(s, "fall_per_s", l.stick.fall_per_s) || !r.number(s, "turn_rate_dps", l.stick.turn_rate_dps) ||
        !r.number(s, "turn_in_place_deg", l.stick.turn_in_place_deg) || !r.number(s, "pivot_deg", l.stick.pivot_deg) ||
        !r.number(s, "pivot_min_magnitude", l.stick.pivot_min_magnitude))
      return false;
  }
  if (n.has("gait")) {
    const Node g = n.at("gait");
    if (!r.object(g, {"run_enter", "run_exit", "start_threshold", "stop_threshold", "walk_min_mps", "walk_max_mps", "run_mps",
                      "accel_mps2", "decel_mps2"}) ||
        !r.number(g, "run_enter", l.gait.run_enter) || !r.number(g, "run_exit", l.gait.run_exit) ||
        !r.number(g, "start_threshold", l.gait.start_threshold) || !r.number(g, "stop_threshold", l.gait.stop_threshold) ||
        !r.number(g, "walk_min_mps", l.gait.walk_min_mps) || !r.number(g, "walk_max_mps", l.gait.walk_max_mps) ||
        !r.number(g, "run_mps", l.gait.run_mps) || !r.number(g, "accel_mps2", l.gait.accel_mps2) ||
        !r.number(g, "decel_mps2", l.gait.decel_mps2))
      return false;
  }
  if (n.has("jump")) {
    const Node j = n.at("jump");
    if (!r.object(j, {"anticipation_s", "cooldown_s"}) || !r.number(j, "anticipation_s", l.jump.anticipation_s) ||
        !r.number(j, "cooldown_s", l.jump.cooldown_s))
      return false;
  }
  // The settings' own checks, placed at the field.
  if (Status v = validate(l); !v) return r.fail(Node{n.j, n.path + "." + v.error().where}, v.error().what);
  return true;
}

bool read_ik(Reader& r, const Node& n, CharacterDescription& d) {
  if (!r.object(n, {"legs", "pelvis", "foot_lock", "foot_placement", "look_at"}) || !r.string(n, "pelvis", d.pelvis, false)) return false;
  if (n.has("legs")) {
    const Node legs = n.at("legs");
    if (!r.object(legs, {"left", "right"})) return false;
    for (int side = 0; side < 2; ++side) {
      const char* key = side == 0 ? "left" : "right";
      if (!legs.has(key)) return r.fail(legs, std::string("missing \"") + key + "\"");
      const Node leg = legs.at(key);
      if (!leg.j.is_array() || leg.j.size() != 4) return r.fail(leg, "expected [hip, knee, ankle, toe] (four joint names)");
      for (std::size_t k = 0; k < 4; ++k) {
        if (!leg.j[k].is_string() || leg.j[k].get<std::string>().empty()) return r.fail(leg.at(k), "expected a joint name");
        d.legs[static_cast<std::size_t>(side)][k] = leg.j[k].get<std::string>();
      }
    }
  }
  if (n.has("foot_lock")) {
    const Node f = n.at("foot_lock");
    FootLockSettings& s = d.foot_lock;
    if (!r.object(f, {"enabled", "engage_height", "release_height", "max_drift", "max_twist_deg", "release_s", "step_s", "step_height"}) ||
        !r.boolean(f, "enabled", s.enabled) || !ranged(r, f, "engage_height", s.engage_height, 0.0f, 1.0f) ||
        !ranged(r, f, "release_height", s.release_height, 0.0f, 1.0f) || !ranged(r, f, "max_drift", s.max_drift, 0.0f, 10.0f) ||
        !degrees(r, f, "max_twist_deg", s.max_twist_rad, 0.0f, 180.0f) || !ranged(r, f, "release_s", s.release_s, 0.0f, 10.0f) ||
        !ranged(r, f, "step_s", s.step_s, 0.0f, 10.0f) || !ranged(r, f, "step_height", s.step_height, 0.0f, 1.0f))
      return false;
  }
  if (n.has("foot_placement")) {
    const Node f = n.at("foot_placement");
    FootPlacementSettings& s = d.foot_placement;
    if (!r.object(f, {"enabled", "time_constant_s", "soften", "max_drop", "max_slope_deg", "air_fade_s"}) ||
        !r.boolean(f, "enabled", s.enabled) || !ranged(r, f, "time_constant_s", s.time_constant_s, 0.0f, 10.0f) ||
        !ranged(r, f, "soften", s.soften, 0.0f, 0.99f) || !ranged(r, f, "max_drop", s.max_drop, 0.0f, 10.0f) ||
        !degrees(r, f, "max_slope_deg", s.max_slope, 0.0f, 90.0f) || !ranged(r, f, "air_fade_s", s.air_fade_s, 0.0f, 10.0f))
      return false;
  }
  if (n.has("look_at")) {
    const Node l = n.at("look_at");
    LookAtDesc a;
    if (!r.object(l, {"chain", "aim_axis", "up_axis", "offset", "max_yaw_deg", "max_pitch_up_deg", "max_pitch_down_deg"})) return false;
    if (!l.has("chain")) return r.fail(l, "missing \"chain\"");
    const Node chain = l.at("chain");
    if (!r.array(chain)) return false;
    if (chain.j.empty() || chain.j.size() > 8) return r.fail(chain, "expected 1 to 8 joints, the head last");
    for (std::size_t i = 0; i < chain.j.size(); ++i) {
      const Node c = chain.at(i);
      LookAtDesc::Joint j;
      if (!r.object(c, {"joint", "share"}) || !r.string(c, "joint", j.joint, true) || !ranged(r, c, "share", j.share, 0.0f, 1.0f))
        return false;
      a.chain.push_back(std::move(j));
    }
    if (!vec3_field(r, l, "aim_axis", a.aim_axis) || !vec3_field(r, l, "up_axis", a.up_axis) || !vec3_field(r, l, "offset", a.offset) ||
        !ranged(r, l, "max_yaw_deg", a.max_yaw_deg, 0.0f, 180.0f) || !ranged(r, l, "max_pitch_up_deg", a.max_pitch_up_deg, 0.0f, 90.0f) ||
        !ranged(r, l, "max_pitch_down_deg", a.max_pitch_down_deg, 0.0f, 90.0f))
      return false;
    const float la = glm::length(a.aim_axis), lu = glm::length(a.up_axis);
    if (!(la > 1e-6f) || !(lu > 1e-6f) || glm::length(glm::cross(a.aim_axis / la, a.up_axis / lu)) < 1e-3f)
      return r.fail(l, "aim_axis and up_axis must be non-zero and not parallel");
    d.look_at = std::move(a);
  }
  return true;
}

bool read_character(Reader& r, const Node& top, const std::filesystem::path& base, CharacterDescription& d) {
  if (!r.object(top, {"name", "mesh", "unit_m", "root_joint", "animations", "graph", "locomotion", "ik", "capsule", "ragdoll", "face",
                      "lods"}) ||
      !r.string(top, "name", d.name, false) || !path_field(r, top, "mesh", d.mesh, base, true) ||
      !r.string(top, "root_joint", d.root_joint, false) || !path_field(r, top, "graph", d.graph, base, true))
    return false;
  if (top.has("unit_m") && (!r.number(top, "unit_m", d.unit_m) || !(d.unit_m > 0.0f && d.unit_m <= 1e3f)))
    return r.failed ? false : r.fail(top.at("unit_m"), "must be > 0 (metres per file unit)");
  if (top.has("animations")) {
    const Node list = top.at("animations");
    if (!r.array(list)) return false;
    for (std::size_t i = 0; i < list.j.size(); ++i) {
      const Node a = list.at(i);
      AnimationFile f;
      if (!r.object(a, {"file", "clips", "as"}) || !path_field(r, a, "file", f.file, base, true)) return false;
      if (a.has("as")) {  // shorthand: the file's only clip, renamed
        if (a.has("clips")) return r.fail(a.at("as"), "give either \"as\" or \"clips\"");
        ClipPick p;
        if (!r.string(a, "as", p.as, true)) return false;
        if (p.as.empty()) return r.fail(a.at("as"), "an empty clip name");
        f.clips.push_back(std::move(p));
      }
      if (a.has("clips")) {
        const Node clips = a.at("clips");
        if (!r.array(clips)) return false;
        for (std::size_t k = 0; k < clips.j.size(); ++k) {
          const Node c = clips.at(k);
          ClipPick p;
          if (!r.object(c, {"from", "as"}) || !r.string(c, "from", p.from, false) || !r.string(c, "as", p.as, false)) return false;
          if (p.from.empty() && p.as.empty()) return r.fail(c, "give \"from\" (the file's clip), \"as\" (its name here) or both");
          f.clips.push_back(std::move(p));
        }
      }
      d.animations.push_back(std::move(f));
    }
  }
  if (top.has("locomotion") && !read_locomotion(r, top.at("locomotion"), d)) return false;
  if (top.has("ik") && !read_ik(r, top.at("ik"), d)) return false;
  if (top.has("capsule")) {
    const Node c = top.at("capsule");
    CapsuleDesc& k = d.capsule;
    if (!r.object(c, {"radius", "height", "step_height", "max_slope_deg"}) || !ranged(r, c, "radius", k.radius, 0.01f, 10.0f) ||
        !ranged(r, c, "height", k.height, 0.02f, 50.0f) || !ranged(r, c, "step_height", k.step_height, 0.0f, 10.0f) ||
        !ranged(r, c, "max_slope_deg", k.max_slope_deg, 1.0f, 89.0f))
      return false;
    if (!(k.height > 2.0f * k.radius)) return r.fail(c, "height must be more than twice the radius");
  }
  if (top.has("ragdoll")) {
    const Node g = top.at("ragdoll");
    RagdollDesc rd;
    if (!r.object(g, {"mass_kg", "parts"}) || !ranged(r, g, "mass_kg", rd.mass_kg, 1.0f, 1e4f) || !path_field(r, g, "parts", rd.parts, base, false))
      return false;
    d.ragdoll = std::move(rd);
  }
  if (top.has("face")) {
    const Node f = top.at("face");
    FaceDesc fd;
    if (!r.object(f, {"mesh"}) || !r.string(f, "mesh", fd.mesh, true)) return false;
    d.face = std::move(fd);
  }
  if (top.has("lods")) {
    const Node list = top.at("lods");
    if (!r.array(list)) return false;
    for (std::size_t i = 0; i < list.j.size(); ++i) {
      const Node l = list.at(i);
      LodDesc lod;
      if (!r.object(l, {"screen_height", "triangle_ratio", "bone_depth", "update_every"})) return false;
      if (!l.has("screen_height")) return r.fail(l, "missing \"screen_height\"");
      if (!ranged(r, l, "screen_height", lod.screen_height, 0.0f, 10.0f) || !ranged(r, l, "triangle_ratio", lod.triangle_ratio, 0.001f, 1.0f) ||
          !int_field(r, l, "bone_depth", lod.bone_depth, -1, 1000) || !int_field(r, l, "update_every", lod.update_every, 1, 100))
        return false;
      if (i > 0 && !(lod.screen_height < d.lods.back().screen_height))
        return r.fail(l.at("screen_height"), "levels go from near to far: each screen_height below the one before");
      d.lods.push_back(lod);
    }
  }
  return true;
}

}  // namespace

Result<Course> parse_course_json(std::string_view text, const std::string& name) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return make_error("not valid JSON", "", name);
  Reader r{name, {}, false};
  Course out;
  if (!read_course(r, Node{j, ""}, out)) return r.error;
  return out;
}

Result<Course> read_course_file(const std::filesystem::path& path) {
  ANIMA_TRY(const auto bytes, read_file(path));
  return parse_course_json(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), path.string());
}

Result<CharacterDescription> parse_character_json(std::string_view text, const std::string& name, const std::filesystem::path& base_dir) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return make_error("not valid JSON", "", name);
  Reader r{name, {}, false};
  CharacterDescription out;
  out.source = name;
  if (!read_character(r, Node{j, ""}, base_dir, out)) return r.error;
  return out;
}

Result<CharacterDescription> read_character_file(const std::filesystem::path& path) {
  ANIMA_TRY(const auto bytes, read_file(path));
  return parse_character_json(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), path.string(),
                              path.parent_path());
}

std::string to_json(const Course& course) {
  json samples = json::array();
  for (const CourseSample& s : course.samples) {
    json o = {{"t", s.t}, {"stick", {s.stick.x, s.stick.y}}};
    if (s.jump) o["jump"] = true;
    samples.push_back(std::move(o));
  }
  return json{{"samples", std::move(samples)}}.dump(1);
}

}  // namespace anima::character
