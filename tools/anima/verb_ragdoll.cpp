// anima ragdoll FILE|--procedural [--mass KG] [--parts PARTS.json] [--json]: the ragdoll built
// from a skeleton and its skin: bodies (bone, shape, size, mass) and joints (type, parent, child,
// limits).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <numbers>

#include <nlohmann/json.hpp>

#include "anima/physics/ragdoll_desc.h"
#include "anima/procedural/humanoid.h"
#include "verbs.h"

namespace anima::tool {
namespace {

// {"pelvis": "Hips", "head": "Head", ...}: body part -> joint name.
Result<physics::PartOverrides> read_parts(const std::string& path) {
  std::ifstream in(path);
  if (!in) return make_error("cannot open the parts file", {}, path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    return make_error(std::string("not JSON: ") + e.what(), "byte " + std::to_string(e.byte), path);
  }
  if (!j.is_object()) return make_error("expected an object of body part -> joint name, e.g. {\"pelvis\": \"Hips\"}", {}, path);
  physics::PartOverrides parts;
  for (const auto& [part, joint] : j.items()) {
    if (!joint.is_string()) return make_error("the joint name must be a string", part, path);
    parts.emplace_back(part, joint.get<std::string>());
  }
  return parts;
}

double deg(float radians) { return std::round(double(radians) * 180.0 / std::numbers::pi * 100.0) / 100.0; }
double r4(float v) { return std::round(double(v) * 1e4) / 1e4; }
nlohmann::json vec(const vec3& v) { return {r4(v.x), r4(v.y), r4(v.z)}; }

}  // namespace

void add_ragdoll_verb(CLI::App& app) {
  struct Options {
    std::string file, parts;
    float mass = 70.0f;
    bool procedural = false, json = false, simple = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* verb = app.add_subcommand("ragdoll", "Build the ragdoll of a humanoid asset and print its bodies and joints");
  verb->footer(
      "Finds the body parts from the hierarchy and the rest pose (names are not needed), fits one body\n"
      "per part to the skin it carries (capsules for limbs and head, boxes for torso, hands, feet), shares\n"
      "the mass by volume and joins the bodies with hinges (knees, elbows) and cone-twists. Sizes and\n"
      "positions are in the file's units (unit_m says how many metres one is); masses in kg. Shape sizes:\n"
      "capsule [radius, length between the cap centres], box [x, y, z] full extents along its axes.\n"
      "A parts file overrides or supplies parts: {\"pelvis\": \"Hips\", \"head\": \"Head\", ...} with the parts\n"
      "pelvis spine chest head upper_arm_l lower_arm_l hand_l upper_arm_r lower_arm_r hand_r upper_leg_l\n"
      "lower_leg_l foot_l upper_leg_r lower_leg_r foot_r.\n"
      "Examples:\n  anima ragdoll CesiumMan.gltf\n  anima ragdoll --procedural --json\n"
      "  anima ragdoll skeleton.fbx --mass 80 --parts pab_parts.json --json");
  auto* file = verb->add_option("file", opt->file, "Asset file");
  auto* proc = verb->add_flag("--procedural", opt->procedural, "Use the built-in procedural character");
  file->excludes(proc);
  verb->add_option("--mass", opt->mass, "Total mass in kg (default 70)");
  verb->add_option("--parts", opt->parts, "JSON file of body part -> joint name overrides");
  verb->add_flag("--simple", opt->simple, "11 bodies (no spine, hands, feet: Bullet's classic ragdoll) instead of 16");
  verb->add_flag("--json", opt->json, "Print JSON");
  add_verb(app, verb, [opt]() -> int {
    if (opt->file.empty() && !opt->procedural) return report_error(make_error("ragdoll needs a FILE (or --procedural)"));
    Result<Asset> asset = opt->procedural ? procedural::make_humanoid() : load_asset(opt->file);
    if (!asset) return report_error(asset.error());
    physics::RagdollOptions options;
    options.total_mass = opt->mass;
    options.simple = opt->simple;
    if (!opt->parts.empty()) {
      auto parts = read_parts(opt->parts);
      if (!parts) return report_error(parts.error());
      options.overrides = std::move(*parts);
    }
    const std::string source = opt->procedural ? "procedural" : opt->file;
    auto desc = physics::build_ragdoll_desc(asset->skeleton, asset->meshes, options);
    if (!desc) return report_error(desc.error().in_file(source));
    const Skeleton& sk = asset->skeleton;
    auto bone = [&](int j) { return sk.name(std::size_t(j)); };
    nlohmann::ordered_json bodies = nlohmann::ordered_json::array(), joints = nlohmann::ordered_json::array();
    for (const physics::RagdollBody& b : desc->bodies) {
      const bool capsule = b.shape == physics::BodyShape::kCapsule;
      nlohmann::ordered_json size = capsule ? nlohmann::ordered_json{r4(b.radius), r4(b.length)}
                                            : nlohmann::ordered_json{r4(2 * b.box.half_extents.x), r4(2 * b.box.half_extents.y),
                                                                     r4(2 * b.box.half_extents.z)};
      bodies.push_back({{"bone", bone(b.joint)},
                        {"part", physics::body_part_name(b.part)},
                        {"shape", physics::shape_name(b.shape)},
                        {"size", size},
                        {"mass", r4(b.mass)},
                        {"center", vec(b.box.center)},
                        {"axis", vec(b.box.axes[0])},
                        {"vertices", b.vertex_count}});
    }
    for (const physics::RagdollJoint& j : desc->joints) {
      const bool hinge = j.type == physics::RagdollJointType::kHinge;
      nlohmann::ordered_json limits = hinge ? nlohmann::ordered_json{{"min_deg", deg(j.min_angle)}, {"max_deg", deg(j.max_angle)}}
                                            : nlohmann::ordered_json{{"swing1_deg", deg(j.swing1)}, {"swing2_deg", deg(j.swing2)},
                                                                     {"twist_deg", deg(j.twist)}};
      joints.push_back({{"type", physics::joint_type_name(j.type)},
                        {"parent", bone(desc->bodies[std::size_t(j.parent)].joint)},
                        {"child", bone(desc->bodies[std::size_t(j.child)].joint)},
                        {"pivot", vec(j.pivot)},
                        {"axis", vec(hinge ? j.frame[2] : j.frame[0])},
                        {"limits", limits}});
    }
    if (opt->json) {
      nlohmann::ordered_json out = {{"file", source}, {"unit_m", asset->unit_m}, {"total_mass", r4(desc->total_mass)},
                                    {"bodies", bodies}, {"joints", joints}};
      std::cout << out.dump() << "\n";
      return 0;
    }
    std::printf("%s: %zu bodies, %zu joints, %.1f kg (sizes in file units; 1 unit = %g m)\n", source.c_str(), desc->bodies.size(),
                desc->joints.size(), desc->total_mass, double(asset->unit_m));
    std::printf("  %-12s %-16s %-8s %-26s %8s %9s\n", "part", "bone", "shape", "size", "mass kg", "vertices");
    for (const auto& b : bodies) {
      std::string size;
      for (const auto& v : b["size"]) size += (size.empty() ? "" : " x ") + nlohmann::json(v).dump();
      std::printf("  %-12s %-16s %-8s %-26s %8.2f %9zu\n", b["part"].get<std::string>().c_str(), b["bone"].get<std::string>().c_str(),
                  b["shape"].get<std::string>().c_str(), size.c_str(), b["mass"].get<double>(), b["vertices"].get<std::size_t>());
    }
    std::printf("  %-10s %-16s %-16s %s\n", "joint", "parent", "child", "limits (degrees)");
    for (const auto& j : joints) std::printf("  %-10s %-16s %-16s %s\n", j["type"].get<std::string>().c_str(), j["parent"].get<std::string>().c_str(),
                                             j["child"].get<std::string>().c_str(), j["limits"].dump().c_str());
    return 0;
  });
}

}  // namespace anima::tool
