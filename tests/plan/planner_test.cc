// The planner on the example scenes, on seeded random rooms and on scenes it must refuse.
#include "imhap/plan/planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "fixture.h"
#include "imhap/core/format.h"
#include "imhap/core/quality.h"
#include "imhap/io/clip_json.h"
#include "imhap/io/plan_json.h"
#include "imhap/io/scene_json.h"
#include "imhap/scene/random_scene.h"
#include "plan/crowded_scene.h"

namespace imhap {
namespace {

Scene LoadExample(const std::string& name) {
  auto scene = LoadSceneFile(std::string(IMHAP_SOURCE_DIR) + "/examples/scenes/" + name);
  EXPECT_TRUE(scene.has_value()) << (scene ? "" : scene.error().message);
  return scene ? *scene : Scene{};
}

Scene FromText(const std::string& text) {
  auto scene = SceneFromJson(text, "test.json", ".");
  EXPECT_TRUE(scene.has_value()) << (scene ? "" : scene.error().message);
  return scene ? *scene : Scene{};
}

const Skeleton& AdultMale() {
  static const Skeleton skeleton = test::PresetSkeleton("adult-male");
  return skeleton;
}

bool Crouched(const std::string& motion) { return motion == "crouch-walk" || motion == "crouch-turn"; }

// what every plan must satisfy: it ends where the scene asks, keeps the margin from every obstacle
// and chair at every frame (checked again here, independently of the planner's own report), the
// feet stay planted and every join is continuous; crouched motions happen only near overhead
// obstacles too low to stand under, and never where standing would fit
void ExpectSound(const Scene& scene, const Skeleton& skeleton, const Plan& plan) {
  const Clip& clip = plan.clip;
  ASSERT_FALSE(clip.frames.empty());
  // the goal
  EXPECT_LT(plan.goal_error, 1e-3);
  const ClipFrame& last = clip.frames.back();
  if (scene.goal.sit_on) {
    EXPECT_EQ(plan.motions.back().motion, "sit-down");
    EXPECT_TRUE(HasContact(last, Site::kLIschialTuberosity));
  } else {
    const Vec3 feet = 0.5 * (last.model.joint_positions[Index(Joint::kLTalocrural)] +
                             last.model.joint_positions[Index(Joint::kRTalocrural)]);
    // the feet end together, around the goal (the ankles are a few cm in front of the ground point)
    EXPECT_LT((Vec2(feet.x(), feet.z()) - scene.goal.position).norm(), 0.15);
    EXPECT_LT((plan.motions.back().end_position - scene.goal.position).norm(), 1e-3);
  }
  // the margin, every frame, every capsule
  const CollisionReport report = CheckClipCollisions(clip, SceneCollisionObjects(scene, clip), scene.margin);
  EXPECT_GE(report.min_distance, scene.margin - 1e-6)
      << report.segment << " to " << report.object << " at frame " << report.frame;
  EXPECT_EQ(report.frames_below_margin, 0);
  // the planner's own report, made part by part, is the check of the whole clip
  EXPECT_EQ(report.min_distance, plan.collisions.min_distance);
  EXPECT_EQ(report.frame, plan.collisions.frame);
  EXPECT_EQ(report.segment, plan.collisions.segment);
  EXPECT_EQ(report.object, plan.collisions.object);
  EXPECT_EQ(report.frames_below_margin, plan.collisions.frames_below_margin);
  // feet planted, nothing under the floor, joints in range, positions consistent
  const QualityReport quality = CheckClip(clip);
  EXPECT_TRUE(quality.passed()) << (quality.failures.empty() ? "" : quality.failures.front());
  // continuity: AppendClip holds the positions at the joins to 1 mm; the velocities too change
  // there no more than between ordinary frames of the motions (every motion starts and ends at
  // rest), and by under 0.02 m/frame (1.2 m/s at 60 fps)
  auto position = [&](std::size_t f, int j) { return clip.frames[f].model.joint_positions[j]; };
  auto change = [&](std::size_t f, int j) {
    return ((position(f + 1, j) - position(f, j)) - (position(f, j) - position(f - 1, j))).norm();
  };
  std::set<std::size_t> joins;
  for (std::size_t i = 1; i < plan.motions.size(); ++i) joins.insert(std::size_t(plan.motions[i].first_frame));
  for (int j = 0; j < kJointCount; ++j) {
    double ordinary = 0.0, at_joins = 0.0;
    for (std::size_t f = 1; f + 1 < clip.frames.size(); ++f) {
      (joins.count(f) ? at_joins : ordinary) = std::max(joins.count(f) ? at_joins : ordinary, change(f, j));
    }
    EXPECT_LE(at_joins, ordinary) << kJointNames[j];
    EXPECT_LT(at_joins, 0.02) << kJointNames[j];
  }
  // the motions tile the clip
  ASSERT_FALSE(plan.motions.empty());
  EXPECT_EQ(plan.motions.front().first_frame, 0);
  EXPECT_EQ(plan.motions.back().last_frame, int(clip.frames.size()) - 1);
  for (std::size_t i = 1; i < plan.motions.size(); ++i) {
    EXPECT_EQ(plan.motions[i].first_frame, plan.motions[i - 1].last_frame);
    EXPECT_LT((plan.motions[i].start_position - plan.motions[i - 1].end_position).norm(), 1e-9);
  }
  // crouching only where it must: every crouched motion passes within a metre of the footprint of an
  // overhead obstacle lower than a standing body needs (the squat's and the rise's reach, about
  // 0.7 m with the arms forward, and the shortest walk left out, 0.3 m)
  const double standing_top = skeleton.stature + scene.margin;
  for (std::size_t i = 0; i < plan.motions.size(); ++i) {
    const PlannedMotion& m = plan.motions[i];
    if (!Crouched(m.motion)) continue;
    double nearest = 1e9;
    for (const Obstacle& o : scene.obstacles) {
      if (o.kind != ObstacleKind::kOverhead || o.underside() >= standing_top + 0.01) continue;
      // the distance from the motion's ground track to the footprint, in the box's own frame
      const Vec2 c(o.box.center.x(), o.box.center.z());
      const Vec2 ax(std::cos(o.box.yaw), -std::sin(o.box.yaw)), az(std::sin(o.box.yaw), std::cos(o.box.yaw));
      for (double t = 0.0; t <= 1.0 + 1e-9; t += 0.02) {
        const Vec2 p = m.start_position + t * (m.end_position - m.start_position) - c;
        const double dx = std::max(0.0, std::abs(p.dot(ax)) - 0.5 * o.box.size.x());
        const double dz = std::max(0.0, std::abs(p.dot(az)) - 0.5 * o.box.size.z());
        nearest = std::min(nearest, std::hypot(dx, dz));
      }
    }
    EXPECT_LT(nearest, 1.0) << m.motion << " " << i << " from " << m.start_position.transpose()
                            << " is nowhere near a low overhead obstacle";
  }
  for (const PlanStretch& s : plan.stretches) {
    if (s.crouched) {
      EXPECT_LT(s.clearance, standing_top);
      EXPECT_GT(s.hip_height, 0.2);
    } else {
      EXPECT_TRUE(std::isinf(s.clearance) || s.clearance >= standing_top) << s.reason;
    }
  }
}

TEST(Planner, OfficeExampleCrouchesUnderTheDuctAndTurnsAtTheWaypoint) {
  const Scene scene = LoadExample("office.json");
  auto plan = PlanScene(scene, AdultMale());
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  ExpectSound(scene, AdultMale(), *plan);
  EXPECT_EQ(plan->motions.front().motion, "stand-up");
  // the path passes through the waypoint [3, 0], under the duct, and ends at the goal
  bool through = false;
  for (std::size_t i = 0; i + 1 < plan->path.size(); ++i) {
    const Vec2 a = plan->path[i], b = plan->path[i + 1], w(3.0, 0.0);
    const double t = std::clamp((w - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    if ((a + t * (b - a) - w).norm() < 1e-6) through = true;
  }
  EXPECT_TRUE(through);
  EXPECT_LT((plan->path.back() - Vec2(6.0, 2.5)).norm(), 1e-9);
  // under the duct (underside 1.30 m, below the 1.80 m a standing body needs) it crouches: a squat,
  // crouch-walks, a rise
  std::vector<std::string> names;
  for (const PlannedMotion& m : plan->motions) names.push_back(m.motion);
  EXPECT_NE(std::find(names.begin(), names.end(), "squat"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "crouch-walk"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "rise"), names.end());
  // the crouch's hip height keeps the body's top under the duct by the margin
  for (const PlanStretch& s : plan->stretches) {
    if (s.crouched) {
      EXPECT_EQ(s.under, "'duct'");
      EXPECT_NEAR(s.clearance, 1.30, 1e-9);
    }
  }
}

TEST(Planner, CorridorCrouchesUnderEachDuctAtItsOwnDepth) {
  const Scene scene = LoadExample("corridor_duct.json");
  auto plan = PlanScene(scene, AdultMale());
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  ExpectSound(scene, AdultMale(), *plan);
  // a straight corridor: no turns, two crouched stretches, the lower duct's crouch deeper
  std::vector<const PlanStretch*> crouched;
  for (const PlanStretch& s : plan->stretches) {
    if (s.crouched) crouched.push_back(&s);
  }
  ASSERT_EQ(crouched.size(), 2u);
  EXPECT_EQ(crouched[0]->under, "'high_duct'");
  EXPECT_EQ(crouched[1]->under, "'low_duct'");
  EXPECT_GT(crouched[0]->hip_height, crouched[1]->hip_height + 0.05);
  for (const PlannedMotion& m : plan->motions) EXPECT_NE(m.motion, "turn");
  // each crouched stretch covers its duct: the duct's footprint grown by the body's half-width
  for (const PlanStretch* s : crouched) {
    const Obstacle* duct = nullptr;
    for (const Obstacle& o : scene.obstacles) {
      if ("'" + o.name + "'" == s->under) duct = &o;
    }
    ASSERT_NE(duct, nullptr);
    const double near_edge = duct->box.center.z() - 0.5 * duct->box.size.z() - plan->half_width;
    const double far_edge = duct->box.center.z() + 0.5 * duct->box.size.z() + plan->half_width;
    EXPECT_LE(s->from.y(), near_edge);
    EXPECT_GE(s->to.y(), far_edge);
    // and not much more: the squat's and the rise's reach (arms forward) plus the margin
    EXPECT_GT(s->from.y(), near_edge - 1.0);
    EXPECT_LT(s->to.y(), far_edge + 1.0);
  }
}

TEST(Planner, AllExampleScenesPlan) {
  for (const char* name : {"office.json", "corridor_duct.json", "around_the_table.json", "waypoints.json"}) {
    SCOPED_TRACE(name);
    const Scene scene = LoadExample(name);
    auto plan = PlanScene(scene, AdultMale());
    ASSERT_TRUE(plan.has_value()) << plan.error().message;
    ExpectSound(scene, AdultMale(), *plan);
  }
}

TEST(Planner, SeatedStartAndChairGoalTurnTheBackToTheSeat) {
  const Scene scene = LoadExample("around_the_table.json");
  auto plan = PlanScene(scene, AdultMale());
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  ASSERT_TRUE(scene.goal.sit_on.has_value());
  const SceneChair* chair = scene.FindChair(*scene.goal.sit_on);
  ASSERT_NE(chair, nullptr);
  EXPECT_EQ(plan->motions.front().motion, "stand-up");
  ASSERT_GE(plan->motions.size(), 3u);
  const PlannedMotion& sit = plan->motions.back();
  EXPECT_EQ(sit.motion, "sit-down");
  // it sits facing the way the chair faces, the sitting bones on the seat
  EXPECT_NEAR(std::remainder(sit.start_heading - chair->facing, 2 * kPi), 0.0, 1e-9);
  const ModelPose& seated = plan->clip.frames.back().model;
  const Vec3 bones = 0.5 * (seated.site_positions[Index(Site::kLIschialTuberosity)] +
                            seated.site_positions[Index(Site::kRIschialTuberosity)]);
  EXPECT_NEAR(bones.y(), chair->seat_height, 1e-3);
  const Vec2 on_seat = Vec2(bones.x(), bones.z()) - chair->position;
  EXPECT_LT(std::abs(on_seat.dot(HeadingDirection(chair->facing))), 0.5 * chair->seat_depth);
  // the stand-up starts on the start chair
  const SceneChair* start = scene.FindChair(*scene.start.seated_on);
  const ModelPose& first = plan->clip.frames.front().model;
  const Vec3 start_bones = 0.5 * (first.site_positions[Index(Site::kLIschialTuberosity)] +
                                  first.site_positions[Index(Site::kRIschialTuberosity)]);
  EXPECT_NEAR(start_bones.y(), start->seat_height, 1e-3);
  EXPECT_LT((Vec2(start_bones.x(), start_bones.z()) - start->position).norm(), 0.5 * start->seat_depth);
}

TEST(Planner, StepsFitTheStretchAndTurnsMatchTheCorners) {
  // an L-shaped route forced by two waypoints; no obstacles
  const Scene scene = FromText(R"({"start": {"position": [0, 0], "heading": 0},
    "goal": {"position": [2.9, 3.3], "heading": 180}, "waypoints": [[0, 3.3]], "obstacles": [], "chairs": []})");
  auto plan = PlanScene(scene, AdultMale());
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  ExpectSound(scene, AdultMale(), *plan);
  ASSERT_EQ(plan->path.size(), 3u);
  std::vector<std::string> names;
  for (const PlannedMotion& m : plan->motions) names.push_back(m.motion);
  EXPECT_EQ(names, (std::vector<std::string>{"walk", "turn", "walk", "turn"}));
  // the walks stop exactly at the corner and at the goal (no overshoot)
  EXPECT_LT((plan->motions[0].end_position - Vec2(0.0, 3.3)).norm(), 1e-9);
  EXPECT_LT((plan->motions[2].end_position - Vec2(2.9, 3.3)).norm(), 1e-9);
  // 3.3 m in 5 steps of 0.66 m (closest to 0.65), 2.9 m in 4 of 0.725 m
  auto parameter = [](const PlannedMotion& m, const std::string& name) {
    for (const RecordedParameter& p : m.parameters) {
      if (p.name == name) return p.value;
    }
    return std::nan("");
  };
  EXPECT_EQ(parameter(plan->motions[0], "steps"), 5.0);
  EXPECT_NEAR(parameter(plan->motions[0], "step_length"), 0.66, 1e-12);
  EXPECT_EQ(parameter(plan->motions[2], "steps"), 4.0);
  EXPECT_NEAR(parameter(plan->motions[2], "step_length"), 0.725, 1e-12);
  // turn right by 90 deg at the corner (heading 0 -> 90 is to +X: left), then to 180 at the goal
  EXPECT_NEAR(parameter(plan->motions[1], "angle"), 90.0, 1e-9);
  EXPECT_NEAR(parameter(plan->motions[3], "angle"), 90.0, 1e-9);
  EXPECT_NEAR(std::remainder(plan->motions.back().end_heading - kPi, 2 * kPi), 0.0, 1e-9);
}

TEST(Planner, RoutesAroundBlockingBoxesWithTheClearance) {
  const Scene scene = FromText(R"({"start": {"position": [0, 0], "heading": 0}, "goal": {"position": [0, 6]},
    "obstacles": [{"name": "crate", "kind": "blocking", "center": [0.1, 0.5, 3], "size": [1.2, 1.0, 0.8], "yaw": 20}],
    "chairs": []})");
  auto plan = PlanScene(scene, AdultMale());
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  ExpectSound(scene, AdultMale(), *plan);
  // the shortest way passes a corner of the crate's footprint grown by the half-width + margin
  EXPECT_GE(plan->path.size(), 3u);  // around a corner (or two) of the grown box
  EXPECT_GT(plan->path_length, 6.0);
  EXPECT_LT(plan->path_length, 7.5);
  EXPECT_NEAR(plan->clearance_radius, plan->half_width + scene.margin, 1e-12);
  EXPECT_GE(plan->collisions.min_distance, scene.margin - 1e-6);
}

TEST(Planner, GoesAroundALowTableWhenThatIsQuicker) {
  // a 1 m wide table in the way, 1.1 m underside: crouching under it is slower than walking around
  const Scene around = FromText(R"({"start": {"position": [0, 0], "heading": 0}, "goal": {"position": [0, 5]},
    "obstacles": [{"name": "table", "kind": "overhead", "center": [0, 1.15, 2.5], "size": [1.0, 0.1, 0.8]}], "chairs": []})");
  auto plan = PlanScene(around, AdultMale());
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  ExpectSound(around, AdultMale(), *plan);
  for (const PlannedMotion& m : plan->motions) EXPECT_FALSE(Crouched(m.motion)) << m.motion;
  EXPECT_NE(plan->route_choice.find("around"), std::string::npos) << plan->route_choice;
  // a duct across a corridor cannot be walked around: under it
  const Scene under = FromText(R"({"start": {"position": [0, 0], "heading": 0}, "goal": {"position": [0, 5]},
    "obstacles": [{"name": "duct", "kind": "overhead", "center": [0, 1.5, 2.5], "size": [1.6, 0.2, 0.5]},
                  {"name": "left", "kind": "blocking", "center": [0.8, 1, 2.5], "size": [0.1, 2, 40]},
                  {"name": "right", "kind": "blocking", "center": [-0.8, 1, 2.5], "size": [0.1, 2, 40]}], "chairs": []})");
  auto crouched = PlanScene(under, AdultMale());
  ASSERT_TRUE(crouched.has_value()) << crouched.error().message;
  ExpectSound(under, AdultMale(), *crouched);
  int crouch_walks = 0;
  for (const PlannedMotion& m : crouched->motions) crouch_walks += m.motion == "crouch-walk";
  EXPECT_EQ(crouch_walks, 1);
}

