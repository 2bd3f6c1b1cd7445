// Every documented command line, bad inputs included, run through the real imhap binary.
#include <gtest/gtest.h>

#include "cli/cli_fixture.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

using Result = imhap::test::CliResult;
using imhap::test::Slurp;

class Cli : public imhap::test::CliFolder {
 protected:
  Cli() : CliFolder("imhap_cli_") {}
  bool Exists(const std::string& name) const { return fs::exists(folder_ / name); }
  // only the captured output is in the folder: nothing half-written
  int OutputFiles() const {
    int n = 0;
    for (const auto& e : fs::directory_iterator(folder_)) {
      const std::string name = e.path().filename().string();
      if (name != "stdout.txt" && name != "stderr.txt") ++n;
    }
    return n;
  }
};

TEST_F(Cli, BodiesListsThePresets) {
  Result r = Run("bodies");
  EXPECT_EQ(r.code, 0);
  for (const char* name : {"adult-male", "adult-female", "tall-adult", "short-adult", "child"}) {
    EXPECT_NE(r.out.find(name), std::string::npos) << name;
  }
  r = Run("bodies --json");
  ASSERT_EQ(r.code, 0);
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 5u);
  EXPECT_EQ(j[0]["name"], "adult-male");
  EXPECT_EQ(j[0]["stature"], 1.75);
}

TEST_F(Cli, MotionsJsonDescribesEveryParameter) {
  Result r = Run("motions --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 8u);
  EXPECT_EQ(j[0]["name"], "stand-up");
  const auto& chair = j[0]["parameters"][0];
  EXPECT_EQ(chair["name"], "chair_height");
  EXPECT_EQ(chair["unit"], "m");
  EXPECT_EQ(chair["default"], 0.45);
  EXPECT_EQ(chair["min"], 0.15);
  EXPECT_EQ(chair["max"], 1.2);
  EXPECT_FALSE(chair["description"].get<std::string>().empty());
  EXPECT_EQ(j[2]["name"], "squat");
  EXPECT_EQ(j[2]["parameters"][0]["name"], "hip_height");
  EXPECT_EQ(Run("motions").code, 0);
}

TEST_F(Cli, TheReadmeExamplesRun) {
  Result r = Run("generate stand-up --set chair_height=0.45 --set sitting_depth=0.12 -o up.bvh");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Exists("up.bvh"));
  EXPECT_NE(r.out.find("wrote up.bvh: stand-up, 121 frames"), std::string::npos) << r.out;
  r = Run("generate squat --set hip_height=0.40 --body child -o squat.json");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Exists("squat.json"));
  r = Run("generate sit-down --body adult-female --set body.pelvis.mass=20 --set chair_height=0.5 -o down.bvh");
  EXPECT_EQ(r.code, 0) << r.err;
  r = Run("generate stand-up -o up.json");
  ASSERT_EQ(r.code, 0) << r.err;
  r = Run("check up.json");
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  const auto report = nlohmann::json::parse(r.out);
  EXPECT_EQ(report["passed"], true);
  EXPECT_EQ(report["frames"], 121);
  EXPECT_LT(report["foot_skate_mm"]["max"].get<double>(), 1.0);
  ASSERT_EQ(report["com_targets"].size(), 2u);
  EXPECT_LT(report["com_targets"][0]["distance_mm"].get<double>(), 2.0);
  r = Run("generate rise --fps 30 --bvh-units m --stature 1.8 --mass 80 -o rise.bvh");
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST_F(Cli, TheLocomotionExamplesRun) {
  Result r = Run("generate walk --set steps=6 --set step_length=0.70 --set step_height=0.08 --set forward_angle=8 "
                 "--set backward_angle=12 -o walk.bvh");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Exists("walk.bvh"));
  r = Run("generate crouch-walk --set steps=4 --set step_length=0.45 --set hip_height=0.55 -o crouch.json");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Run("check crouch.json").code, 0);
  r = Run("generate turn --set angle=-120 -o turn.json");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Run("check turn.json").code, 0);
  for (const char* figure : {"fig13a", "fig13b", "fig13c", "fig14a", "fig14b", "fig15"}) {
    r = Run(std::string("generate --sequence '" IMHAP_SOURCE_DIR "/examples/") + figure + ".json' -o " + figure + ".json");
    EXPECT_EQ(r.code, 0) << figure << ": " << r.err;
    EXPECT_EQ(Run(std::string("check ") + figure + ".json").code, 0) << figure;
  }
  // the demo is examples/fig15.json, byte for byte
  r = Run("demo -o out");
  ASSERT_EQ(r.code, 0) << r.err;
  auto text = [&](const char* name) {
    std::ifstream in(folder_ / name, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_FALSE(text("fig15.json").empty());
  EXPECT_EQ(text("out/demo.json"), text("fig15.json"));
}

TEST_F(Cli, MalformedSequencesFailWithTheirPlace) {
  std::ofstream(folder_ / "syntax.json") << "{\"sequence\": [\n  {\"motion\": \"walk\",}\n]}";
  Result r = Run("generate --sequence syntax.json -o x.bvh");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("syntax.json: line 2, column"), std::string::npos) << r.err;
  std::ofstream(folder_ / "unknown.json") << R"({"sequence": [{"motion": "walk"}, {"motion": "moonwalk"}]})";
  r = Run("generate --sequence unknown.json -o x.bvh");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown.json: sequence[1]: unknown motion 'moonwalk'"), std::string::npos) << r.err;
  std::ofstream(folder_ / "gap.json") << R"({"sequence": [{"motion": "walk"}, {"motion": "crouch-walk"}]})";
  r = Run("generate --sequence gap.json -o x.bvh");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("insert 'squat' between them"), std::string::npos) << r.err;
  std::ofstream(folder_ / "bridged.json")
      << R"({"insert_transitions": true, "sequence": [{"motion": "walk"}, {"motion": "crouch-walk"}]})";
  r = Run("generate --sequence bridged.json -o bridged.json.out.json");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote bridged.json.out.json: 3 motions"), std::string::npos) << r.out;
  std::ofstream(folder_ / "flag.json") << R"({"insert_transitions": "yes", "sequence": [{"motion": "walk"}]})";
  r = Run("generate --sequence flag.json -o x.bvh");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("flag.json: insert_transitions: expected true or false"), std::string::npos) << r.err;
  EXPECT_FALSE(Exists("x.bvh"));
}

