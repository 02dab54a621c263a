#include "anima/demos/character.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "anima/character_bullet/capsule_mover.h"
#include "anima/character_procedural/procedural_character.h"
#include "anima/ik/ground.h"
#include "anima/physics_bullet/character_capsule.h"
#include "anima/physics_bullet/world.h"
#include "anima/render/camera.h"
#include "anima/render/context.h"
#include "anima/render/debug_draw.h"
#include "anima/render/renderer.h"
#include "frames.h"

namespace anima::demos {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;
constexpr vec3 kUp(0.0f, 1.0f, 0.0f);
constexpr int kSimHz = 60;

// ---- the level ----

// Laid out along the default course's path (+z out, then back): flat ground; a ramp up from
// z = 2.5 to a 0.3 m platform at z = 5.5 (the first run goes up it and stops on the platform);
// two 10 cm steps down at z = 9.5 and 9.85 (the slow walk goes down them); a 0.9 m wall across
// z = 19.5 (the second run ends against it and turns back).
constexpr float kWallFace = 19.5f, kWallHalfWidth = 2.5f;

struct LevelBox {
  physics::Obb box;
  vec3 color;
};

std::vector<LevelBox> level_boxes() {
  const vec3 stone(0.13f, 0.12f, 0.11f), step(0.10f, 0.10f, 0.095f), brick(0.36f, 0.12f, 0.07f);
  std::vector<LevelBox> boxes;
  // The ramp: its top face from (z 2.5, y 0) to (z 5.5, y 0.3), 0.3 m thick.
  const float run = 3.0f, rise = 0.3f, thick = 0.3f;
  const float slope = std::atan2(rise, run), length = std::hypot(run, rise);
  const glm::mat3 axes = glm::mat3_cast(glm::angleAxis(-slope, vec3(1.0f, 0.0f, 0.0f)));
  const vec3 along = axes * vec3(0.0f, 0.0f, 1.0f), normal = axes * kUp;
  boxes.push_back({physics::Obb{vec3(0.0f, 0.0f, 2.5f) + along * (0.5f * length) - normal * (0.5f * thick), axes,
                                vec3(1.5f, 0.5f * thick, 0.5f * length)},
                   stone});
  boxes.push_back({physics::Obb{vec3(0.0f, 0.15f, 7.5f), glm::mat3(1.0f), vec3(1.5f, 0.15f, 2.0f)}, stone});
  boxes.push_back({physics::Obb{vec3(0.0f, 0.1f, 9.675f), glm::mat3(1.0f), vec3(1.5f, 0.1f, 0.175f)}, step});
  boxes.push_back({physics::Obb{vec3(0.0f, 0.05f, 10.025f), glm::mat3(1.0f), vec3(1.5f, 0.05f, 0.175f)}, step});
  boxes.push_back({physics::Obb{vec3(0.0f, 0.45f, kWallFace + 0.15f), glm::mat3(1.0f), vec3(kWallHalfWidth, 0.45f, 0.15f)}, brick});
  return boxes;
}

// The boxes as triangles: flat-shaded faces (4 vertices each) for the renderer, and with a floor
// quad under them for the feet (ik::TriangleGround).
struct LevelMesh {
  std::vector<vec3> positions, normals;
  std::vector<vec4> colors;
  std::vector<std::uint32_t> indices;
};

void add_box_faces(const LevelBox& b, LevelMesh& m) {
  const physics::Obb& o = b.box;
  for (int a = 0; a < 3; ++a)
    for (float sign : {-1.0f, 1.0f}) {
      const vec3 n = sign * o.axes[a];
      vec3 u = o.axes[(a + 1) % 3] * o.half_extents[(a + 1) % 3];
      const vec3 v = o.axes[(a + 2) % 3] * o.half_extents[(a + 2) % 3];
      if (glm::dot(glm::cross(u, v), n) < 0.0f) u = -u;  // counter-clockwise seen from outside
      const vec3 c = o.center + n * o.half_extents[a];
      const auto base = static_cast<std::uint32_t>(m.positions.size());
      for (const vec3& p : {c - u - v, c + u - v, c + u + v, c - u + v}) {
        m.positions.push_back(p);
        m.normals.push_back(n);
        // Tops a little lighter than the sides, so edges read.
        m.colors.push_back(vec4(b.color * (n.y > 0.5f ? 1.0f : 0.8f), 1.0f));
      }
      m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
    }
}

// A capsule in its own Bullet world of the level (run_course makes two: the character and the
// twin its response latency is measured against).
struct LevelMover final : character::Mover {
  std::unique_ptr<physics_bullet::World> world;
  std::optional<physics_bullet::CharacterCapsule> capsule;
  std::optional<character_bullet::CapsuleMover> mover;
  void move(const vec3& velocity, float jump_speed, float dt) override { mover->move(velocity, jump_speed, dt); }
  vec3 feet() const override { return mover->feet(); }
  bool on_ground() const override { return mover->on_ground(); }
  vec3 reachable(const vec3& velocity, float lookahead_s) const override { return mover->reachable(velocity, lookahead_s); }
};

Result<std::unique_ptr<character::Mover>> make_level_mover(const std::vector<LevelBox>& boxes) {
  auto m = std::make_unique<LevelMover>();
  ANIMA_TRY(physics_bullet::World world, physics_bullet::World::create());
  m->world = std::make_unique<physics_bullet::World>(std::move(world));
  ANIMA_TRY(const physics_bullet::BodyId floor, m->world->add_plane(physics::Plane{}));
  (void)floor;
  for (const LevelBox& b : boxes) {
    ANIMA_TRY(const physics_bullet::BodyId id, m->world->add_box(b.box, 0.0f));
    (void)id;
  }
  ANIMA_TRY(physics_bullet::CharacterCapsule capsule, physics_bullet::CharacterCapsule::create(*m->world, vec3(0.0f)));
  m->capsule.emplace(std::move(capsule));
  m->mover.emplace(*m->capsule);
  return std::unique_ptr<character::Mover>(std::move(m));
}

// ---- overlays ----

// The capsule as rings at its caps' centres and its middle, joined by four lines.
void add_capsule(render::LineList& lines, const vec3& feet, const physics_bullet::CapsuleSettings& s, const vec4& color) {
  const float lo = s.radius, hi = s.height - s.radius;
  constexpr int kSegments = 24;
  for (float y : {lo, 0.5f * s.height, hi})
    for (int i = 0; i < kSegments; ++i) {
      const float a0 = 2.0f * kPi * static_cast<float>(i) / kSegments, a1 = 2.0f * kPi * static_cast<float>(i + 1) / kSegments;
      lines.add(feet + vec3(s.radius * std::cos(a0), y, s.radius * std::sin(a0)),
                feet + vec3(s.radius * std::cos(a1), y, s.radius * std::sin(a1)), color);
    }
  for (int i = 0; i < 4; ++i) {
    const float a = 0.5f * kPi * static_cast<float>(i);
    const vec3 r(s.radius * std::cos(a), 0.0f, s.radius * std::sin(a));
    lines.add(feet + r + vec3(0.0f, lo, 0.0f), feet + r + vec3(0.0f, hi, 0.0f), color);
  }
}

// The stick on the ground at the feet: an arrow of 1 m at full push, in the world's directions
// (the stick's x is the character's right at view yaw 0, i.e. -x).
void add_stick(render::LineList& lines, const vec3& feet, const vec2& stick, const vec4& color) {
  const vec3 d(-stick.x, 0.0f, stick.y);
  const float len = glm::length(d);
  if (len < 1e-3f) return;
  const vec3 base = feet + vec3(0.0f, 0.02f, 0.0f), tip = base + d;
  const vec3 f = d / len, side(f.z, 0.0f, -f.x);
  lines.add(base, tip, color);
  lines.add(tip, tip - 0.12f * f + 0.07f * side, color);
  lines.add(tip, tip - 0.12f * f - 0.07f * side, color);
}

struct FilmFrame {
  std::size_t first_matrix = 0;
  vec3 feet{0.0f};
  vec2 stick{0.0f};
};

}  // namespace

