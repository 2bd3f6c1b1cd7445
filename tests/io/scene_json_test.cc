#include "imhap/io/scene_json.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "imhap/core/types.h"
#include "imhap/motion/motion.h"

namespace imhap {
namespace {

// the issue's example, as examples/scenes/office.json holds it
constexpr const char* kOffice = R"({
  "body": "adult-male", "fps": 60,
  "start": {"seated_on": "desk_chair"},
  "goal": {"position": [6.0, 2.5]},
  "waypoints": [[3.0, 0.0]],
  "obstacles": [
    {"name": "duct", "kind": "overhead", "center": [3.0, 1.35, 0.0], "size": [1.6, 0.1, 3.0], "yaw": 0},
    {"name": "wall", "kind": "blocking", "center": [4.5, 1.25, 1.2], "size": [0.2, 2.5, 2.0], "yaw": 0}
  ],
  "chairs": [{"name": "desk_chair", "position": [0.0, -0.35], "facing": 0,
              "seat_height": 0.45, "seat_depth": 0.42}]
})";

// every extension and non-default value at once
constexpr const char* kEverything = R"({
  "description": "all of it",
  "body": {"preset": "adult-female", "stature": 1.7, "name": "tall woman", "segments": {"pelvis": {"mass": 12},
           "thigh": {"length": 0.45}}},
  "fps": 30, "margin": 0.1,
  "start": {"position": [1.5, -2.25], "heading": 90},
  "goal": {"position": [-3, 4.125], "heading": -135},
  "waypoints": [[0, 1], [2.5, 3.75]],
  "obstacles": [
    {"name": "box", "kind": "blocking", "center": [1, 0.5, 2], "size": [1, 1, 0.5], "yaw": 30},
    {"name": "shelf", "kind": "overhead", "center": [-1, 1.9, 0], "size": [2, 0.02, 0.4]}
  ],
  "chairs": [
    {"name": "stool", "position": [4, 4], "facing": 180, "seat_height": 0.6, "seat_depth": 0.3,
     "seat_width": 0.3, "back_height": 0},
    {"name": "sofa", "position": [-2, 5], "facing": -90, "seat_height": 0.42, "seat_depth": 0.55,
     "seat_width": 1.8, "back_height": 0.45}
  ],
  "motions": {
    "walk": {"step_length": 0.7, "lead": "right", "cadence": 100},
    "crouch-walk": {"hip_height": 0.5},
    "stand-up": {"arm_raise": 80, "easing": "ease-in-out"}
  }
})";

std::string ErrorOf(const std::string& text) {
  auto scene = SceneFromJson(text, "s.json", ".");
  if (scene) return "(no error)";
  return scene.error().message;
}

// a valid scene around `obstacles` and `chairs` (JSON array texts) with the given start and goal
std::string SceneText(const std::string& start, const std::string& goal, const std::string& obstacles = "[]",
                      const std::string& chairs = R"([{"name": "c", "position": [0, 0]}])") {
  return R"({"start": )" + start + R"(, "goal": )" + goal + R"(, "obstacles": )" + obstacles + R"(, "chairs": )" +
         chairs + "}";
}

std::string WithObstacle(const std::string& obstacle) {
  return SceneText(R"({"position": [0, 0]})", R"({"position": [1, 1]})", "[" + obstacle + "]");
}

std::string WithChair(const std::string& chair) {
  return SceneText(R"({"position": [0, 0]})", R"({"position": [1, 1]})", "[]", "[" + chair + "]");
}

std::string WithStart(const std::string& start) { return SceneText(start, R"({"position": [1, 1]})"); }
std::string WithGoal(const std::string& goal) { return SceneText(R"({"position": [0, 0]})", goal); }