TEST_F(Cli, SequenceFilesRun) {
  const std::string examples = IMHAP_SOURCE_DIR "/examples/sequences/";
  Result r = Run("generate --sequence '" + examples + "low-postures.json' -o low.bvh");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote low.bvh: 4 motions, 421 frames"), std::string::npos) << r.out;
  r = Run("generate --sequence '" + examples + "heavy-pelvis.json' -o heavy.json");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Run("check heavy.json").code, 0);
  // the command line's body and fps override the file's
  r = Run("generate --sequence '" + examples + "low-postures.json' --body child --fps 30 -o child.json");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("211 frames, 7.000 s at 30 fps"), std::string::npos) << r.out;
  std::ofstream(folder_ / "bad.json") << "{\"sequence\": [{\"motion\": \"stand-up\"}, {\"motion\": \"rise\"}]}";
  r = Run("generate --sequence bad.json -o bad.bvh");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad.json: sequence[1]: 'rise' starts squatting but 'stand-up' before it ends standing; insert "
                       "'squat' between them"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(Exists("bad.bvh"));
  r = Run("generate squat --sequence bad.json -o bad.bvh");
  EXPECT_NE(r.err.find("generate takes a motion name or --sequence FILE (one of them)"), std::string::npos) << r.err;
}

TEST_F(Cli, OutputIsByteIdenticalForTheSameInput) {
  ASSERT_EQ(Run("generate squat -o a.json").code, 0);
  ASSERT_EQ(Run("generate squat -o b.json").code, 0);
  ASSERT_EQ(Run("generate squat -o a.bvh").code, 0);
  ASSERT_EQ(Run("generate squat -o b.bvh").code, 0);
  EXPECT_EQ(Slurp(folder_ / "a.json"), Slurp(folder_ / "b.json"));
  EXPECT_EQ(Slurp(folder_ / "a.bvh"), Slurp(folder_ / "b.bvh"));
}

