#include "imhap/motion/motion.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fixture.h"
#include "imhap/motion/crouch_walk.h"
#include "imhap/motion/squat.h"
#include "imhap/motion/turn.h"
#include "imhap/motion/walk.h"
#include "imhap/motion/stand_up.h"
#include "motion_checks.h"

namespace imhap {
namespace {

TEST(Motions, EveryMotionIsListedWithItsParameters) {
  std::vector<std::string> names;
  for (const MotionInfo& m : Motions()) {
    names.emplace_back(m.name);
    EXPECT_FALSE(m.params.empty()) << m.name;
    for (const ParamSpec& p : m.params) {
      EXPECT_FALSE(p.description.empty()) << m.name << "." << p.name;
      if (std::isnan(p.default_value)) continue;  // "auto": derived from the body and the other values
      EXPECT_LE(p.min_value, p.default_value) << m.name << "." << p.name;
      EXPECT_LE(p.default_value, p.max_value) << m.name << "." << p.name;
    }
  }
  EXPECT_EQ(names, (std::vector<std::string>{"stand-up", "sit-down", "squat", "rise", "walk", "crouch-walk", "turn", "crouch-turn"}));
  EXPECT_EQ(FindMotion("squat")->params[0].name, "hip_height");
  EXPECT_EQ(FindMotion("stand-up")->params[0].name, "chair_height");
  EXPECT_EQ(FindMotion("walk")->params[1].name, "step_length");
  EXPECT_EQ(FindMotion("moonwalk"), nullptr);
  // stepping motions name their lead foot the same way, so that a sequence can carry it
  for (const char* name : {"walk", "crouch-walk", "turn", "crouch-turn"}) {
    const auto& params = FindMotion(name)->params;
    EXPECT_TRUE(std::any_of(params.begin(), params.end(), [](const ParamSpec& p) { return p.name == "lead"; })) << name;
  }
}

TEST(Motions, TypedDefaultsEqualTheSpecDefaults) {
  auto defaults = [](std::span<const ParamSpec> specs) {
    std::vector<double> v;
    for (const ParamSpec& p : specs) v.push_back(p.default_value);
    return v;
  };
  EXPECT_EQ(StandUpParams{}.ToValues(), defaults(StandUpParams::Specs()));
  EXPECT_EQ(SquatParams{}.ToValues(), defaults(SquatParams::Specs()));
  EXPECT_EQ(WalkParams{}.ToValues(), defaults(WalkParams::Specs()));
  EXPECT_EQ(CrouchWalkParams{}.ToValues(), defaults(CrouchWalkParams::Specs()));
  EXPECT_EQ(TurnParams{}.ToValues(), defaults(TurnParams::Specs()));
}

TEST(Motions, GenerateByNameAppliesSettings) {
  const Skeleton sk = test::PresetSkeleton("adult-male");
  const std::vector<ParamSetting> settings = {{"chair_height", "0.5"}, {"duration", "1.5"}};
  auto clip = GenerateMotion("stand-up", sk, settings, GenerateOptions{30.0});
  ASSERT_TRUE(clip) << clip.error().message;
  EXPECT_EQ(clip->frames.size(), 46u);
  EXPECT_EQ(clip->fps, 30.0);
  EXPECT_NEAR(clip->frames.front().model.site_positions[Index(Site::kLIschialTuberosity)].y(), 0.5, 1e-9);
  EXPECT_EQ(clip->motions[0].parameters[0].name, "chair_height");
  EXPECT_EQ(clip->motions[0].parameters[0].value, 0.5);
}

TEST(Motions, UnknownMotionAndBadFpsAreRejected) {
  const Skeleton sk = test::PresetSkeleton("adult-male");
  auto clip = GenerateMotion("moonwalk", sk, {}, {});
  ASSERT_FALSE(clip);
  EXPECT_EQ(clip.error().message, "unknown motion 'moonwalk' (motions: stand-up, sit-down, squat, rise, walk, crouch-walk, turn, crouch-turn)");
  clip = GenerateMotion("squat", sk, {}, GenerateOptions{0.0});
  ASSERT_FALSE(clip);
  EXPECT_EQ(clip.error().message, "fps = 0 is outside [1, 1000]");
}

TEST(Motions, ThePapersLowPostureChainIsContinuous) {
  // stand up, squat, rise, sit down: each starts exactly where the previous ended
  const Skeleton sk = test::PresetSkeleton("adult-male");
  Clip chain;
  for (const char* name : {"stand-up", "squat", "rise", "sit-down"}) {
    auto clip = GenerateMotion(name, sk, {}, {});
    ASSERT_TRUE(clip) << name;
    Status s = AppendClip(&chain, *clip, 1e-9);
    ASSERT_TRUE(s) << s.error().message;
  }
  EXPECT_EQ(chain.frames.size(), 121u + 90u + 90u + 120u);
  EXPECT_EQ(chain.motions.size(), 4u);
  test::ExpectValidClip(chain, "chain");
  // every frame is checked for balance once, the shared ones too
  EXPECT_EQ(CheckClip(chain).quasi_static_frames, 421);
}

}  // namespace
}  // namespace imhap