// seeded random rooms: 20 m x 6 m, walls, blocking boxes and overhead slabs at several heights
TEST(Planner, SeededRandomRooms) {
  int crouched = 0, turns = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    RandomSceneOptions options;
    options.length = seed % 2 == 0 ? 12.0 : 20.0;
    options.blocking = int(8 + seed % 5 * 4);
    options.overhead = int(seed % 4);
    const Scene scene = MakeRandomScene(options, seed);
    auto plan = PlanScene(scene, AdultMale());
    ASSERT_TRUE(plan.has_value()) << plan.error().message;
    ExpectSound(scene, AdultMale(), *plan);
    for (const PlannedMotion& m : plan->motions) {
      crouched += m.motion == "crouch-walk";
      turns += m.motion == "turn" || m.motion == "crouch-turn";
    }
  }
  // the rooms do make it crouch and turn
  EXPECT_GT(crouched, 3);
  EXPECT_GT(turns, 10);
}

TEST(Planner, OtherBodies) {
  for (const char* body : {"adult-female", "child", "tall-adult"}) {
    SCOPED_TRACE(body);
    const Skeleton skeleton = test::PresetSkeleton(body);
    RandomSceneOptions options;
    options.length = 10.0;
    options.blocking = 10;
    options.overhead = 2;
    options.min_underside = skeleton.stature * 0.75;
    options.max_underside = skeleton.stature * 1.1;
    Scene scene = MakeRandomScene(options, 7);
    auto plan = PlanScene(scene, skeleton);
    ASSERT_TRUE(plan.has_value()) << plan.error().message;
    ExpectSound(scene, skeleton, *plan);
  }
}