TEST_F(Cli, BodyFilesAreRead) {
  std::ofstream(folder_ / "me.json") << R"({"preset": "adult-male", "stature": 1.82, "segments": {"pelvis": {"mass": 12}}})";
  Result r = Run("generate stand-up --body me.json -o me.json.bvh");
  EXPECT_EQ(r.code, 0) << r.err;
  std::ofstream(folder_ / "bad.json") << R"({"preset": "adult-male", "stature": })";
  r = Run("generate stand-up --body bad.json -o x.bvh");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad.json: line 1, column"), std::string::npos) << r.err;
  EXPECT_FALSE(Exists("x.bvh"));
}

TEST_F(Cli, BadInputsFailClearlyAndWriteNothing) {
  struct Case {
    const char* args;
    const char* message;
  };
  const Case cases[] = {
      {"generate moonwalk -o x.bvh", "unknown motion 'moonwalk' (motions: stand-up, sit-down, squat, rise, walk, crouch-walk, turn, crouch-turn)"},
      {"generate stand-up --set height=1 -o x.bvh", "stand-up has no parameter 'height' (parameters: chair_height,"},
      {"generate stand-up --set chair_height -o x.bvh", "--set 'chair_height' is malformed: expected name=value"},
      {"generate stand-up --set chair_height=2 -o x.bvh", "stand-up: chair_height = 2 m is outside [0.15, 1.2] m"},
      {"generate stand-up --set chair_height=tall -o x.bvh", "stand-up: chair_height = 'tall' is not a number"},
      {"generate stand-up --set chair_height=1.0 -o x.bvh", "chair_height = 1 m is too high for this body"},
      {"generate squat --set hip_height=0.15 -o x.bvh", "a deeper squat needs the heels lifted, which is not implemented"},
      {"generate squat --body nobody.json -o x.bvh", "nobody.json: cannot be read"},
      {"generate squat --body giant -o x.bvh", "unknown body preset 'giant'"},
      {"generate squat --set body.wing.mass=3 -o x.bvh", "body.wing.mass: unknown segment 'wing'"},
      {"generate squat --set body.pelvis.mass=-3 -o x.bvh", "body.pelvis.mass = -3 kg is outside [0, 400] kg"},
      {"generate squat --set body.pelvis.mass=heavy -o x.bvh", "body.pelvis.mass = 'heavy' is not a number"},
      {"generate squat --stature 4 -o x.bvh", "body.stature = 4 m is outside [0.5, 2.6] m"},
      {"generate squat --fps 0 -o x.bvh", "fps = 0 is outside [1, 1000]"},
      {"generate squat -o x.obj", "-o x.obj: unsupported output format (supported: .bvh, .json, .glb, .gltf, .fbx, .dae, .x3d)"},
      {"generate squat -o x.bvh --root-motion feet", "--root-motion feet: expected hips, ground or in-place"},
      {"generate squat -o x.x3d --hanim-version 3", "--hanim-version 3: expected 2.0 or 1.1"},
      {"generate squat --bvh-units mm -o x.bvh", "--bvh-units mm: expected cm or m"},
      {"generate squat -o missing/x.bvh", "missing/x.bvh: the folder missing does not exist"},
      {"check nothing.json", "nothing.json: cannot be read"},
      {"check up.bvh", "up.bvh: check reads imhap JSON clips (.json)"},
      {"check up.json --max-skate-mm -1", "threshold skate_mm = -1 must be a non-negative number"},
      {"generate stand-up --set duration=0.3 --fps 5 -o x.bvh", "stand-up: duration = 0.3 s at 5 fps gives 2 frame intervals"},
      {"generate squat --set body.l_thigh.length=0.5 -o x.bvh", "squat: the legs differ (l_thigh 0.5 m, r_thigh 0.42875 m)"},
      {"demo -o out --body examples.json", "examples.json: cannot be read"},
      {"generate walk --set step_length=1.4 -o x.bvh", "for this body step_length works at some lengths between [0.39, 0.85] m"},
      {"generate walk --set steps=0 -o x.bvh", "walk: steps = 0 is outside [1, 200]"},
      {"generate walk --set steps=2.5 -o x.bvh", "walk: steps = '2.5' is not a whole number"},
      {"generate crouch-walk --set hip_height=0.2 -o x.bvh", "crouch-walk: the crouch is the squat's bottom, and hip_height = 0.2 m"},
      {"generate crouch-walk --set hip_height=0.95 -o x.bvh", "is not below the standing hip height"},
      {"generate turn --set angle=270 -o x.bvh", "turn: angle = 270 deg is outside [-180, 180] deg"},
  };
  for (const Case& c : cases) {
    const Result r = Run(c.args);
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n  stderr: " << r.err;
    EXPECT_EQ(OutputFiles(), 0) << c.args;
  }
  EXPECT_NE(Run("generate").code, 0);
  EXPECT_NE(Run("frobnicate").code, 0);
}

