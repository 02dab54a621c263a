// anima retarget SRC --to TARGET|procedural [--map MAP.json] [--clip C] --out F.anima [--json]:
// the source's clips on the target's skeleton (retarget.h), written with the target's skeleton
// and meshes so the result can be rendered or played; what it measured on stderr or as JSON.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "anima/procedural/humanoid.h"
#include "anima/retarget/retarget.h"
#include "verbs.h"

namespace anima::tool {
namespace {

// {"source": {"hips": "Hips", ...}, "target": {...}}: bone -> joint name.
Result<std::pair<retarget::NameOverrides, retarget::NameOverrides>> read_map(const std::string& path) {
  std::ifstream in(path);
  if (!in) return make_error("cannot open the map file", {}, path);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return make_error("not a JSON object", {}, path);
  std::pair<retarget::NameOverrides, retarget::NameOverrides> out;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() != "source" && it.key() != "target") return make_error("unknown key (source, target)", it.key(), path);
    if (!it.value().is_object()) return make_error("expected an object of bone -> joint name", it.key(), path);
    for (auto b = it.value().begin(); b != it.value().end(); ++b) {
      if (!b.value().is_string()) return make_error("expected a joint name", it.key() + "." + b.key(), path);
      (it.key() == "source" ? out.first : out.second).emplace_back(b.key(), b.value().get<std::string>());
    }
  }
  return out;
}

double r4(float v) { return std::round(double(v) * 1e4) / 1e4 + 0.0; }

}  // namespace

void add_retarget_verb(CLI::App& app) {
  struct Options {
    std::string source, target, map, clip, out;
    bool json = false, no_contacts = false;
    float rate = 60.0f;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* verb = app.add_subcommand("retarget", "Retarget clips from one humanoid skeleton onto another");
  verb->footer(
      "Finds each skeleton's humanoid bones (hips, spine, chest, neck, head, shoulders, arms, legs, feet, toes) by\n"
      "name (CMU/BVH, Mixamo-style, 3ds Max Biped, the procedural humanoid) and, where names fail, from the\n"
      "hierarchy and rest pose; carries each bone's rotation away from its rest pose onto the target in world space\n"
      "with the rest directions aligned (T-pose onto A-pose works); scales the hips' path by leg length; holds planted\n"
      "feet (found in the source: low and slow) with two-bone IK. TARGET is an asset file or 'procedural' (the\n"
      "built-in humanoid). Writes the target's skeleton and meshes with the retargeted clips to F.anima (a clip\n"
      "named like one of the target's own gets '_retargeted'). A map file names bones where the guess is wrong:\n"
      "{\"source\": {\"hips\": \"Hips\", \"upper_arm_l\": \"LeftArm\"}, \"target\": {...}}.\n"
      "--json prints per clip: frames, contacts held, max_contact_drift_cm, max_knee_violation_deg, finite, scale,\n"
      "and both bone maps.\n"
      "Examples:\n"
      "  anima retarget 01_01.bvh --to procedural --out cmu_on_humanoid.anima\n"
      "  anima retarget walk.fbx --to CesiumMan.gltf --out walk_cesium.anima --json\n"
      "  anima render cmu_on_humanoid.anima --frames 0:240 --out cmu.mp4");
  verb->add_option("SRC", opt->source, "The asset whose clips are retargeted")->required();
  verb->add_option("--to", opt->target, "The target asset, or 'procedural'")->required();
  verb->add_option("--map", opt->map, "Bone-name overrides (JSON: source and target objects)");
  verb->add_option("--clip", opt->clip, "Only this clip (name or index; default: all)");
  verb->add_option("--out", opt->out, "Output .anima")->required();
  verb->add_option("--rate", opt->rate, "Keys per second of the clips made (default 60)");
  verb->add_flag("--no-contacts", opt->no_contacts, "Do not hold planted feet with IK");
  verb->add_flag("--json", opt->json, "Print what was measured as JSON on stdout");
  add_verb(app, verb, [opt]() -> int {
    auto source = load_asset(opt->source);
    if (!source) return report_error(source.error());
    Result<Asset> target = opt->target == "procedural" ? procedural::make_humanoid() : load_asset(opt->target);
    if (!target) return report_error(target.error());
    std::pair<retarget::NameOverrides, retarget::NameOverrides> names;
    if (!opt->map.empty()) {
      auto m = read_map(opt->map);
      if (!m) return report_error(m.error());
      names = std::move(*m);
    }
    if (source->clips.empty()) return report_error(make_error("no clips to retarget", {}, opt->source));
    std::vector<int> picks;
    if (!opt->clip.empty()) {
      auto k = select_clip(*source, opt->clip);
      if (!k) return report_error(k.error());
      picks.push_back(*k);
    } else {
      for (std::size_t k = 0; k < source->clips.size(); ++k) picks.push_back(static_cast<int>(k));
    }
    retarget::RetargetOptions o;
    o.source_unit_m = source->unit_m;
    o.target_unit_m = target->unit_m;
    o.sample_rate_hz = opt->rate;
    o.keep_foot_contacts = !opt->no_contacts;
    Asset out = *target;
    nlohmann::ordered_json clips = nlohmann::ordered_json::array();
    retarget::RetargetReport r;
    for (int k : picks) {
      auto clip = retarget::retarget_clip(source->clips[static_cast<std::size_t>(k)], source->skeleton, target->skeleton, o, names.first,
                                          names.second, &r);
      if (!clip) return report_error(clip.error().file.empty() ? clip.error().in_file(opt->source) : clip.error());
      if (out.find_clip(clip->name) >= 0) clip->name += "_retargeted";
      std::fprintf(stderr, "anima: retarget: '%s' %.2f s, %d frames, legs x%.3f, %d contacts held (drift up to %.2f cm), knees up to %.1f deg past "
                   "their hinge%s\n", clip->name.c_str(), clip->duration_s, r.frames, r.scale, r.contacts, 100.0f * r.max_contact_drift_m,
                   r.max_knee_violation_deg, r.finite ? "" : ", NOT FINITE");
      clips.push_back({{"name", clip->name},
                       {"duration_s", r4(clip->duration_s)},
                       {"frames", r.frames},
                       {"contacts", r.contacts},
                       {"max_contact_drift_cm", r4(100.0f * r.max_contact_drift_m)},
                       {"max_knee_violation_deg", r4(r.max_knee_violation_deg)},
                       {"finite", r.finite},
                       {"scale", r4(r.scale)}});
      out.clips.push_back(std::move(*clip));
    }
    if (auto saved = format::save_anima(out, opt->out); !saved) return report_error(saved.error());
    if (opt->json) {
      auto bones = [](const Skeleton& sk, const retarget::BoneMap& m) {
        nlohmann::ordered_json j = nlohmann::ordered_json::object();
        for (std::size_t b = 0; b < retarget::kBoneCount; ++b)
          j[retarget::to_string(static_cast<retarget::Bone>(b))] =
              m.joint[b] >= 0 ? nlohmann::ordered_json(sk.name(static_cast<std::size_t>(m.joint[b]))) : nlohmann::ordered_json(nullptr);
        return j;
      };
      std::cout << nlohmann::ordered_json{{"out", opt->out},
                                          {"clips", clips},
                                          {"source_bones", bones(source->skeleton, r.source)},
                                          {"target_bones", bones(target->skeleton, r.target)}}
                       .dump()
                << "\n";
    } else {
      std::printf("%s\n", opt->out.c_str());
    }
    return 0;
  });
}

}  // namespace anima::tool