TEST(Planner, ChairsAloneAreObstaclesToo) {
  // no obstacles, but a chair beside the way, passed closely, and one to sit on
  const Scene scene = FromText(R"({"start": {"position": [0, 0], "heading": 0}, "goal": {"sit_on": "b"},
    "chairs": [{"name": "a", "position": [0.6, 2.5], "facing": 90},
               {"name": "b", "position": [0, 5], "facing": 180}]})");
  auto plan = PlanScene(scene, AdultMale());
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  ExpectSound(scene, AdultMale(), *plan);
  EXPECT_TRUE(std::isfinite(plan->collisions.min_distance));
  EXPECT_GE(plan->collisions.min_distance, scene.margin);
  // the start chair's settings do not leak into the goal chair's sit-down
  const Scene carried = FromText(R"({"start": {"seated_on": "a"}, "goal": {"sit_on": "b"},
    "chairs": [{"name": "a", "position": [0, 0], "facing": 0}, {"name": "b", "position": [0, 4], "facing": 180}],
    "motions": {"stand-up": {"sitting_depth": 0.2}}})");
  auto both = PlanScene(carried, AdultMale());
  ASSERT_TRUE(both.has_value()) << both.error().message;
  ExpectSound(carried, AdultMale(), *both);
  for (const RecordedParameter& p : both->motions.back().parameters) {
    if (p.name == "sitting_depth") {
      EXPECT_EQ(p.value, 0.12);
    }
  }
}