// field for field, exactly
void ExpectSameScene(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.body, b.body);
  ASSERT_EQ(a.inline_body.has_value(), b.inline_body.has_value());
  if (a.inline_body) {
    const BodyDescription& x = *a.inline_body;
    const BodyDescription& y = *b.inline_body;
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.description, y.description);
    EXPECT_EQ(x.mass_table, y.mass_table);
    for (int i = 0; i < kJointCount; ++i) {
      EXPECT_EQ(x.segments[i].length, y.segments[i].length) << kSegmentNames[i];
      EXPECT_EQ(x.segments[i].mass, y.segments[i].mass) << kSegmentNames[i];
      EXPECT_EQ(x.segments[i].com_per_length, y.segments[i].com_per_length) << kSegmentNames[i];
    }
    EXPECT_EQ(x.sacroiliac_fraction, y.sacroiliac_fraction);
    EXPECT_EQ(x.shoulder_fraction, y.shoulder_fraction);
    EXPECT_EQ(x.shoulder_half_width, y.shoulder_half_width);
    EXPECT_EQ(x.hindfoot_direction, y.hindfoot_direction);
    EXPECT_EQ(x.heel_per_length, y.heel_per_length);
    EXPECT_EQ(x.ischial_height, y.ischial_height);
    EXPECT_EQ(x.foot_breadth, y.foot_breadth);
  }
  EXPECT_EQ(a.fps, b.fps);
  EXPECT_EQ(a.margin, b.margin);
  EXPECT_EQ(a.start.seated_on, b.start.seated_on);
  EXPECT_EQ(a.start.position, b.start.position);
  EXPECT_EQ(a.start.heading, b.start.heading);
  EXPECT_EQ(a.goal.sit_on, b.goal.sit_on);
  EXPECT_EQ(a.goal.position, b.goal.position);
  EXPECT_EQ(a.goal.heading, b.goal.heading);
  EXPECT_EQ(a.waypoints, b.waypoints);
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    EXPECT_EQ(a.obstacles[i].name, b.obstacles[i].name);
    EXPECT_EQ(a.obstacles[i].kind, b.obstacles[i].kind);
    EXPECT_EQ(a.obstacles[i].box.center, b.obstacles[i].box.center);
    EXPECT_EQ(a.obstacles[i].box.size, b.obstacles[i].box.size);
    EXPECT_EQ(a.obstacles[i].box.yaw, b.obstacles[i].box.yaw);
    EXPECT_EQ(a.obstacles[i].where, b.obstacles[i].where);
  }
  ASSERT_EQ(a.chairs.size(), b.chairs.size());
  for (std::size_t i = 0; i < a.chairs.size(); ++i) {
    EXPECT_EQ(a.chairs[i].name, b.chairs[i].name);
    EXPECT_EQ(a.chairs[i].position, b.chairs[i].position);
    EXPECT_EQ(a.chairs[i].facing, b.chairs[i].facing);
    EXPECT_EQ(a.chairs[i].seat_height, b.chairs[i].seat_height);
    EXPECT_EQ(a.chairs[i].seat_depth, b.chairs[i].seat_depth);
    EXPECT_EQ(a.chairs[i].seat_width, b.chairs[i].seat_width);
    EXPECT_EQ(a.chairs[i].back_height, b.chairs[i].back_height);
    EXPECT_EQ(a.chairs[i].where, b.chairs[i].where);
  }
  ASSERT_EQ(a.motion_settings.size(), b.motion_settings.size());
  for (std::size_t i = 0; i < a.motion_settings.size(); ++i) {
    EXPECT_EQ(a.motion_settings[i].first, b.motion_settings[i].first);
    ASSERT_EQ(a.motion_settings[i].second.size(), b.motion_settings[i].second.size());
    for (std::size_t k = 0; k < a.motion_settings[i].second.size(); ++k) {
      EXPECT_EQ(a.motion_settings[i].second[k].name, b.motion_settings[i].second[k].name);
      EXPECT_EQ(a.motion_settings[i].second[k].value, b.motion_settings[i].second[k].value);
    }
  }
}

// written and read back: the same scene, and the same text when written again
void ExpectRoundTrip(const Scene& scene) {
  const std::string text = SceneToJson(scene);
  auto again = SceneFromJson(text, scene.source, "");
  ASSERT_TRUE(again) << again.error().message << "\n" << text;
  ExpectSameScene(scene, *again);
  EXPECT_EQ(SceneToJson(*again), text);
}

std::string ExampleScene(const std::string& name) {
  return (std::filesystem::path(IMHAP_SOURCE_DIR) / "examples" / "scenes" / name).string();
}