TEST_F(Cli, CheckFailsOnASkatingFoot) {
  ASSERT_EQ(Run("generate squat -o s.json").code, 0);
  // move the left heel of one frame by 5 mm, as a broken exporter might
  auto clip = nlohmann::ordered_json::parse(Slurp(folder_ / "s.json"));
  auto& heel = clip["frames"][10]["positions"]["l_heel"];
  heel[2] = heel[2].get<double>() + 0.005;
  std::ofstream(folder_ / "s.json") << clip.dump();
  const Result r = Run("check s.json");
  EXPECT_EQ(r.code, 1);
  const auto report = nlohmann::json::parse(r.out);
  EXPECT_EQ(report["passed"], false);
  EXPECT_NEAR(report["foot_skate_mm"]["max"].get<double>(), 5.0, 1e-6);
  EXPECT_EQ(report["foot_skate_mm"]["site"], "l_heel");
  // a looser threshold passes
  EXPECT_EQ(Run("check s.json --max-skate-mm 6 --max-bone-drift-m 0.01 --max-consistency-m 0.01").code, 0);
  EXPECT_GT(report["consistency_m"]["positions_vs_rotations"].get<double>(), 1e-3);  // the edit, 5 mm
}

TEST_F(Cli, ADemoThatFailsWritesNothing) {
  // this body stands up but cannot squat to the demo's depth with its heels down
  const Result r = Run("demo -o out --body '" IMHAP_SOURCE_DIR "/examples/bodies/heavy-pelvis.json'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("demo step 3: squat: hip_height = 0.416571 m cannot be balanced"), std::string::npos) << r.err;
  EXPECT_FALSE(Exists("out"));
}

TEST_F(Cli, TheDemoFitsEveryPreset) {
  // its lengths scale with the stature, so every body does the same sequence in proportion
  for (const char* body : {"adult-female", "tall-adult", "short-adult", "child"}) {
    const Result r = Run(std::string("demo -o ") + body + " --body " + body);
    EXPECT_EQ(r.code, 0) << body << ": " << r.err;
    EXPECT_EQ(Run(std::string("check ") + body + "/demo.json").code, 0) << body;
  }
}

TEST_F(Cli, DemoWritesFilesAUserCanOpen) {
  const Result r = Run("demo -o out");
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  for (const char* name : {"demo.bvh", "demo.json", "stand-up.bvh", "walk.json", "squat.json", "crouch-walk.bvh", "rise.bvh",
                           "demo.glb", "demo.fbx", "demo.dae", "demo.x3d", "demo_side.png", "demo_strip.png",
                           "demo_top.png", "demo_curves.png"}) {
    EXPECT_TRUE(Exists(std::string("out/") + name)) << name;
  }
  EXPECT_NE(r.out.find("quality: foot skate 0.0000 mm"), std::string::npos) << r.out;
  EXPECT_EQ(Run("check out/demo.json").code, 0);
}

TEST_F(Cli, PlanWritesTheClipAndThePlan) {
  const std::string office = IMHAP_SOURCE_DIR "/examples/scenes/office.json";
  Result r = Run("plan '" + office + "' -o office.bvh -o office.json --plan-out office.plan.json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Exists("office.bvh"));
  EXPECT_NE(r.out.find("goal reached within 0.000 m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stand-up"), std::string::npos) << r.out;
  // the plan names every motion with its frames, places and reason
  const nlohmann::json plan = nlohmann::json::parse(Slurp(folder_ / "office.plan.json"));
  EXPECT_EQ(plan["format"], "imhap-plan");
  ASSERT_GE(plan["motions"].size(), 5u);
  EXPECT_EQ(plan["motions"][0]["motion"], "stand-up");
  EXPECT_EQ(plan["motions"][0]["first_frame"], 0);
  bool crouched = false;
  for (const auto& m : plan["motions"]) {
    EXPECT_FALSE(m["reason"].get<std::string>().empty()) << m;
    if (m["motion"] == "crouch-walk") {
      crouched = true;
      EXPECT_NE(m["reason"].get<std::string>().find("under 'duct' (underside 1.30 m"), std::string::npos) << m;
    }
  }
  EXPECT_TRUE(crouched);
  const nlohmann::json clip = nlohmann::json::parse(Slurp(folder_ / "office.json"));
  EXPECT_EQ(plan["frame_count"], clip["frame_count"]);
  EXPECT_EQ(plan["motions"].back()["last_frame"].get<int>() + 1, clip["frame_count"].get<int>());
  // the clip passes the quality check and keeps the scene's margin
  r = Run("check office.json --scene '" + office + "'");
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  const nlohmann::json report = nlohmann::json::parse(r.out);
  EXPECT_GE(report["collisions"]["min_distance_m"].get<double>(), 0.05 - 1e-6);
  EXPECT_GE(report["collisions"]["frame"].get<int>(), 0);
  EXPECT_FALSE(report["collisions"]["segment"].get<std::string>().empty());
  EXPECT_EQ(report["collisions"]["frames_below_margin"], 0);
  // a larger margin than the plan kept fails, naming the frame
  r = Run("check office.json --scene '" + office + "' --margin 0.3");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("\"frames_below_margin\""), std::string::npos);
  EXPECT_NE(r.out.find("collision: "), std::string::npos) << r.out;
  // the same scene gives the same bytes
  ASSERT_EQ(Run("plan '" + office + "' -o again.json --plan-out again.plan.json").code, 0);
  EXPECT_TRUE(Slurp(folder_ / "again.json") == Slurp(folder_ / "office.json"));
  EXPECT_TRUE(Slurp(folder_ / "again.plan.json") == Slurp(folder_ / "office.plan.json"));
}

TEST_F(Cli, PlanRandomRoomsAndKeepsTheScene) {
  Result r = Run("plan --random 5 -o room.json --scene-out room.scene.json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("planned random scene 5"), std::string::npos) << r.out;
  // the written scene plans to the same clip
  ASSERT_EQ(Run("plan room.scene.json -o again.json").code, 0);
  EXPECT_TRUE(Slurp(folder_ / "again.json") == Slurp(folder_ / "room.json"));
  EXPECT_EQ(Run("check room.json --scene room.scene.json").code, 0);
}

TEST_F(Cli, BadScenesFailClearlyAndWriteNothing) {
  // malformed file: the line and column
  std::ofstream(folder_ / "syntax.json") << "{\"start\": {\"position\": [0, 0]},\n  \"goal\": {\"position\": [1, 2],}}";
  Result r = Run("plan syntax.json -o x.bvh --plan-out x.plan.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("syntax.json: line 2, column"), std::string::npos) << r.err;
  // a goal inside an obstacle: its name and place in the file
  std::ofstream(folder_ / "inside.json") << R"({"start": {"position": [0, 0]}, "goal": {"position": [3, 0]},
    "obstacles": [{"name": "pillar", "kind": "blocking", "center": [3, 1, 0], "size": [0.5, 2, 0.5]}]})";
  r = Run("plan inside.json -o x.bvh --plan-out x.plan.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("inside.json: goal [3.00, 0.00] is inside obstacle 'pillar' (inside.json: obstacles[0] ('pillar'))"),
            std::string::npos)
      << r.err;
  // a chair too high for the body
  std::ofstream(folder_ / "stool.json") << R"({"start": {"seated_on": "stool"}, "goal": {"position": [2, 2]},
    "chairs": [{"name": "stool", "position": [0, 0], "seat_height": 1.1, "back_height": 0}]})";
  r = Run("plan stool.json -o x.bvh");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("chair 'stool' (seat_height 1.10 m) does not suit this body"), std::string::npos) << r.err;
  // no route: the goal walled in; an overhang lower than the lowest crouch across a corridor
  std::ofstream(folder_ / "walled.json") << R"({"start": {"position": [0, 0]}, "goal": {"position": [0, 5]}, "obstacles": [
      {"name": "n", "kind": "blocking", "center": [0, 1, 6], "size": [3, 2, 0.2]},
      {"name": "s", "kind": "blocking", "center": [0, 1, 4], "size": [3, 2, 0.2]},
      {"name": "e", "kind": "blocking", "center": [1.4, 1, 5], "size": [0.2, 2, 2.2]},
      {"name": "w", "kind": "blocking", "center": [-1.4, 1, 5], "size": [0.2, 2, 2.2]}]})";
  r = Run("plan walled.json -o x.bvh --plan-out x.plan.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("walled.json: no route from [0.00, 0.00] to [0.00, 5.00]"), std::string::npos) << r.err;
  std::ofstream(folder_ / "pipe.json") << R"({"start": {"position": [0, 0]}, "goal": {"position": [0, 5]}, "obstacles": [
      {"name": "pipe", "kind": "overhead", "center": [0, 0.6, 2.5], "size": [1.6, 0.1, 0.3]},
      {"name": "left", "kind": "blocking", "center": [0.8, 1, 2.5], "size": [0.1, 2, 8]},
      {"name": "right", "kind": "blocking", "center": [-0.8, 1, 2.5], "size": [0.1, 2, 8]},
      {"name": "back", "kind": "blocking", "center": [0, 1, -1.5], "size": [1.7, 2, 0.1]},
      {"name": "front", "kind": "blocking", "center": [0, 1, 6.5], "size": [1.7, 2, 0.1]}]})";
  r = Run("plan pipe.json -o x.bvh --plan-out x.plan.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("the way passes under overhead obstacle 'pipe' (pipe.json: obstacles[0] ('pipe')): underside at 0.55 m"),
            std::string::npos)
      << r.err;
  // neither a scene nor --random, or both
  EXPECT_EQ(Run("plan -o x.bvh").code, 2);
  EXPECT_EQ(Run("plan inside.json --random 3 -o x.bvh").code, 2);
  EXPECT_EQ(Run("plan inside.json -o x.obj").code, 2);
  EXPECT_FALSE(Exists("x.bvh"));
  EXPECT_FALSE(Exists("x.plan.json"));
  EXPECT_EQ(OutputFiles(), 5);  // the five scene files
}

}  // namespace