TEST(Planner, LongStretchesAreWalkedInParts) {
  // 150 m straight: more than one walk's 200 steps
  const Scene scene = FromText(R"({"start": {"position": [0, 0], "heading": 0}, "goal": {"position": [0, 150]}})");
  auto plan = PlanScene(scene, AdultMale());
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  ASSERT_GE(plan->motions.size(), 2u);
  for (const PlannedMotion& m : plan->motions) EXPECT_EQ(m.motion, "walk");
  EXPECT_LT((plan->motions.back().end_position - Vec2(0.0, 150.0)).norm(), 1e-9);
  EXPECT_TRUE(CheckClip(plan->clip).passed());
  // and a scene beyond 1 km is refused, naming the field
  EXPECT_EQ(PlanScene(FromText(R"({"start": {"position": [0, 0]}, "goal": {"position": [0, 2500]}})"), AdultMale()).error().message,
            "test.json: goal.position[1]: 2500 m is outside [-1000, 1000] m");
}

TEST(Planner, DeterministicOutput) {
  const Scene scene = LoadExample("office.json");
  auto a = PlanScene(scene, AdultMale());
  auto b = PlanScene(scene, AdultMale());
  ASSERT_TRUE(a.has_value() && b.has_value());
  EXPECT_EQ(ClipToJson(a->clip), ClipToJson(b->clip));
  EXPECT_EQ(PlanToJson(*a, "office.json"), PlanToJson(*b, "office.json"));
}