TEST(SceneJson, ReadsTheIssueExample) {
  auto scene = SceneFromJson(kOffice, "office.json", "/data");
  ASSERT_TRUE(scene) << scene.error().message;
  EXPECT_EQ(scene->source, "office.json");
  EXPECT_EQ(scene->body, "adult-male");
  EXPECT_FALSE(scene->inline_body);
  EXPECT_EQ(scene->fps, 60.0);
  EXPECT_EQ(scene->margin, 0.05);  // the default
  EXPECT_EQ(scene->start.seated_on, "desk_chair");
  EXPECT_FALSE(scene->goal.sit_on);
  EXPECT_EQ(scene->goal.position, Vec2(6.0, 2.5));
  EXPECT_FALSE(scene->goal.heading);
  ASSERT_EQ(scene->waypoints.size(), 1u);
  EXPECT_EQ(scene->waypoints[0], Vec2(3.0, 0.0));

  ASSERT_EQ(scene->obstacles.size(), 2u);
  const Obstacle& duct = scene->obstacles[0];
  EXPECT_EQ(duct.name, "duct");
  EXPECT_EQ(duct.kind, ObstacleKind::kOverhead);
  EXPECT_EQ(duct.box.center, Vec3(3.0, 1.35, 0.0));
  EXPECT_EQ(duct.box.size, Vec3(1.6, 0.1, 3.0));
  EXPECT_EQ(duct.box.yaw, 0.0);
  EXPECT_DOUBLE_EQ(duct.underside(), 1.3);
  EXPECT_EQ(duct.where, "office.json: obstacles[0] ('duct')");
  const Obstacle& wall = scene->obstacles[1];
  EXPECT_EQ(wall.name, "wall");
  EXPECT_EQ(wall.kind, ObstacleKind::kBlocking);
  EXPECT_EQ(wall.box.center, Vec3(4.5, 1.25, 1.2));
  EXPECT_EQ(wall.box.size, Vec3(0.2, 2.5, 2.0));
  EXPECT_EQ(wall.where, "office.json: obstacles[1] ('wall')");

  ASSERT_EQ(scene->chairs.size(), 1u);
  const SceneChair& chair = scene->chairs[0];
  EXPECT_EQ(chair.name, "desk_chair");
  EXPECT_EQ(chair.position, Vec2(0.0, -0.35));
  EXPECT_EQ(chair.facing, 0.0);
  EXPECT_EQ(chair.seat_height, 0.45);
  EXPECT_EQ(chair.seat_depth, 0.42);
  EXPECT_EQ(chair.seat_width, 0.45);   // the default
  EXPECT_EQ(chair.back_height, 0.40);  // the default
  EXPECT_EQ(chair.where, "office.json: chairs[0] ('desk_chair')");
  EXPECT_EQ(scene->FindChair("desk_chair"), &scene->chairs[0]);
  EXPECT_TRUE(scene->motion_settings.empty());
}

TEST(SceneJson, ReadsEveryExtensionAndConvertsDegrees) {
  auto scene = SceneFromJson(kEverything, "all.json", ".");
  ASSERT_TRUE(scene) << scene.error().message;
  ASSERT_TRUE(scene->inline_body);
  EXPECT_EQ(scene->inline_body->name, "tall woman");
  EXPECT_EQ(scene->inline_body->segments[Index(Joint::kSacroiliac)].mass, 12.0);
  EXPECT_EQ(scene->inline_body->segments[Index(Joint::kLHip)].length, 0.45);
  EXPECT_EQ(scene->inline_body->segments[Index(Joint::kRHip)].length, 0.45);
  EXPECT_EQ(scene->fps, 30.0);
  EXPECT_EQ(scene->margin, 0.1);
  EXPECT_FALSE(scene->start.seated_on);
  EXPECT_EQ(scene->start.position, Vec2(1.5, -2.25));
  EXPECT_DOUBLE_EQ(scene->start.heading, kPi / 2);
  ASSERT_TRUE(scene->goal.heading);
  EXPECT_DOUBLE_EQ(*scene->goal.heading, -0.75 * kPi);
  EXPECT_EQ(scene->goal.position, Vec2(-3.0, 4.125));
  ASSERT_EQ(scene->waypoints.size(), 2u);
  EXPECT_EQ(scene->waypoints[1], Vec2(2.5, 3.75));
  EXPECT_DOUBLE_EQ(scene->obstacles[0].box.yaw, kPi / 6);
  EXPECT_EQ(scene->obstacles[1].box.yaw, 0.0);  // the default
  EXPECT_DOUBLE_EQ(scene->chairs[0].facing, kPi);
  EXPECT_EQ(scene->chairs[0].seat_height, 0.6);
  EXPECT_EQ(scene->chairs[0].seat_depth, 0.3);
  EXPECT_EQ(scene->chairs[0].seat_width, 0.3);
  EXPECT_EQ(scene->chairs[0].back_height, 0.0);
  EXPECT_DOUBLE_EQ(scene->chairs[1].facing, -kPi / 2);
  EXPECT_EQ(scene->chairs[1].seat_width, 1.8);

  // motions keep the file's order, values as text
  ASSERT_EQ(scene->motion_settings.size(), 3u);
  EXPECT_EQ(scene->motion_settings[0].first, "walk");
  ASSERT_EQ(scene->motion_settings[0].second.size(), 3u);
  EXPECT_EQ(scene->motion_settings[0].second[0].name, "step_length");
  EXPECT_EQ(scene->motion_settings[0].second[0].value, "0.7");
  EXPECT_EQ(scene->motion_settings[0].second[1].value, "right");
  EXPECT_EQ(scene->motion_settings[0].second[2].value, "100");
  EXPECT_EQ(scene->motion_settings[1].first, "crouch-walk");
  EXPECT_EQ(scene->motion_settings[2].first, "stand-up");
  EXPECT_EQ(scene->motion_settings[2].second[1].value, "ease-in-out");
}