TEST_F(Cli, CharactersAreInspectedAndAnimatedInTheirOwnFiles) {
  const std::string cmu = std::string(IMHAP_SOURCE_DIR) + "/tests/data/characters/cmu_style.bvh";
  Result r = Run("inspect " + cmu);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("names: CMU BVH"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("l_knee                 LeftLeg"), std::string::npos) << r.out;
  r = Run("inspect --json " + cmu);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto report = nlohmann::json::parse(r.out);
  EXPECT_EQ(report["mapping"]["l_hip"], "LeftUpLeg");
  EXPECT_NEAR(report["segment_lengths_m"]["l_forearm"].get<double>(), 0.22, 1e-9);

  r = Run("generate walk --character " + cmu + " -o walk.bvh -o walk.json");
  ASSERT_EQ(r.code, 0) << r.err;
  // the character's own hierarchy: its joint names, not H-Anim's
  const std::string bvh = Slurp(folder_ / "walk.bvh");
  EXPECT_NE(bvh.find("JOINT LHipJoint"), std::string::npos);
  EXPECT_EQ(bvh.find("l_knee"), std::string::npos);
  // and the JSON clip is the motion on the measured body
  const auto clip = nlohmann::json::parse(Slurp(folder_ / "walk.json"));
  EXPECT_NEAR(clip["skeleton"]["joints"][3]["offset"][1].get<double>(), -std::hypot(0.8, 48.0) / 100, 1e-9);

  // a character file that lacks a joint: the error names it, nothing is written
  std::string text = Slurp(cmu);
  text.replace(text.find("JOINT LeftFoot"), 14, "JOINT LeftAnkl");
  std::ofstream(folder_ / "broken.bvh") << text;
  r = Run("generate walk --character broken.bvh -o out.bvh");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no joint for H-Anim l_talocrural"), std::string::npos) << r.err;
  EXPECT_FALSE(Exists("out.bvh"));
  r = Run("inspect broken.bvh");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("l_talocrural           MISSING"), std::string::npos) << r.out;
  EXPECT_EQ(Run("generate walk --character " + cmu + " --body child -o x.bvh").code, 2);
  EXPECT_EQ(Run("generate walk --character-map m.json -o x.bvh").code, 2);
  EXPECT_EQ(Run("generate walk --character " + cmu + " --character-units furlong -o x.bvh").code, 2);
  EXPECT_FALSE(Exists("x.bvh"));
}