// --- scenes it must refuse, with the place named -------------------------------------------------

std::string PlanError(const std::string& text, const Skeleton& skeleton = AdultMale()) {
  auto scene = SceneFromJson(text, "bad.json", ".");
  if (!scene) return "parse: " + scene.error().message;
  auto plan = PlanScene(*scene, skeleton);
  return plan ? std::string("(planned)") : plan.error().message;
}

TEST(PlannerErrors, NoFeasibleRoute) {
  // the goal is boxed in
  const std::string message = PlanError(R"({"start": {"position": [0, 0]}, "goal": {"position": [0, 5]}, "obstacles": [
      {"name": "n", "kind": "blocking", "center": [0, 1, 6], "size": [3, 2, 0.2]},
      {"name": "s", "kind": "blocking", "center": [0, 1, 4], "size": [3, 2, 0.2]},
      {"name": "e", "kind": "blocking", "center": [1.4, 1, 5], "size": [0.2, 2, 2.2]},
      {"name": "w", "kind": "blocking", "center": [-1.4, 1, 5], "size": [0.2, 2, 2.2]}], "chairs": []})");
  EXPECT_NE(message.find("bad.json: no route from [0.00, 0.00] to [0.00, 5.00] keeps the body's 0.30 m"), std::string::npos)
      << message;
  // and what boxes it in, found at once by the search backward from the goal
  EXPECT_NE(message.find("[0.00, 5.00] is walled in: no gap the body fits through leads out of the floor around it; looking "
                         "out from it, the way is closed by obstacle 'n' (bad.json: obstacles[0] ('n')), obstacle 'e'"),
            std::string::npos)
      << message;
  for (const char* name : {"'s'", "'w'"}) EXPECT_NE(message.find(name), std::string::npos) << message;
}

