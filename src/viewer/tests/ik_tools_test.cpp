// The viewer's IK tools without a window: requests on the procedural humanoid (defaults, solves,
// disabled and refused requests) and the gizmos' camera math (drag in the view plane, along the
// view ray, picking, lines), checked against the camera's own geometry.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <vector>

#include "anima/procedural/humanoid.h"
#include "anima/viewer/ik_tools.h"

namespace anima {
namespace {

using viewer::AimAxis;
using viewer::GizmoHandle;
using viewer::GizmoPart;
using viewer::IkKind;
using viewer::IkRequest;
using viewer::ViewRect;

const Skeleton& humanoid() {
  static const Skeleton s = procedural::make_humanoid_skeleton({.height_m = 1.8f});
  return s;
}

int joint(const char* name) {
  const int j = humanoid().find(name);
  EXPECT_GE(j, 0) << name;
  return j;
}

// The humanoid's rest pose, as the viewer holds it: locals and their model transforms.
struct ViewerPose {
  std::vector<Transform> local;
  std::vector<mat4> model;
  ViewerPose() : local(humanoid().rest_pose().begin(), humanoid().rest_pose().end()), model(local.size()) {
    EXPECT_TRUE(skeleton::local_to_model(humanoid(), local, model).has_value());
  }
  ik::Pose view() { return ik::Pose{&humanoid(), local, model, mat4(1.0f)}; }
  vec3 pos(int j) const { return vec3(model[std::size_t(j)][3]); }
  bool same_as(const ViewerPose& o) const {
    return std::memcmp(local.data(), o.local.data(), local.size() * sizeof(Transform)) == 0 &&
           std::memcmp(model.data(), o.model.data(), model.size() * sizeof(mat4)) == 0;
  }
  float largest_move(const ViewerPose& o) const {
    float d = 0.0f;
    for (std::size_t j = 0; j < model.size(); ++j) d = std::max(d, glm::length(pos(int(j)) - o.pos(int(j))));
    return d;
  }
  // Largest difference from what local_to_model gives for the locals (the solvers keep them equal).
  float model_drift() const {
    std::vector<mat4> m(model.size());
    EXPECT_TRUE(skeleton::local_to_model(humanoid(), local, m).has_value());
    float worst = 0.0f;
    for (std::size_t j = 0; j < m.size(); ++j)
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) worst = std::max(worst, std::abs(m[j][c][r] - model[j][c][r]));
    return worst;
  }
};

IkRequest two_bone_on_left_leg(const ViewerPose& p, float offset) {
  auto r = viewer::make_two_bone_request(humanoid(), p.model, joint("upper_leg_l"), joint("lower_leg_l"),
                                         joint("foot_l"), offset);
  EXPECT_TRUE(r.has_value()) << r.error().message();
  return r.has_value() ? *r : IkRequest{};
}

TEST(ViewerIkTools, DefaultLimbIsTheSelectionOrALegFoundByName) {
  const Skeleton& sk = humanoid();
  auto leg = viewer::default_limb(sk, -1);
  ASSERT_TRUE(leg.has_value()) << leg.error().message();
  EXPECT_EQ(sk.name(std::size_t((*leg)[0])), "upper_leg_l");
  EXPECT_EQ(sk.name(std::size_t((*leg)[1])), "lower_leg_l");
  EXPECT_EQ(sk.name(std::size_t((*leg)[2])), "foot_l");
  auto arm = viewer::default_limb(sk, joint("hand_r"));
  ASSERT_TRUE(arm.has_value());
  EXPECT_EQ((*arm)[0], joint("upper_arm_r"));
  EXPECT_EQ((*arm)[1], joint("lower_arm_r"));
  EXPECT_EQ((*arm)[2], joint("hand_r"));
  // A "foot_end" leaf under the foot loses to the foot under the calf; Mixamo's names match too.
  auto mixamo = Skeleton::create({"Hips", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftFoot_End"}, {-1, 0, 1, 2, 3},
                                 std::vector<Transform>(5));
  ASSERT_TRUE(mixamo.has_value()) << mixamo.error().message();
  auto m = viewer::default_limb(*mixamo, -1);
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ((*m)[0], 1);
  EXPECT_EQ((*m)[1], 2);
  EXPECT_EQ((*m)[2], 3);
  // No foot and no selection: an Error that says what to do.
  auto chain = Skeleton::create({"a", "b", "c"}, {-1, 0, 1}, std::vector<Transform>(3));
  ASSERT_TRUE(chain.has_value());
  auto none = viewer::default_limb(*chain, -1);
  ASSERT_FALSE(none.has_value());
  EXPECT_NE(none.error().message().find("no joint is named like a foot"), std::string::npos) << none.error().message();
}

TEST(ViewerIkTools, TwoBoneRequestPutsTheFootOnTheTarget) {
  ViewerPose p;
  const ViewerPose rest;
  IkRequest r = two_bone_on_left_leg(p, 0.05f);
  const vec3 hip = p.pos(joint("upper_leg_l")), knee = p.pos(joint("lower_leg_l")), foot = p.pos(joint("foot_l"));
  const float limb = glm::length(knee - hip) + glm::length(foot - knee);
  // Defaults: the target 5 cm above the foot, the pole half a limb in front of the (straight) knee.
  EXPECT_LT(glm::length(r.target - (foot + vec3(0.0f, 0.05f, 0.0f))), 1e-6f);
  EXPECT_LT(glm::length(r.pole - (knee + vec3(0.0f, 0.0f, 0.5f * limb))), 1e-6f);
  r.target = foot + vec3(0.05f, 0.25f, 0.15f);
  IkRequest requests[] = {r};
  ik::Pose pose = p.view();
  viewer::apply_ik_requests(requests, pose);
  const IkRequest& out = requests[0];
  ASSERT_TRUE(out.error.empty()) << out.error;
  EXPECT_TRUE(out.stats.ran);
  EXPECT_TRUE(out.stats.reached);
  const float miss = glm::length(p.pos(joint("foot_l")) - r.target);
  std::printf("[ ik tools ] two-bone: foot %.2e from the target (solver says %.2e), model drift %.2e\n", double(miss),
              double(out.stats.distance), double(p.model_drift()));
  EXPECT_LT(miss, 1e-5f);
  EXPECT_NEAR(out.stats.distance, miss, 1e-6f);
  EXPECT_LT(p.model_drift(), 1e-5f);
  // The hip stays, the knee bends forward (toward the pole), the other leg and the head stay.
  EXPECT_LT(glm::length(p.pos(joint("upper_leg_l")) - hip), 1e-6f);
  EXPECT_GT(p.pos(joint("lower_leg_l")).z - knee.z, 0.05f);
  EXPECT_EQ(p.pos(joint("foot_r")), rest.pos(joint("foot_r")));
  EXPECT_EQ(p.pos(joint("head")), rest.pos(joint("head")));
}

TEST(ViewerIkTools, NewRequestsDoNotJump) {
  // Targets at the effector (look-at: along the aim axis): the pose stays where it was.
  const ViewerPose rest;
  std::vector<IkRequest> made;
  {
    ViewerPose p;
    made.push_back(two_bone_on_left_leg(p, 0.0f));
    auto aim = viewer::make_aim_request(humanoid(), p.model, joint("head"), 2, AimAxis::kPosZ, 0.5f);
    ASSERT_TRUE(aim.has_value()) << aim.error().message();
    made.push_back(*aim);
    for (IkKind k : {IkKind::kCcd, IkKind::kFabrik}) {
      auto c = viewer::make_chain_request(k, humanoid(), p.model, joint("upper_arm_r"), joint("hand_r"), 0.0f);
      ASSERT_TRUE(c.has_value()) << c.error().message();
      made.push_back(*c);
    }
  }
  for (IkRequest& r : made) {
    ViewerPose p;
    ik::Pose pose = p.view();
    viewer::apply_ik_requests(std::span<IkRequest>(&r, 1), pose);
    ASSERT_TRUE(r.error.empty()) << r.error;
    EXPECT_TRUE(r.stats.ran);
    EXPECT_TRUE(r.stats.reached) << viewer::to_string(r.kind);
    EXPECT_LT(p.largest_move(rest), 1e-5f) << viewer::to_string(r.kind);
  }
  // With the viewer's small offset (3% of the figure's 1.8 m, up) the foot moves by just that.
  ViewerPose p;
  IkRequest r = two_bone_on_left_leg(p, 0.054f);
  ik::Pose pose = p.view();
  viewer::apply_ik_requests(std::span<IkRequest>(&r, 1), pose);
  const vec3 moved = p.pos(joint("foot_l")) - rest.pos(joint("foot_l"));
  EXPECT_NEAR(moved.y, 0.054f, 1e-5f);
  EXPECT_LT(std::abs(moved.x) + std::abs(moved.z), 1e-5f);
}

TEST(ViewerIkTools, DisabledOrWeightlessRequestsChangeNothing) {
  const ViewerPose rest;
  ViewerPose p;
  IkRequest r = two_bone_on_left_leg(p, 0.0f);
  r.target += vec3(0.2f, 0.4f, 0.3f);
  r.enabled = false;
  ik::Pose pose = p.view();
  viewer::apply_ik_requests(std::span<IkRequest>(&r, 1), pose);
  EXPECT_FALSE(r.stats.ran);
  EXPECT_TRUE(p.same_as(rest));  // bit for bit
  r.enabled = true;
  r.weight = 0.0f;
  viewer::apply_ik_requests(std::span<IkRequest>(&r, 1), pose);
  EXPECT_FALSE(r.stats.ran);
  EXPECT_TRUE(p.same_as(rest));
  // The same request on: the foot goes to the target (so the two checks above could fail).
  r.weight = 1.0f;
  viewer::apply_ik_requests(std::span<IkRequest>(&r, 1), pose);
  EXPECT_TRUE(r.stats.ran);
  EXPECT_GT(p.largest_move(rest), 0.4f);
  EXPECT_LT(glm::length(p.pos(joint("foot_l")) - r.target), 1e-5f);
}

TEST(ViewerIkTools, RefusedRequestKeepsTheSolversErrorAndTheOthersRun) {
  const ViewerPose rest;
  ViewerPose p;
  // hand -> lower leg -> foot is not a chain.
  auto bad = viewer::make_two_bone_request(humanoid(), p.model, joint("hand_l"), joint("lower_leg_l"), joint("foot_l"), 0.05f);
  ASSERT_TRUE(bad.has_value());
  IkRequest requests[] = {*bad, two_bone_on_left_leg(p, 0.05f)};
  ik::Pose pose = p.view();
  viewer::apply_ik_requests(requests, pose);
  EXPECT_NE(requests[0].error.find("is not a chain"), std::string::npos) << requests[0].error;
  EXPECT_NE(requests[0].error.find("hand_l"), std::string::npos) << requests[0].error;
  EXPECT_FALSE(requests[0].stats.ran);
  EXPECT_TRUE(requests[1].stats.ran);
  EXPECT_LT(glm::length(p.pos(joint("foot_l")) - requests[1].target), 1e-5f);
  EXPECT_EQ(p.pos(joint("hand_l")), rest.pos(joint("hand_l")));  // the refused one touched nothing
  // Skipped while its error stands (the panel clears it on an edit); the good one goes on.
  viewer::apply_ik_requests(requests, pose);
  EXPECT_FALSE(requests[0].stats.ran);
  EXPECT_TRUE(requests[1].stats.ran);
  // Bad input to the builders is an Error naming the joints, never a crash.
  auto out_of_range = viewer::make_two_bone_request(humanoid(), p.model, 0, 1, 999, 0.05f);
  ASSERT_FALSE(out_of_range.has_value());
  EXPECT_NE(out_of_range.error().message().find("999"), std::string::npos);
  IkRequest chain;
  auto st = viewer::set_chain(chain, humanoid(), joint("upper_arm_l"), joint("foot_l"));
  ASSERT_FALSE(st.has_value());
  EXPECT_NE(st.error().message().find("'upper_arm_l' is not an ancestor of 'foot_l'"), std::string::npos)
      << st.error().message();
}

TEST(ViewerIkTools, LookAtTurnsTheHeadAndReportsTheClamp) {
  EXPECT_EQ(viewer::default_aim_joint(humanoid(), -1), joint("head"));  // not head_end, listed after it
  EXPECT_EQ(viewer::default_aim_joint(humanoid(), joint("neck")), joint("neck"));
  ViewerPose p;
  auto made = viewer::make_aim_request(humanoid(), p.model, joint("head"), 2, AimAxis::kPosZ, 0.5f);
  ASSERT_TRUE(made.has_value()) << made.error().message();
  IkRequest r = *made;
  ASSERT_EQ(r.joint_count, 3u);
  EXPECT_EQ(r.joints[0], joint("chest"));
  EXPECT_EQ(r.joints[1], joint("neck"));
  EXPECT_EQ(r.joints[2], joint("head"));
  const vec3 head = p.pos(joint("head"));
  EXPECT_LT(glm::length(r.target - (head + vec3(0.0f, 0.0f, 0.5f))), 1e-6f);  // rest rotations are identity
  r.target = head + vec3(0.4f, 0.1f, 0.3f);
  ik::Pose pose = p.view();
  viewer::apply_ik_requests(std::span<IkRequest>(&r, 1), pose);
  ASSERT_TRUE(r.error.empty()) << r.error;
  const mat4& m = p.model[std::size_t(joint("head"))];
  const vec3 aim = glm::normalize(vec3(m[2])), want = glm::normalize(r.target - vec3(m[3]));
  const float miss = std::atan2(glm::length(glm::cross(aim, want)), glm::dot(aim, want));
  EXPECT_LT(miss, 1e-3f);
  EXPECT_TRUE(r.stats.reached);
  EXPECT_FALSE(r.stats.clamped);
  // 10 degree limits, the target straight to the left (+X): the yaw stops at +10 degrees.
  ViewerPose q;
  r.target = q.pos(joint("head")) + vec3(1.0f, 0.0f, 0.0f);
  r.aim_limit_deg = 10.0f;
  pose = q.view();
  viewer::apply_ik_requests(std::span<IkRequest>(&r, 1), pose);
  EXPECT_TRUE(r.stats.clamped);
  EXPECT_FALSE(r.stats.reached);
  EXPECT_NEAR(r.stats.yaw, glm::radians(10.0f), 1e-4f);
  const vec3 turned = glm::normalize(vec3(q.model[std::size_t(joint("head"))][2]));
  EXPECT_NEAR(std::atan2(turned.x, turned.z), glm::radians(10.0f), 1e-3f);
}

TEST(ViewerIkTools, CcdAndFabrikReachTheTarget) {
  for (IkKind k : {IkKind::kCcd, IkKind::kFabrik}) {
    ViewerPose p;
    auto made = viewer::make_chain_request(k, humanoid(), p.model, joint("upper_leg_l"), joint("foot_l"), 0.05f);
    ASSERT_TRUE(made.has_value()) << made.error().message();
    IkRequest r = *made;
    ASSERT_EQ(r.joint_count, 3u);
    EXPECT_LT(glm::length(r.target - (p.pos(joint("foot_l")) + vec3(0.0f, 0.05f, 0.05f) / std::sqrt(2.0f))), 1e-6f);
    r.target = p.pos(joint("foot_l")) + vec3(0.0f, 0.2f, 0.15f);
    ik::Pose pose = p.view();
    viewer::apply_ik_requests(std::span<IkRequest>(&r, 1), pose);
    ASSERT_TRUE(r.error.empty()) << r.error;
    const float miss = glm::length(p.pos(joint("foot_l")) - r.target);
    std::printf("[ ik tools ] %s: %d iterations, foot %.2e from the target\n", viewer::to_string(k), r.stats.iterations,
                double(miss));
    EXPECT_TRUE(r.stats.reached);
    EXPECT_LE(miss, r.tolerance);
    EXPECT_GE(r.stats.iterations, 1);
    EXPECT_LE(r.stats.iterations, r.max_iterations);
    EXPECT_LT(p.model_drift(), 1e-5f);
  }
}

TEST(ViewerIkTools, RequestsRunInOrderEachOnWhatTheOnesBeforeLeft) {
  const ViewerPose rest;
  ViewerPose p;
  const vec3 foot = p.pos(joint("foot_l"));
  std::vector<IkRequest> requests(2, two_bone_on_left_leg(p, 0.0f));
  requests[0].target = foot + vec3(0.0f, 0.3f, 0.1f);
  requests[1].target = foot + vec3(0.05f, 0.2f, 0.2f);
  auto ccd = viewer::make_chain_request(IkKind::kCcd, humanoid(), p.model, joint("upper_leg_r"), joint("foot_r"), 0.1f);
  auto aim = viewer::make_aim_request(humanoid(), p.model, joint("head"), 2, AimAxis::kPosZ, 0.5f);
  ASSERT_TRUE(ccd.has_value() && aim.has_value());
  requests.push_back(*ccd);
  requests.push_back(*aim);
  requests.back().target += vec3(0.2f, -0.1f, 0.0f);
  ik::Pose pose = p.view();
  viewer::apply_ik_requests(requests, pose);
  for (const IkRequest& r : requests) {
    EXPECT_TRUE(r.stats.ran && r.stats.reached && r.error.empty()) << viewer::to_string(r.kind) << ": " << r.error;
  }
  // Both two-bone requests reached their target in turn; the pose shows the second's.
  EXPECT_LT(glm::length(p.pos(joint("foot_l")) - requests[1].target), 1e-5f);
  EXPECT_GT(glm::length(p.pos(joint("foot_l")) - requests[0].target), 0.1f);
  EXPECT_LE(glm::length(p.pos(joint("foot_r")) - requests[2].target), requests[2].tolerance);
  // What the viewer pays a frame for these four: fresh locals, local_to_model, the solves.
  constexpr int kFrames = 2000;
  const auto t0 = std::chrono::steady_clock::now();
  for (int f = 0; f < kFrames; ++f) {
    std::copy(rest.local.begin(), rest.local.end(), p.local.begin());
    ASSERT_TRUE(skeleton::local_to_model(humanoid(), p.local, p.model).has_value());
    viewer::apply_ik_requests(requests, pose);
  }
  const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / kFrames;
  std::printf("[ ik tools ] two-bone x2 + CCD + look-at on the humanoid: %.1f us a frame (CCD %d iterations)\n", us,
              requests[2].stats.iterations);
  EXPECT_LT(glm::length(p.pos(joint("foot_l")) - requests[1].target), 1e-5f);  // the same answer every frame
}

// ---- gizmo camera math ----

// A camera like the viewer's orbit: the 3D view right of a 356 px panel in a 1280 x 720 window.
struct ViewSetup {
  render::Camera camera;
  ViewRect view{356.0f, 0.0f, 924.0f, 720.0f};
  ViewSetup() {
    camera.eye = vec3(1.2f, 1.9f, 3.5f);
    camera.target = vec3(0.1f, 1.0f, 0.0f);
    camera.fov_y_deg = 35.0f;
    camera.near_m = 0.04f;
    camera.far_m = 60.0f;
  }
  vec3 forward() const { return glm::normalize(camera.target - camera.eye); }
  vec3 right() const { return glm::normalize(glm::cross(forward(), camera.up)); }
  vec3 up() const { return glm::cross(right(), forward()); }
  float depth(const vec3& p) const { return glm::dot(p - camera.eye, forward()); }
  // What a pixel spans at depth d: the view's height covers 2 d tan(fov / 2).
  float per_pixel(float d) const { return 2.0f * d * std::tan(glm::radians(camera.fov_y_deg) / 2.0f) / view.height; }
};

TEST(ViewerIkTools, DraggingMovesTheGizmoInTheCameraFacingPlane) {
  const ViewSetup s;
  const vec3 p(0.25f, 1.15f, -0.2f);
  EXPECT_NEAR(viewer::units_per_pixel(s.camera, s.view, p), s.per_pixel(s.depth(p)), 1e-8f);
  for (const vec2 delta : {vec2(37.5f, -21.25f), vec2(-400.0f, 260.0f), vec2(0.5f, 0.0f)}) {
    const vec3 q = viewer::drag_in_view_plane(s.camera, s.view, p, delta);
    // Camera math: x pixels along the camera's right, y pixels down its up, at the point's depth.
    const float k = s.per_pixel(s.depth(p));
    const vec3 expected = p + (delta.x * s.right() - delta.y * s.up()) * k;
    EXPECT_LT(glm::length(q - expected), 1e-4f) << delta.x << ", " << delta.y;
    EXPECT_NEAR(s.depth(q), s.depth(p), 1e-5f);
    // And it lands under the mouse.
    const auto before = viewer::project_to_pixel(s.camera, s.view, p), after = viewer::project_to_pixel(s.camera, s.view, q);
    ASSERT_TRUE(before && after);
    EXPECT_LT(glm::length(*after - (*before + delta)), 1e-3f);
  }
  std::printf("[ ik tools ] 37.5 x -21.25 px at depth %.3f: moved %.6f units (camera math %.6f)\n", double(s.depth(p)),
              double(glm::length(viewer::drag_in_view_plane(s.camera, s.view, p, vec2(37.5f, -21.25f)) - p)),
              double(glm::length(vec2(37.5f, -21.25f)) * s.per_pixel(s.depth(p))));
  // The gizmo's projected centre sits where the camera math says: the view's centre for the target.
  const auto centre = viewer::project_to_pixel(s.camera, s.view, s.camera.target);
  ASSERT_TRUE(centre);
  EXPECT_LT(glm::length(*centre - vec2(356.0f + 462.0f, 360.0f)), 1e-3f);
  // Behind the eye: left where it is (no NaN).
  const vec3 behind = s.camera.eye - s.forward();
  EXPECT_EQ(viewer::drag_in_view_plane(s.camera, s.view, behind, vec2(10.0f, 10.0f)), behind);
  EXPECT_FALSE(viewer::project_to_pixel(s.camera, s.view, behind).has_value());
}

TEST(ViewerIkTools, ShiftDragMovesAlongTheViewRay) {
  const ViewSetup s;
  const vec3 p(0.25f, 1.15f, -0.2f);
  const float k = s.per_pixel(s.depth(p));
  const vec3 q = viewer::drag_along_view(s.camera, s.view, p, -50.0f);  // mouse up: away
  EXPECT_NEAR(glm::length(q - p), 50.0f * k, 1e-5f);
  EXPECT_NEAR(glm::length(q - s.camera.eye) - glm::length(p - s.camera.eye), 50.0f * k, 1e-5f);
  const auto before = viewer::project_to_pixel(s.camera, s.view, p), after = viewer::project_to_pixel(s.camera, s.view, q);
  ASSERT_TRUE(before && after);
  EXPECT_LT(glm::length(*after - *before), 1e-3f);
  // Far toward the eye: it stops at twice the near plane.
  const vec3 close = viewer::drag_along_view(s.camera, s.view, p, 1e5f);
  EXPECT_NEAR(s.depth(close), 2.0f * s.camera.near_m, 1e-5f);
}

TEST(ViewerIkTools, PickingTakesTheNearestGizmoWithinTenPixels) {
  const ViewSetup s;
  ViewerPose p;
  IkRequest a = two_bone_on_left_leg(p, 0.05f);
  IkRequest b = a;
  b.target += vec3(0.3f, 0.0f, 0.0f);
  const IkRequest requests[] = {a, b};
  const vec2 at = *viewer::project_to_pixel(s.camera, s.view, b.target);
  EXPECT_EQ(viewer::pick_gizmo(requests, s.camera, s.view, at + vec2(6.0f, -5.0f), 10.0f),
            (GizmoHandle{1, GizmoPart::kTarget}));
  EXPECT_FALSE(viewer::pick_gizmo(requests, s.camera, s.view, at + vec2(10.5f, 0.0f), 10.0f).valid());
  const vec2 pole = *viewer::project_to_pixel(s.camera, s.view, a.pole);
  EXPECT_EQ(viewer::pick_gizmo(requests, s.camera, s.view, pole + vec2(0.0f, 3.0f), 10.0f),
            (GizmoHandle{0, GizmoPart::kPole}));  // (b's pole is the same point: the first wins)
  // A grabbed handle names the point the drag moves.
  std::vector<IkRequest> list(std::begin(requests), std::end(requests));
  viewer::gizmo_point(list, {1, GizmoPart::kPole}) = vec3(9.0f);
  EXPECT_EQ(list[1].pole, vec3(9.0f));
  EXPECT_EQ(list[1].target, b.target);
}

TEST(ViewerIkTools, GizmoLinesAreSizedInPixels) {
  const ViewSetup s;
  ViewerPose p;
  IkRequest r = two_bone_on_left_leg(p, 0.05f);
  render::LineList lines;
  viewer::add_gizmo_lines(lines, std::span<const IkRequest>(&r, 1), p.model, s.camera, s.view, {}, 6.0f);
  // Target: 12 box edges, 3 cross lines, the line from the foot; pole: 3 cross lines, the line from the knee.
  ASSERT_EQ(lines.line_count(), 20u);
  const float half = 12.0f * viewer::units_per_pixel(s.camera, s.view, r.target);
  const render::LineVertex* cross_x = &lines.vertices[24];
  EXPECT_LT(glm::length(cross_x[0].position - (r.target - vec3(half, 0.0f, 0.0f))), 1e-6f);
  EXPECT_LT(glm::length(cross_x[1].position - (r.target + vec3(half, 0.0f, 0.0f))), 1e-6f);
  EXPECT_EQ(cross_x[0].color, viewer::gizmo_color::kTarget);
  EXPECT_EQ(lines.vertices[15 * 2].position, p.pos(joint("foot_l")));  // the link starts at the effector
  EXPECT_EQ(lines.vertices[16 * 2].color, viewer::gizmo_color::kPole);
  // The grabbed target is white, a failed request red; joints out of range lose their links only.
  lines.clear();
  r.error = "refused";
  r.joints[1] = r.joints[2] = 999;
  viewer::add_gizmo_lines(lines, std::span<const IkRequest>(&r, 1), p.model, s.camera, s.view,
                          {0, GizmoPart::kTarget}, 6.0f);
  ASSERT_EQ(lines.line_count(), 18u);
  EXPECT_EQ(lines.vertices[0].color, viewer::gizmo_color::kActive);
  EXPECT_EQ(lines.vertices.back().color, viewer::gizmo_color::kFailed);
}

}  // namespace
}  // namespace anima