TEST_F(Cli, RenderDrawsClipsSequencesAndScenes) {
  const std::string fig15 = std::string(IMHAP_SOURCE_DIR) + "/examples/fig15.json";
  const std::string office = std::string(IMHAP_SOURCE_DIR) + "/examples/scenes/office.json";
  Result r = Run("render " + fig15 + " --view side -o side.png -o side.svg");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Slurp(folder_ / "side.png").substr(0, 8), "\x89PNG\r\n\x1a\n");
  EXPECT_NE(Slurp(folder_ / "side.svg").find("<svg"), std::string::npos);
  ASSERT_EQ(Run("generate walk -o walk.json").code, 0);
  for (const char* view : {"strip", "top", "curves"}) {
    r = Run(std::string("render walk.json --view ") + view + " --cursor 20 -o " + view + ".png");
    EXPECT_EQ(r.code, 0) << view << ": " << r.err;
    EXPECT_GT(fs::file_size(folder_ / (std::string(view) + ".png")), 1000u) << view;
  }
  r = Run("render " + office + " --view top -o office.png");
  EXPECT_EQ(r.code, 0) << r.err;
  // bad input: nothing written
  const int before = OutputFiles();
  EXPECT_EQ(Run("render walk.json --view front -o x.png").code, 2);
  EXPECT_EQ(Run("render walk.json -o x.jpg").code, 2);
  EXPECT_EQ(Run("render walk.json --width 10 -o x.png").code, 2);
  EXPECT_EQ(Run("render nothing.json -o x.png").code, 2);
  EXPECT_EQ(OutputFiles(), before);
}