// issue 12: ten thousand obstacles plan or are refused (how fast is bench/plan_bench.cc's
// BM_PlanCrowded; before the footprint index, a walled-in goal cost minutes)
TEST(PlannerScale, TenThousandBoxesAroundAWalledInGoalAreRefusedNamingTheWall) {
  test::CrowdedSceneOptions options;
  options.boxes = 10000;
  options.walled_in = true;
  const Scene scene = test::MakeCrowdedScene(options);
  ASSERT_EQ(scene.obstacles.size(), 10000u);
  auto plan = PlanScene(scene, AdultMale());
  ASSERT_FALSE(plan.has_value());
  EXPECT_EQ(plan.error().code, ErrorCode::kInfeasible);
  const std::string& message = plan.error().message;
  const std::string goal = "[" + FormatFixed(scene.goal.position.x(), 2) + ", " + FormatFixed(scene.goal.position.y(), 2) + "]";
  EXPECT_NE(message.find("no route from [-1.50, -1.50] to " + goal + " keeps the body's 0.30 m"), std::string::npos) << message;
  EXPECT_NE(message.find(goal + " is walled in"), std::string::npos) << message;
  // the ring's boxes, the last ones of the scene
  EXPECT_NE(message.find("obstacle 'ring_"), std::string::npos) << message;
  EXPECT_EQ(message.find("obstacle 'box_"), std::string::npos) << message;
}