Result<CharacterDemoOutputs> render_character_demo(const Asset& asset, const CharacterDemoSettings& settings) {
  const character::Course course = settings.course ? *settings.course : character::default_course();
  ANIMA_CHECK(character::validate(course));
  if (!(settings.fps >= 1 && settings.fps <= kSimHz && kSimHz % settings.fps == 0))
    return make_error("the film's fps must divide 60 (60, 30, 20, 15, ...), got " + std::to_string(settings.fps));
  ANIMA_CHECK(check_demo_settings(settings.width, settings.height, std::max(course.duration_s(), 0.5f), settings.fps,
                                  settings.sheet_frames));
  ANIMA_CHECK(asset.validate());
  // The character type: the procedural one, or the one given.
  std::unique_ptr<character::ProceduralCharacter> procedural_type;
  const character::CharacterSetup* type_setup = settings.character;
  std::array<int, 4> feet = settings.feet;
  if (!type_setup) {
    ANIMA_TRY(procedural_type, character::ProceduralCharacter::create());
    type_setup = &procedural_type->setup();
    feet = procedural_type->foot_points();
  }
  if (!type_setup->graph) return make_error("the character has no graph");
  const Skeleton& skeleton = type_setup->graph->skeleton();
  if (asset.skeleton.joint_count() != skeleton.joint_count())
    return make_error("the demo character's mesh is not its skeleton's (" + std::to_string(asset.skeleton.joint_count()) +
                          " joints, not " + std::to_string(skeleton.joint_count()) + ")",
                      {}, asset.source);
  for (int f : feet)
    if (f < 0 || f >= static_cast<int>(skeleton.joint_count()))
      return make_error("the character needs its legs named (ankle and toe of each foot) for the demo's foot metrics");

  std::error_code ec;
  std::filesystem::create_directories(settings.out_dir, ec);
  if (ec) return make_error("cannot create the output folder: " + ec.message(), {}, settings.out_dir.string());
  CharacterDemoOutputs outputs;
  outputs.sheet = settings.out_dir / "demo_character.png";
  if (settings.video) outputs.video = settings.out_dir / "demo_character.mp4";
  CharacterDemoStats& stats = outputs.stats;
  stats.course_s = course.duration_s();

  // The level: Bullet bodies for the capsule, triangles for the feet and the picture.
  const std::vector<LevelBox> boxes = level_boxes();
  LevelMesh mesh;
  for (const LevelBox& b : boxes) add_box_faces(b, mesh);
  std::vector<vec3> ground_positions = mesh.positions;
  std::vector<std::uint32_t> ground_indices = mesh.indices;
  const auto floor_base = static_cast<std::uint32_t>(ground_positions.size());
  for (const vec3& p : {vec3(-30.0f, 0.0f, -30.0f), vec3(30.0f, 0.0f, -30.0f), vec3(30.0f, 0.0f, 50.0f), vec3(-30.0f, 0.0f, 50.0f)})
    ground_positions.push_back(p);
  ground_indices.insert(ground_indices.end(), {floor_base, floor_base + 1, floor_base + 2, floor_base, floor_base + 2, floor_base + 3});
  ANIMA_TRY(const ik::TriangleGround ground, ik::TriangleGround::create(ground_positions, ground_indices, 0.5f));

  // The character: the procedural type's setup on this ground, capsules in the level.
  character::CharacterSetup setup = *type_setup;
  setup.ground = &ground;
  character::CourseSetup run;
  run.character = &setup;
  run.ground = &ground;
  run.make_mover = [&boxes] { return make_level_mover(boxes); };
  run.fps = static_cast<float>(kSimHz);
  for (int i = 0; i < 4; ++i) run.feet[i] = feet[static_cast<std::size_t>(i)];
  const physics_bullet::CapsuleSettings capsule;

  // Pass 1: the course at 60 Hz; every (60 / fps)-th frame kept for the film.
  const int every = kSimHz / settings.fps;
  const std::size_t joints = skeleton.joint_count();
  std::vector<mat4> matrices;
  std::vector<FilmFrame> film;
  std::vector<render::Bounds> bounds;
  vec3 last_feet(0.0f);
  float takeoff_y = 0.0f;
  stats.wall_gap_m = 1e9f;
  ANIMA_TRY(stats.metrics, character::run_course(run, course, [&](int k, float t, const character::Character& c) {
              const vec3 feet = c.position();
              if (k > 0) stats.distance_m += std::hypot(feet.x - last_feet.x, feet.z - last_feet.z);
              last_feet = feet;
              if (c.on_ground()) {
                stats.highest_ground_m = std::max(stats.highest_ground_m, feet.y);
                takeoff_y = feet.y;
              } else {
                stats.jump_height_m = std::max(stats.jump_height_m, feet.y - takeoff_y);
              }
              if (std::abs(feet.x) < kWallHalfWidth) stats.wall_gap_m = std::min(stats.wall_gap_m, kWallFace - (feet.z + capsule.radius));
              if (k % every != 0) return ok();
              film.push_back({matrices.size(), feet, course.input_at(t).stick});
              matrices.insert(matrices.end(), c.model().begin(), c.model().end());
              render::Bounds b;
              for (const mat4& m : c.model()) {
                b.extend(vec3(m[3]) - vec3(0.12f));
                b.extend(vec3(m[3]) + vec3(0.12f));
              }
              b.extend(feet - vec3(0.4f, 0.02f, 0.4f));
              b.extend(feet + vec3(0.4f, 0.0f, 0.4f));
              bounds.push_back(b);
              return ok();
            }));
  stats.film_frames = static_cast<int>(film.size());
  const float aspect = static_cast<float>(settings.width) / static_cast<float>(settings.height);
  render::FramingOptions framing;
  framing.yaw_deg = 110.0f;  // from the character's left, a little behind the way out: the wall never hides it
  framing.pitch_deg = 16.0f;
  framing.margin = 1.1f;
  const std::vector<render::Camera> cameras = render::follow_cameras(bounds, aspect, settings.fps, framing);
  if (cameras.size() != film.size()) return make_error("the character demo has no frame to film");

  // Pass 2: the level (a static mesh; the grid is the floor), the character, the overlays.
  ANIMA_TRY(auto context, render::HeadlessContext::create());
  render::RenderOptions options;
  options.width = settings.width;
  options.height = settings.height;
  ANIMA_TRY(auto renderer, render::SceneRenderer::create(*context, asset, options));
  ANIMA_CHECK(renderer->set_static_mesh(mesh.positions, mesh.normals, mesh.colors, mesh.indices));
  ANIMA_TRY(auto lines, render::DebugDraw::create(*context));
  render::LineList overlay;
  Status overlay_status = ok();  // the overlay cannot return an error: kept for after the frame
  renderer->set_overlay([&](const render::Camera&, const mat4& view_projection) {
    if (Status s = lines->draw(overlay, view_projection, render::LineStyle{false, 2.0f}); !s) overlay_status = s;
  });
  ANIMA_TRY(DemoFrameSink sink, DemoFrameSink::open(outputs.video, settings.width, settings.height, settings.fps, stats.film_frames,
                                                   settings.sheet_frames, settings.progress ? "demo character: rendering frames" : nullptr));
  Image frame;
  const vec4 capsule_color(0.2f, 0.85f, 1.0f, 0.5f), stick_color(1.0f, 0.75f, 0.1f, 1.0f);
  for (std::size_t f = 0; f < film.size(); ++f) {
    overlay.clear();
    add_capsule(overlay, film[f].feet, capsule, capsule_color);
    add_stick(overlay, film[f].feet, film[f].stick, stick_color);
    ANIMA_CHECK(renderer->set_pose(std::span<const mat4>(matrices.data() + film[f].first_matrix, joints)));
    ANIMA_CHECK(renderer->render(cameras[f], frame));
    ANIMA_CHECK(overlay_status);
    ANIMA_CHECK(sink.add(frame));
  }
  ANIMA_CHECK(sink.finish(outputs.sheet));
  return outputs;
}

}  // namespace anima::demos
