// Loading a character description: files -> metres -> clips bound by name -> packed -> clip set
// -> graph -> setup. Every error names the description's field or the file it is about.
#include "anima/character_assets/character_asset.h"

#include <cmath>
#include <string>
#include <utility>

#include "anima/character/character_json.h"
#include "anima/graph/foot_contacts.h"
#include "anima/graph/graph_json.h"
#include "anima/importers/importers.h"
#include "anima/offline/bind_clip.h"
#include "anima/offline/pack_clip.h"
#include "anima/offline/units.h"
#include "anima/skeleton/skeleton.h"
#if ANIMA_HAVE_MESH_LOD
#include "anima/mesh_lod/mesh_lod.h"
#endif

namespace anima::character {

namespace {

// A clip to be: where it came from and what it is called here.
struct PendingClip {
  Clip clip;
  LoadedClipInfo info;
  std::string where;  // the description field that named it
};

std::string clip_names(const Asset& a) {
  std::string s;
  for (const Clip& c : a.clips) s += (s.empty() ? "'" : ", '") + c.name + "'";
  return s.empty() ? "none" : s;
}

// The root's horizontal speed over the clip (first to last key of its translation).
float root_speed(const Clip& c, int root) {
  if (root < 0 || static_cast<std::size_t>(root) >= c.joints.size() || !(c.duration_s > 0.0f)) return 0.0f;
  const auto& t = c.joints[static_cast<std::size_t>(root)].translation;
  if (t.times.size() < 2) return 0.0f;
  const vec3 a = clip::sample(t, 0.0f), b = clip::sample(t, c.duration_s);
  return std::hypot(b.x - a.x, b.z - a.z) / c.duration_s;
}

}  // namespace

Result<std::unique_ptr<CharacterAsset>> CharacterAsset::load_file(const std::filesystem::path& path) {
  ANIMA_TRY(CharacterDescription d, read_character_file(path));
  return load(d);
}

Result<std::unique_ptr<CharacterAsset>> CharacterAsset::load(const CharacterDescription& d) {
  const std::string source = d.source.string();
  auto fail = [&](std::string what, std::string where) { return make_error(std::move(what), std::move(where), source); };
  std::unique_ptr<CharacterAsset> c(new CharacterAsset());
  c->description_ = d;

  // The mesh, in metres.
  importers::ImportReport report;
  auto mesh = importers::load(d.mesh, &report);
  if (!mesh) return mesh.error().in_file(d.mesh.string());
  c->mesh_ = std::move(*mesh);
  for (const std::string& r : report.repairs) c->repairs_.push_back(d.mesh.string() + ": repaired: " + r);
  c->source_unit_m_ = d.unit_m > 0.0f ? d.unit_m : c->mesh_.unit_m;
  c->mesh_.unit_m = c->source_unit_m_;
  ANIMA_CHECK(offline::to_metres(c->mesh_));
  // Facing +z, as the Character expects: a rig whose feet (ankle to toe, rest pose) point
  // elsewhere is turned about y, its animation files with it.
  quat turn(1.0f, 0.0f, 0.0f, 0.0f);
  if (!d.legs[0][0].empty()) {
    const Skeleton& rest_sk = c->mesh_.skeleton;
    std::vector<mat4> rest(rest_sk.joint_count());
    ANIMA_CHECK(skeleton::local_to_model(rest_sk, rest_sk.rest_pose(), rest));
    vec3 forward(0.0f);
    for (const auto& leg : d.legs) {
      const int ankle = rest_sk.find(leg[2]), toe = rest_sk.find(leg[3]);
      if (ankle >= 0 && toe >= 0) forward += vec3(rest[static_cast<std::size_t>(toe)][3]) - vec3(rest[static_cast<std::size_t>(ankle)][3]);
    }
    forward.y = 0.0f;
    if (glm::length(forward) > 1e-4f) {
      const float yaw = std::atan2(forward.x, forward.z);  // 0 = +z
      if (std::abs(yaw) > 0.0175f) {
        turn = glm::angleAxis(-yaw, vec3(0.0f, 1.0f, 0.0f));
        ANIMA_CHECK(offline::rotate_asset(c->mesh_, turn));
        c->turned_deg_ = -yaw * 57.2957795f;
      }
    }
  }
  const Skeleton& sk = c->mesh_.skeleton;
  auto joint = [&](const std::string& name, const std::string& where) -> Result<int> {
    const int j = sk.find(name);
    if (j < 0) return fail("no joint '" + name + "' in " + d.mesh.string(), where);
    return j;
  };
  int root = 0;
  if (!d.root_joint.empty()) {
    ANIMA_TRY(root, joint(d.root_joint, "root_joint"));
  }

  // Clips: the mesh file's own, then the animation files', bound to the mesh's skeleton.
  std::vector<PendingClip> pending;
  for (Clip& own : c->mesh_.clips) {
    PendingClip p{std::move(own), {}, "mesh"};
    p.info.file = d.mesh;
    p.info.matched_joints = p.info.clip_joints = sk.joint_count();
    pending.push_back(std::move(p));
  }
  c->mesh_.clips.clear();
  for (std::size_t i = 0; i < d.animations.size(); ++i) {
    const AnimationFile& f = d.animations[i];
    const std::string where = "animations[" + std::to_string(i) + "]";
    importers::ImportReport r;
    auto anim = importers::load(f.file, &r);
    if (!anim) return anim.error().in_file(f.file.string());
    for (const std::string& s : r.repairs) c->repairs_.push_back(f.file.string() + ": repaired: " + s);
    ANIMA_CHECK(offline::to_metres(*anim));
    if (c->turned_deg_ != 0.0f) ANIMA_CHECK(offline::rotate_asset(*anim, turn));
    std::vector<std::pair<const Clip*, std::string>> picks;  // clip, name here, field
    std::vector<std::string> fields;
    if (f.clips.empty()) {
      if (anim->clips.empty()) return fail(f.file.string() + " has no clip", where + ".file");
      for (const Clip& clip : anim->clips) picks.emplace_back(&clip, clip.name), fields.push_back(where);
    }
    for (std::size_t k = 0; k < f.clips.size(); ++k) {
      const ClipPick& pick = f.clips[k];
      const std::string field = where + (d.animations[i].clips.size() == 1 && pick.from.empty() ? ".as" : ".clips[" + std::to_string(k) + "]");
      const Clip* found = nullptr;
      if (pick.from.empty()) {
        if (anim->clips.size() != 1)
          return fail(f.file.string() + " has " + std::to_string(anim->clips.size()) + " clips (" + clip_names(*anim) +
                          "): say which with \"from\"",
                      field);
        found = &anim->clips[0];
      } else {
        for (const Clip& clip : anim->clips)
          if (clip.name == pick.from) found = &clip;
        if (!found) return fail("no clip '" + pick.from + "' in " + f.file.string() + " (it has " + clip_names(*anim) + ")", field + ".from");
      }
      picks.emplace_back(found, pick.as.empty() ? found->name : pick.as);
      fields.push_back(field);
    }
    for (std::size_t k = 0; k < picks.size(); ++k) {
      offline::BindReport bound;
      auto clip = offline::bind_clip_by_name(*picks[k].first, anim->skeleton, sk, {}, &bound);
      if (!clip) return fail(clip.error().what + " (" + f.file.string() + " onto " + d.mesh.string() + ")", fields[k]);
      PendingClip p{std::move(*clip), {}, fields[k]};
      p.clip.name = picks[k].second;
      p.info.file = f.file;
      p.info.matched_joints = bound.matched;
      p.info.clip_joints = bound.clip_joints;
      pending.push_back(std::move(p));
    }
  }
  for (std::size_t i = 0; i < pending.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (pending[i].clip.name == pending[k].clip.name)
        return fail("a second clip named '" + pending[i].clip.name + "' (the first from " + pending[k].info.file.string() + ")",
                    pending[i].where);
  if (pending.empty()) return fail("no clips: the mesh file has none and no animation file is named", "animations");

  // Packed, into the clip set (events and packed clips kept here: the set points at them).
  ANIMA_TRY(graph::ClipSet set, graph::ClipSet::create(sk, root));
  c->clips_ = std::make_unique<graph::ClipSet>(std::move(set));
  c->events_.reserve(pending.size());
  for (PendingClip& p : pending) {
    ANIMA_TRY(PackedClip packed, offline::pack_clip(p.clip, sk));
    c->packed_.push_back(std::make_unique<PackedClip>(std::move(packed)));
    c->events_.push_back(p.clip.events);
    ANIMA_CHECK(c->clips_->add(p.clip.name, *c->packed_.back(), c->events_.back()));
    p.info.name = p.clip.name;
    p.info.duration_s = p.clip.duration_s;
    p.info.root_speed_mps = root_speed(p.clip, root);
    c->clip_info_.push_back(p.info);
  }

  // The legs: joints by name; foot-down sync markers on every clip where both feet touch down.
  const bool has_legs = !d.legs[0][0].empty();
  std::array<std::array<int, 4>, 2> legs{};
  if (has_legs) {
    for (std::size_t side = 0; side < 2; ++side)
      for (std::size_t k = 0; k < 4; ++k) {
        ANIMA_TRY(legs[side][k], joint(d.legs[side][k], std::string("ik.legs.") + (side == 0 ? "left" : "right") + "[" +
                                                            std::to_string(k) + "]"));
      }
    const char* const left[4] = {d.legs[0][0].c_str(), d.legs[0][1].c_str(), d.legs[0][2].c_str(), d.legs[0][3].c_str()};
    const char* const right[4] = {d.legs[1][0].c_str(), d.legs[1][1].c_str(), d.legs[1][2].c_str(), d.legs[1][3].c_str()};
    auto chained = legs_by_name(sk, left, right);
    if (!chained) return fail(chained.error().what + " (hip, knee, ankle, toe: each an ancestor of the next)", "ik.legs");
    c->setup_.legs = *chained;
    c->foot_points_ = {legs[0][2], legs[0][3], legs[1][2], legs[1][3]};
    for (std::size_t i = 0; i < c->clip_info_.size(); ++i) {
      auto markers = graph::set_foot_down_markers(*c->clips_, static_cast<graph::ClipId>(i), legs[0][2], legs[1][2], {}, legs[0][3],
                                                  legs[1][3]);
      c->clip_info_[i].sync_markers = markers ? *markers : 0;  // an idle or a hop has none: plain time
    }
  }

  // The graph, compiled against the clips (its errors are the graph file's).
  auto file = graph::read_graph_file(d.graph);
  if (!file) return file.error();
  auto compiled = graph::compile_graph(file->desc, *c->clips_, file->options);
  if (!compiled) return compiled.error().in_file(d.graph.string());
  c->graph_ = std::make_unique<graph::Graph>(std::move(*compiled));

  // The setup: the graph, the settings, the speeds of the walk and run clips.
  CharacterSetup& s = c->setup_;
  s.graph = c->graph_.get();
  s.locomotion = d.locomotion;
  s.jump_speed_mps = d.jump_speed_mps;
  s.wall_lookahead_s = d.wall_lookahead_s;
  s.foot_lock = d.foot_lock;
  s.foot_placement = d.foot_placement;
  auto clip_speed = [&](const std::string& name, const char* where) -> Result<float> {
    for (const LoadedClipInfo& i : c->clip_info_)
      if (i.name == name) {
        if (!(i.root_speed_mps > 0.01f)) return fail("clip '" + name + "' does not move its root (speed 0)", where);
        return i.root_speed_mps;
      }
    return fail("no clip '" + name + "'", where);
  };
  if (!d.walk_clip.empty()) {
    ANIMA_TRY(s.walk_clip_mps, clip_speed(d.walk_clip, "locomotion.walk_clip"));
  }
  if (!d.run_clip.empty()) {
    ANIMA_TRY(s.locomotion.gait.run_mps, clip_speed(d.run_clip, "locomotion.run_clip"));
    if (s.locomotion.gait.run_mps < s.locomotion.gait.walk_max_mps)
      return fail("the run clip moves at " + std::to_string(s.locomotion.gait.run_mps) + " m/s, below gait.walk_max_mps (" +
                      std::to_string(s.locomotion.gait.walk_max_mps) + "): lower walk_max_mps",
                  "locomotion.run_clip");
  }
  if (!d.pelvis.empty()) {
    ANIMA_TRY(s.foot_placement.pelvis, joint(d.pelvis, "ik.pelvis"));
  }
  if (d.look_at) {
    LookAtSettings& la = s.look_at;
    for (std::size_t i = 0; i < d.look_at->chain.size(); ++i) {
      ANIMA_TRY(const int j, joint(d.look_at->chain[i].joint, "ik.look_at.chain[" + std::to_string(i) + "].joint"));
      c->look_at_.push_back(j);
      la.chain[i] = ik::AimJoint{j, d.look_at->chain[i].share};
    }
    la.chain_size = d.look_at->chain.size();
    la.aim_axis = glm::normalize(d.look_at->aim_axis);
    la.up_axis = glm::normalize(d.look_at->up_axis);
    la.offset = d.look_at->offset;
    la.max_yaw = d.look_at->max_yaw_deg / 57.2957795f;
    la.max_pitch_up = d.look_at->max_pitch_up_deg / 57.2957795f;
    la.max_pitch_down = d.look_at->max_pitch_down_deg / 57.2957795f;
  }
  if (d.face) {
    for (std::size_t m = 0; m < c->mesh_.meshes.size(); ++m)
      if (c->mesh_.meshes[m].name == d.face->mesh) c->face_mesh_ = static_cast<int>(m);
    if (c->face_mesh_ < 0) return fail("no mesh '" + d.face->mesh + "' in " + d.mesh.string(), "face.mesh");
    if (c->mesh_.meshes[static_cast<std::size_t>(c->face_mesh_)].morph_targets.empty())
      return fail("mesh '" + d.face->mesh + "' has no morph targets to make faces with", "face.mesh");
  }
  if (d.ragdoll && !d.ragdoll->parts.empty() && !std::filesystem::exists(d.ragdoll->parts))
    return fail("no file " + d.ragdoll->parts.string(), "ragdoll.parts");
  for (std::size_t i = 0; i < d.lods.size(); ++i)
    if (d.lods[i].bone_depth > static_cast<int>(sk.depth()))
      return fail("bone_depth " + std::to_string(d.lods[i].bone_depth) + " is deeper than the skeleton (" + std::to_string(sk.depth()) + ")",
                  "lods[" + std::to_string(i) + "].bone_depth");
  // Levels of detail: the meshes simplified per level.
  for (std::size_t i = 0; i < d.lods.size(); ++i) {
#if ANIMA_HAVE_MESH_LOD
    std::vector<SkinnedMesh> level;
    for (const SkinnedMesh& m : c->mesh_.meshes) {
      if (d.lods[i].triangle_ratio >= 1.0f) {
        level.push_back(m);
        continue;
      }
      mesh_lod::LodOptions o;
      o.triangle_ratio = d.lods[i].triangle_ratio;
      o.max_error = 0.05f;  // of the mesh's extent: a bound the ratio reaches first at any sensible distance
      auto lod = mesh_lod::simplify(m, sk.joint_count(), o);
      if (!lod) return fail(lod.error().what + " (mesh '" + m.name + "')", "lods[" + std::to_string(i) + "].triangle_ratio");
      level.push_back(std::move(lod->mesh));
    }
    c->lod_meshes_.push_back(std::move(level));
    c->lod_heights_.push_back(d.lods[i].screen_height);
#else
    return fail("this build has no mesh LODs (ANIMA_WITH_MESHOPT off)", "lods");
#endif
  }
  // The Character's own checks (settings the measured speeds may break).
  {
    struct StandStill final : Mover {
      void move(const vec3&, float, float) override {}
      vec3 feet() const override { return vec3(0.0f); }
      bool on_ground() const override { return true; }
    } still;
    auto probe = Character::create(s, still);
    if (!probe) return fail(probe.error().what, probe.error().where.empty() ? "locomotion" : "locomotion." + probe.error().where);
  }
  return c;
}

}  // namespace anima::character