TEST(PlannerScale, TenThousandBoxesInAnOpenFieldPlan) {
  test::CrowdedSceneOptions options;
  options.boxes = 10000;
  options.goal_at = 0.1;  // (a short walk, so that the test stays quick under the sanitizers)
  const Scene scene = test::MakeCrowdedScene(options);
  auto plan = PlanScene(scene, AdultMale());
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  ExpectSound(scene, AdultMale(), *plan);
  // through the field, not around it: the way is at most a fifth longer than the straight line
  const double straight = (scene.goal.position - scene.start.position).norm();
  EXPECT_GT(straight, 25.0);
  EXPECT_GT(plan->path_length, straight);
  EXPECT_LT(plan->path_length, 1.2 * straight);
  EXPECT_GT(plan->path.size(), 3u);
}

TEST(PlannerScale, MoreObstaclesThanTheBudgetAreALimit) {
  Scene scene = FromText(R"({"start": {"position": [0, 0]}, "goal": {"position": [0, 5]}, "obstacles": [], "chairs": []})");
  for (int i = 0; i < 20001; ++i) {
    Obstacle o;
    o.name = "b" + std::to_string(i);
    o.box.center = Vec3(10.0 + (i % 100), 0.5, 10.0 + (i / 100));
    o.box.size = Vec3(0.2, 1.0, 0.2);
    scene.obstacles.push_back(o);
  }
  auto plan = PlanScene(scene, AdultMale());
  ASSERT_FALSE(plan.has_value());
  EXPECT_EQ(plan.error().code, ErrorCode::kLimit);
  EXPECT_NE(plan.error().message.find("obstacles: 20001 obstacles and 0 chairs are more than the 20000"), std::string::npos)
      << plan.error().message;
  // at the cap it plans
  scene.obstacles.resize(20000);
  EXPECT_TRUE(PlanScene(scene, AdultMale()).has_value());
}