TEST(SceneJson, StandingStartDefaultsToHeadingZero) {
  auto scene = SceneFromJson(R"({"start": {"position": [1, 2]}, "goal": {"sit_on": "c"},
                                 "chairs": [{"name": "c", "position": [0, 0]}]})",
                             "s.json", ".");
  ASSERT_TRUE(scene) << scene.error().message;
  EXPECT_FALSE(scene->start.seated_on);
  EXPECT_EQ(scene->start.position, Vec2(1, 2));
  EXPECT_EQ(scene->start.heading, 0.0);
  EXPECT_EQ(scene->goal.sit_on, "c");
  EXPECT_EQ(scene->body, "adult-male");
  EXPECT_EQ(scene->fps, 60.0);
  EXPECT_TRUE(scene->obstacles.empty());
  EXPECT_TRUE(scene->waypoints.empty());
  EXPECT_EQ(scene->chairs[0].facing, 0.0);
  EXPECT_EQ(scene->chairs[0].seat_height, 0.45);
  EXPECT_EQ(scene->chairs[0].seat_depth, 0.42);
}

TEST(SceneJson, BodyPathsAreRelativeToTheSceneFolder) {
  const std::string rest = R"(, "start": {"position": [0, 0]}, "goal": {"position": [1, 0]}})";
  auto scene = SceneFromJson(R"({"body": "bodies/me.json")" + rest, "s.json", "/data");
  ASSERT_TRUE(scene) << scene.error().message;
  EXPECT_EQ(scene->body, "/data/bodies/me.json");
  scene = SceneFromJson(R"({"body": "/abs/me.json")" + rest, "s.json", "/data");
  ASSERT_TRUE(scene);
  EXPECT_EQ(scene->body, "/abs/me.json");
  scene = SceneFromJson(R"({"body": "child")" + rest, "s.json", "/data");
  ASSERT_TRUE(scene);
  EXPECT_EQ(scene->body, "child");
}

TEST(SceneJson, RoundTripsFieldForField) {
  for (const char* text : {kOffice, kEverything}) {
    auto scene = SceneFromJson(text, "s.json", "/data");
    ASSERT_TRUE(scene) << scene.error().message;
    ExpectRoundTrip(*scene);
  }
  // a body path, a preset body object, and a scene built in code with a seated start
  auto path_body = SceneFromJson(R"({"body": "bodies/me.json", "start": {"position": [0, 0]},
                                     "goal": {"position": [1, 0]}})",
                                 "s.json", "/data");
  ASSERT_TRUE(path_body);
  ExpectRoundTrip(*path_body);
  auto preset_body = SceneFromJson(R"({"body": {"preset": "child"}, "start": {"position": [0, 0]},
                                       "goal": {"position": [1, 0]}})",
                                   "s.json", ".");
  ASSERT_TRUE(preset_body) << preset_body.error().message;
  EXPECT_EQ(SceneToJson(*preset_body).find(R"("body": {"preset": "child", "name": "child"})") != std::string::npos,
            true)
      << SceneToJson(*preset_body);
  ExpectRoundTrip(*preset_body);
}

TEST(SceneJson, WritesTheFormatInAStableOrder) {
  auto scene = SceneFromJson(kOffice, "office.json", ".");
  ASSERT_TRUE(scene);
  EXPECT_EQ(SceneToJson(*scene), R"({
  "body": "adult-male",
  "fps": 60,
  "margin": 0.05,
  "start": {"seated_on": "desk_chair"},
  "goal": {"position": [6, 2.5]},
  "waypoints": [[3, 0]],
  "obstacles": [
    {"name": "duct", "kind": "overhead", "center": [3, 1.35, 0], "size": [1.6, 0.1, 3], "yaw": 0},
    {"name": "wall", "kind": "blocking", "center": [4.5, 1.25, 1.2], "size": [0.2, 2.5, 2], "yaw": 0}
  ],
  "chairs": [
    {
      "name": "desk_chair",
      "position": [0, -0.35],
      "facing": 0,
      "seat_height": 0.45,
      "seat_depth": 0.42,
      "seat_width": 0.45,
      "back_height": 0.4
    }
  ]
}
)");
}

TEST(SceneJson, RoundingKeepsTinyValuesValid) {
  // sizes and seat heights below 1e-9 and a box whose top is just above the floor stay valid
  auto scene = SceneFromJson(
      WithObstacle(R"({"name": "flat", "kind": "blocking", "center": [0, -0.5, 0], "size": [1e-12, 1.0000000004, 1]})"),
      "s.json", ".");
  ASSERT_TRUE(scene) << scene.error().message;
  ExpectRoundTrip(*scene);
}

TEST(SceneJson, ExamplesParseAndRoundTrip) {
  for (const char* name : {"office.json", "corridor_duct.json", "around_the_table.json", "waypoints.json"}) {
    const std::string path = ExampleScene(name);
    auto scene = LoadSceneFile(path);
    ASSERT_TRUE(scene) << scene.error().message;
    EXPECT_EQ(scene->source, path);
    ASSERT_FALSE(scene->obstacles.empty()) << name;
    EXPECT_EQ(scene->obstacles[0].where, path + ": obstacles[0] ('" + scene->obstacles[0].name + "')");
    ExpectRoundTrip(*scene);
  }
  auto office = LoadSceneFile(ExampleScene("office.json"));
  ASSERT_TRUE(office);
  auto issue = SceneFromJson(kOffice, office->source, "");
  ASSERT_TRUE(issue);
  ExpectSameScene(*office, *issue);
}

TEST(SceneJson, MissingFileIsAnIoError) {
  auto scene = LoadSceneFile("/nonexistent/scene.json");
  ASSERT_FALSE(scene);
  EXPECT_EQ(scene.error().code, ErrorCode::kIo);
  EXPECT_EQ(scene.error().message.rfind("/nonexistent/scene.json: cannot be read", 0), 0u) << scene.error().message;
}

TEST(SceneJsonErrors, SyntaxErrorsGiveTheLineAndColumn) {
  EXPECT_EQ(ErrorOf("{\"start\": {\"position\": [0, 0]},\n  \"goal\": {\"position\": [1, 1],}\n}"),
            "s.json: line 2, column 31: parse error: syntax error while parsing object key - unexpected '}'; "
            "expected string literal");
  EXPECT_EQ(ErrorOf("[1, 2]"), "s.json: (top level): expected an object with \"start\" and \"goal\"");
}

TEST(SceneJsonErrors, UnknownKeysListTheAllowedOnes) {
  auto scene = SceneFromJson(R"({"start": {"position": [0, 0]}, "goal": {"position": [1, 1]}, "x": 1})", "s.json", ".");
  ASSERT_FALSE(scene);
  EXPECT_EQ(scene.error().code, ErrorCode::kParse);
  EXPECT_EQ(ErrorOf(R"({"start": {"position": [0, 0]}, "goal": {"position": [1, 1]}, "obstacle": []})"),
            "s.json: obstacle: unknown key (keys: body, fps, margin, start, goal, waypoints, obstacles, chairs, "
            "motions, description)");
  EXPECT_EQ(ErrorOf(WithObstacle(R"({"name": "b", "kind": "blocking", "center": [0, 1, 0], "size": [1, 1, 1],
                                     "colour": "red"})")),
            "s.json: obstacles[0].colour: unknown key (keys: name, kind, center, size, yaw)");
  EXPECT_EQ(ErrorOf(WithChair(R"({"name": "c", "position": [0, 0], "height": 0.4})")),
            "s.json: chairs[0].height: unknown key (keys: name, position, facing, seat_height, seat_depth, "
            "seat_width, back_height)");
  EXPECT_EQ(ErrorOf(WithStart(R"({"position": [0, 0], "facing": 90})")),
            "s.json: start.facing: unknown key (keys: seated_on, position, heading)");
  EXPECT_EQ(ErrorOf(WithGoal(R"({"seated_on": "c"})")),
            "s.json: goal.seated_on: unknown key (keys: sit_on, position, heading)");
}