TEST(PlannerErrors, OverhangLowerThanTheLowestCrouch) {
  const std::string message = PlanError(R"({"start": {"position": [0, 0]}, "goal": {"position": [0, 5]}, "obstacles": [
      {"name": "pipe", "kind": "overhead", "center": [0, 0.6, 2.5], "size": [1.6, 0.1, 0.3]},
      {"name": "left", "kind": "blocking", "center": [0.8, 1, 2.5], "size": [0.1, 2, 8]},
      {"name": "right", "kind": "blocking", "center": [-0.8, 1, 2.5], "size": [0.1, 2, 8]},
      {"name": "back", "kind": "blocking", "center": [0, 1, -1.5], "size": [1.7, 2, 0.1]},
      {"name": "front", "kind": "blocking", "center": [0, 1, 6.5], "size": [1.7, 2, 0.1]}], "chairs": []})");
  EXPECT_NE(message.find("no route"), std::string::npos) << message;
  EXPECT_NE(message.find("the way passes under overhead obstacle 'pipe' (bad.json: obstacles[0] ('pipe')): underside at 0.55 m "
                         "is lower than the lowest crouch needs"),
            std::string::npos)
      << message;
}

TEST(PlannerErrors, GoalInsideAnObstacle) {
  const std::string message = PlanError(R"({"start": {"position": [0, 0]}, "goal": {"position": [3, 0]}, "obstacles": [
      {"name": "pillar", "kind": "blocking", "center": [3, 1, 0], "size": [0.5, 2, 0.5]}], "chairs": []})");
  EXPECT_NE(message.find("bad.json: goal [3.00, 0.00] is inside obstacle 'pillar' (bad.json: obstacles[0] ('pillar')); the body needs"),
            std::string::npos)
      << message;
  // near it, inside the clearance
  const std::string close = PlanError(R"({"start": {"position": [0, 0]}, "goal": {"position": [3.35, 0]}, "obstacles": [
      {"name": "pillar", "kind": "blocking", "center": [3, 1, 0], "size": [0.5, 2, 0.5]}], "chairs": []})");
  EXPECT_NE(close.find("goal [3.35, 0.00] is 0.10 m from obstacle 'pillar'"), std::string::npos) << close;
  // under a low overhead obstacle: it cannot stand there
  const std::string under = PlanError(R"({"start": {"position": [0, 0]}, "goal": {"position": [3, 0]}, "obstacles": [
      {"name": "shelf", "kind": "overhead", "center": [3, 1.2, 0], "size": [1, 0.1, 1]}], "chairs": []})");
  EXPECT_NE(under.find("goal [3.00, 0.00] is under overhead obstacle 'shelf'"), std::string::npos) << under;
}

TEST(PlannerErrors, ChairTooHighForTheBody) {
  const std::string message = PlanError(R"({"start": {"seated_on": "bar_stool"}, "goal": {"position": [2, 2]},
      "obstacles": [], "chairs": [{"name": "bar_stool", "position": [0, 0], "facing": 0, "seat_height": 0.95,
      "back_height": 0}]})");
  EXPECT_NE(message.find("chairs[0] ('bar_stool'): chair 'bar_stool' (seat_height 0.95 m) does not suit this body for stand-up: "),
            std::string::npos)
      << message;
}

TEST(PlannerErrors, MotionSettingsThePlannerChooses) {
  const std::string message = PlanError(R"({"start": {"position": [0, 0]}, "goal": {"position": [0, 2]},
      "obstacles": [], "chairs": [], "motions": {"walk": {"steps": 3}}})");
  EXPECT_EQ(message, "bad.json: motions.walk.steps: the planner chooses it (from the path, the clearance or the chair)");
  const std::string bad = PlanError(R"({"start": {"position": [0, 0]}, "goal": {"position": [0, 2]},
      "obstacles": [], "chairs": [], "motions": {"walk": {"cadence": 500}}})");
  EXPECT_NE(bad.find("cadence = 500"), std::string::npos) << bad;
}

}  // namespace
}  // namespace imhap