TEST(SceneJsonErrors, BadObstacleKind) {
  EXPECT_EQ(ErrorOf(WithObstacle(R"({"name": "b", "kind": "wall", "center": [0, 1, 0], "size": [1, 1, 1]})")),
            "s.json: obstacles[0].kind: 'wall' is not a kind (kinds: blocking, overhead)");
  EXPECT_EQ(ErrorOf(WithObstacle(R"({"name": "b", "kind": 1, "center": [0, 1, 0], "size": [1, 1, 1]})")),
            "s.json: obstacles[0].kind: expected \"blocking\" or \"overhead\", found number");
  EXPECT_EQ(ErrorOf(WithObstacle(R"({"name": "b", "center": [0, 1, 0], "size": [1, 1, 1]})")),
            "s.json: obstacles[0].kind: missing: expected \"blocking\" or \"overhead\"");
}

TEST(SceneJsonErrors, SizesMustBePositive) {
  EXPECT_EQ(ErrorOf(WithObstacle(R"({"name": "b", "kind": "blocking", "center": [0, 1, 0], "size": [1, -0.1, 1]})")),
            "s.json: obstacles[0].size[1]: -0.1 m must be > 0");
  EXPECT_EQ(ErrorOf(WithObstacle(R"({"name": "b", "kind": "blocking", "center": [0, 1, 0], "size": [0, 1, 1]})")),
            "s.json: obstacles[0].size[0]: 0 m must be > 0");
}

TEST(SceneJsonErrors, BoxesMustReachAboveTheFloor) {
  EXPECT_EQ(ErrorOf(WithObstacle(R"({"name": "pit", "kind": "blocking", "center": [0, -1, 0], "size": [1, 1, 1]})")),
            "s.json: obstacles[0]: 'pit' is entirely below the floor: its top is at y = -0.5 m (center[1] + "
            "size[1] / 2 must be > 0)");
  EXPECT_EQ(ErrorOf(WithObstacle(R"({"name": "pit", "kind": "blocking", "center": [0, -0.5, 0], "size": [1, 1, 1]})")),
            "s.json: obstacles[0]: 'pit' is entirely below the floor: its top is at y = 0 m (center[1] + "
            "size[1] / 2 must be > 0)");
}

TEST(SceneJsonErrors, NamesAreNonEmptyAndUnique) {
  const std::string box = R"({"name": "x", "kind": "blocking", "center": [3, 1, 0], "size": [1, 1, 1]})";
  EXPECT_EQ(ErrorOf(WithObstacle(box + ", " + box)),
            "s.json: obstacles[1].name: 'x' is already the name of obstacles[0] (names must be unique across "
            "obstacles and chairs)");
  EXPECT_EQ(ErrorOf(SceneText(R"({"position": [0, 0]})", R"({"position": [1, 1]})", "[" + box + "]",
                              R"([{"name": "x", "position": [0, 0]}])")),
            "s.json: chairs[0].name: 'x' is already the name of obstacles[0] (names must be unique across "
            "obstacles and chairs)");
  EXPECT_EQ(ErrorOf(WithChair(R"({"name": "", "position": [0, 0]})")),
            "s.json: chairs[0].name: expected a non-empty name, found an empty string");
  EXPECT_EQ(ErrorOf(WithChair(R"({"position": [0, 0]})")),
            "s.json: chairs[0].name: missing: expected a non-empty name");
  EXPECT_EQ(ErrorOf(WithObstacle(R"({"name": 7, "kind": "blocking", "center": [3, 1, 0], "size": [1, 1, 1]})")),
            "s.json: obstacles[0].name: expected a non-empty name, found number");
}

TEST(SceneJsonErrors, ChairReferencesMustNameAChair) {
  EXPECT_EQ(
      ErrorOf(SceneText(R"({"seated_on": "sofa"})", R"({"position": [1, 1]})", "[]",
                        R"([{"name": "desk_chair", "position": [0, 0]}, {"name": "stool", "position": [2, 0]}])")),
      "s.json: start.seated_on: no chair named 'sofa' (chairs: desk_chair, stool)");
  EXPECT_EQ(ErrorOf(SceneText(R"({"position": [0, 0]})", R"({"sit_on": "sofa"})", "[]", "[]")),
            "s.json: goal.sit_on: no chair named 'sofa' (the scene has no chairs)");
  EXPECT_EQ(ErrorOf(WithStart(R"({"seated_on": 3})")),
            "s.json: start.seated_on: expected a chair's name, found number");
}

TEST(SceneJsonErrors, StartAndGoalHaveExactlyOneForm) {
  EXPECT_EQ(ErrorOf(WithStart(R"({"seated_on": "c", "position": [0, 0]})")),
            "s.json: start: give either \"seated_on\" or \"position\", not both");
  EXPECT_EQ(ErrorOf(WithGoal(R"({"sit_on": "c", "position": [0, 0]})")),
            "s.json: goal: give either \"sit_on\" or \"position\", not both");
  EXPECT_EQ(ErrorOf(WithStart(R"({"heading": 90})")),
            "s.json: start: expected \"seated_on\" or \"position\": {\"seated_on\": \"<chair>\"} or "
            "{\"position\": [x, z], \"heading\": degrees}");
  EXPECT_EQ(ErrorOf(WithStart(R"({"seated_on": "c", "heading": 90})")),
            "s.json: start.heading: only with \"position\" (seated, the character faces the way its chair faces)");
  EXPECT_EQ(ErrorOf(WithGoal(R"({"sit_on": "c", "heading": 90})")),
            "s.json: goal.heading: only with \"position\" (seated, the character faces the way the chair faces)");
  EXPECT_EQ(ErrorOf(WithGoal(R"("the door")")),
            "s.json: goal: expected {\"sit_on\": \"<chair>\"} or {\"position\": [x, z]} with an optional "
            "\"heading\": degrees, found string");
}

TEST(SceneJsonErrors, StartAndGoalAreRequired) {
  EXPECT_EQ(ErrorOf(R"({"start": {"position": [0, 0]}})"),
            "s.json: goal: missing: expected {\"sit_on\": \"<chair>\"} or {\"position\": [x, z]} with an optional "
            "\"heading\": degrees");
  EXPECT_EQ(ErrorOf(R"({"goal": {"position": [0, 0]}})"),
            "s.json: start: missing: expected {\"seated_on\": \"<chair>\"} or {\"position\": [x, z], \"heading\": "
            "degrees}");
}

TEST(SceneJsonErrors, NumbersOutOfRangeNameTheRange) {
  const std::string rest = R"(, "start": {"position": [0, 0]}, "goal": {"position": [1, 1]}})";
  EXPECT_EQ(ErrorOf(R"({"margin": 0.6)" + rest), "s.json: margin: 0.6 m is outside [0, 0.5] m");
  EXPECT_EQ(ErrorOf(R"({"margin": -0.01)" + rest), "s.json: margin: -0.01 m is outside [0, 0.5] m");
  EXPECT_EQ(ErrorOf(R"({"fps": 0)" + rest), "s.json: fps: 0 is outside [1, 1000]");
  EXPECT_EQ(ErrorOf(R"({"fps": 2000)" + rest), "s.json: fps: 2000 is outside [1, 1000]");
  EXPECT_EQ(ErrorOf(WithChair(R"({"name": "c", "position": [0, 0], "seat_height": 0})")),
            "s.json: chairs[0].seat_height: 0 m is outside (0, 1.5] m");
  EXPECT_EQ(ErrorOf(WithChair(R"({"name": "c", "position": [0, 0], "seat_depth": 0.1})")),
            "s.json: chairs[0].seat_depth: 0.1 m is outside [0.2, 1] m");
  EXPECT_EQ(ErrorOf(WithChair(R"({"name": "c", "position": [0, 0], "seat_width": 2.5})")),
            "s.json: chairs[0].seat_width: 2.5 m is outside [0.2, 2] m");
  EXPECT_EQ(ErrorOf(WithChair(R"({"name": "c", "position": [0, 0], "back_height": -0.1})")),
            "s.json: chairs[0].back_height: -0.1 m is outside [0, 1.5] m");
}

TEST(SceneJsonErrors, ArraysHaveTheirLength) {
  EXPECT_EQ(ErrorOf(WithStart(R"({"position": [0, 0, 0]})")),
            "s.json: start.position: expected [x, z] (2 numbers), found an array of 3");
  EXPECT_EQ(ErrorOf(WithObstacle(R"({"name": "b", "kind": "blocking", "center": [0, 1], "size": [1, 1, 1]})")),
            "s.json: obstacles[0].center: expected [x, y, z] (3 numbers), found an array of 2");
  EXPECT_EQ(ErrorOf(WithObstacle(R"({"name": "b", "kind": "blocking", "center": [0, 1, 0], "size": 1})")),
            "s.json: obstacles[0].size: expected [x, y, z] (3 numbers), found number");
  EXPECT_EQ(ErrorOf(WithChair(R"({"name": "c"})")),
            "s.json: chairs[0].position: missing: expected [x, z] (2 numbers), the seat's centre on the floor");
  EXPECT_EQ(ErrorOf(R"({"start": {"position": [0, 0]}, "goal": {"position": [1, 1]}, "waypoints": [[1, 1], [2]]})"),
            "s.json: waypoints[1]: expected [x, z] (2 numbers), found an array of 1");
  EXPECT_EQ(ErrorOf(R"({"start": {"position": [0, 0]}, "goal": {"position": [1, 1]}, "waypoints": [1, 2]})"),
            "s.json: waypoints[0]: expected [x, z] (2 numbers), found number");
  EXPECT_EQ(ErrorOf(R"({"start": {"position": [0, 0]}, "goal": {"position": [1, 1]}, "waypoints": {}})"),
            "s.json: waypoints: expected an array of [x, z] positions, found object");
  EXPECT_EQ(ErrorOf(R"({"start": {"position": [0, 0]}, "goal": {"position": [1, 1]}, "obstacles": {}})"),
            "s.json: obstacles: expected an array of boxes, found object");
  EXPECT_EQ(ErrorOf(R"({"start": {"position": [0, 0]}, "goal": {"position": [1, 1]}, "chairs": [3]})"),
            "s.json: chairs[0]: expected an object (keys: name, position, facing, seat_height, seat_depth, "
            "seat_width, back_height), found number");
}

TEST(SceneJsonErrors, NonNumbers) {
  EXPECT_EQ(ErrorOf(WithStart(R"({"position": [0, "1"]})")),
            "s.json: start.position[1]: expected a number, found string");
  EXPECT_EQ(ErrorOf(WithStart(R"({"position": [0, 0], "heading": null})")),
            "s.json: start.heading: expected a number, found null");
  EXPECT_EQ(ErrorOf(WithObstacle(R"({"name": "b", "kind": "blocking", "center": [0, 1, 0], "size": [1, 1, 1],
                                     "yaw": "90"})")),
            "s.json: obstacles[0].yaw: expected a number, found string");
  EXPECT_EQ(ErrorOf(WithChair(R"({"name": "c", "position": [0, 0], "seat_height": true})")),
            "s.json: chairs[0].seat_height: expected a number, found boolean");
  EXPECT_EQ(ErrorOf(R"({"fps": "60", "start": {"position": [0, 0]}, "goal": {"position": [1, 1]}})"),
            "s.json: fps: expected a number, found string");
  EXPECT_EQ(ErrorOf(R"({"description": 1, "start": {"position": [0, 0]}, "goal": {"position": [1, 1]}})"),
            "s.json: description: expected a string, found number");
  // too large for a double
  EXPECT_EQ(ErrorOf(WithStart(R"({"position": [0, 1e999]})")),
            "s.json: [json.exception.out_of_range.406] number overflow parsing '1e999'");
}

TEST(SceneJsonErrors, MotionSettings) {
  const std::string rest = R"(, "start": {"position": [0, 0]}, "goal": {"position": [1, 1]}})";
  // the list of motions grows: take it from the library
  EXPECT_EQ(ErrorOf(R"({"motions": {"wlak": {"step_length": 0.7}})" + rest),
            "s.json: motions.wlak: " + UnknownMotion("wlak").message);
  EXPECT_EQ(UnknownMotion("wlak").message.rfind("unknown motion 'wlak' (motions: stand-up, sit-down, ", 0), 0u);
  EXPECT_EQ(ErrorOf(R"({"motions": {"walk": 0.7})" + rest),
            "s.json: motions.walk: expected an object of the motion's parameters, e.g. {\"step_length\": 0.7}, found "
            "number");
  EXPECT_EQ(ErrorOf(R"({"motions": {"walk": {"step_length": [0.7]}})" + rest),
            "s.json: motions.walk.step_length: expected a number, a name or true/false");
  EXPECT_EQ(ErrorOf(R"({"motions": [])" + rest),
            "s.json: motions: expected an object of motions, e.g. {\"walk\": {\"step_length\": 0.7}}, found an empty "
            "array");
}

TEST(SceneJsonErrors, BodyField) {
  const std::string rest = R"(, "start": {"position": [0, 0]}, "goal": {"position": [1, 1]}})";
  EXPECT_EQ(ErrorOf(R"({"body": 3)" + rest),
            "s.json: body: expected a preset name, a body file's path or a body object");
  EXPECT_EQ(ErrorOf(R"({"body": {"preset": "giant"})" + rest),
            "s.json: body: unknown body preset 'giant' (presets: adult-male, adult-female, tall-adult, short-adult, "
            "child)");
}

}  // namespace
}  // namespace imhap
