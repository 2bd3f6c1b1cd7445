#include "imhap/motion/sequence.h"

#include <gtest/gtest.h>

#include "fixture.h"
#include "imhap/motion/squat.h"
#include "imhap/motion/stand_up.h"
#include "motion_checks.h"

namespace imhap {
namespace {

const GenerateOptions kOptions{60.0};

TEST(Sequence, ChainsMotionsIntoOneContinuousClip) {
  const Skeleton sk = test::PresetSkeleton("adult-female");
  const std::vector<SequenceStep> steps = {{"stand-up", {{"chair_height", "0.5"}}, "s[0]"},
                                           {"squat", {{"hip_height", "0.4"}}, "s[1]"},
                                           {"rise", {}, "s[2]"},
                                           {"sit-down", {{"duration", "2.5"}}, "s[3]"}};
  auto clip = GenerateSequence(sk, steps, kOptions);
  ASSERT_TRUE(clip) << clip.error().message;
  ASSERT_EQ(clip->motions.size(), 4u);
  EXPECT_EQ(clip->frames.size(), 121u + 90u + 90u + 150u);
  EXPECT_EQ(clip->motions[2].first_frame, clip->motions[1].last_frame);
  test::ExpectValidClip(*clip, "sequence");
  // rise carried the squat's depth, sit-down the stand-up's chair
  EXPECT_EQ(clip->motions[2].parameters[0].name, "hip_height");
  EXPECT_EQ(clip->motions[2].parameters[0].value, 0.4);
  EXPECT_EQ(clip->motions[3].parameters[0].value, 0.5);
  EXPECT_NEAR(clip->frames.back().model.site_positions[Index(Site::kLIschialTuberosity)].y(), 0.5, 1e-9);
  // joints never jump where motions meet
  EXPECT_LT(test::MaxSecondDifference(*clip, {0, 36, 72, 120, 210, 300, 390, 450}), 0.025);
}

TEST(Sequence, CarriedParametersMakeSitDownTheExactReverse) {
  const Skeleton sk = test::PresetSkeleton("tall-adult");
  StandUpParams p;
  p.chair_height = 0.523456789;
  p.sitting_depth = 0.1111111;
  const std::vector<SequenceStep> steps = {
      {"stand-up", {{"chair_height", "0.523456789"}, {"sitting_depth", "0.1111111"}}, "s[0]"}, {"sit-down", {}, "s[1]"}};
  auto clip = GenerateSequence(sk, steps, kOptions);
  ASSERT_TRUE(clip) << clip.error().message;
  auto down = GenerateSitDown(sk, p, kOptions);
  ASSERT_TRUE(down);
  const std::size_t n = down->frames.size();
  ASSERT_EQ(clip->frames.size(), 2 * n - 1);
  for (std::size_t i = 0; i < n; ++i) {
    for (int j = 0; j < kJointCount; ++j) {
      EXPECT_EQ(clip->frames[n - 1 + i].model.joint_positions[j], down->frames[i].model.joint_positions[j]);
    }
  }
}

TEST(Sequence, APostureThatDoesNotFollowNamesTheMissingMotion) {
  const Skeleton sk = test::PresetSkeleton("adult-male");
  const std::vector<SequenceStep> steps = {{"stand-up", {}, "seq.json: sequence[0]"}, {"rise", {}, "seq.json: sequence[1]"}};
  auto clip = GenerateSequence(sk, steps, kOptions);
  ASSERT_FALSE(clip);
  EXPECT_EQ(clip.error().message,
            "seq.json: sequence[1]: 'rise' starts squatting but 'stand-up' before it ends standing; insert 'squat' between them");
  const std::vector<SequenceStep> seated = {{"sit-down", {}, "a"}, {"squat", {}, "b"}};
  clip = GenerateSequence(sk, seated, kOptions);
  ASSERT_FALSE(clip);
  EXPECT_EQ(clip.error().message, "b: 'squat' starts standing but 'sit-down' before it ends seated; insert 'stand-up' between them");
}

TEST(Sequence, ErrorsNameTheStep) {
  const Skeleton sk = test::PresetSkeleton("adult-male");
  std::vector<SequenceStep> steps = {{"squat", {}, "a"}, {"moonwalk", {}, "b"}};
  auto clip = GenerateSequence(sk, steps, kOptions);
  ASSERT_FALSE(clip);
  EXPECT_EQ(clip.error().message, "b: unknown motion 'moonwalk' (motions: stand-up, sit-down, squat, rise)");
  steps = {{"squat", {{"hip_height", "0.5"}}, "a"}, {"rise", {{"hip_height", "0.4"}}, "b"}};
  clip = GenerateSequence(sk, steps, kOptions);
  ASSERT_FALSE(clip);
  EXPECT_EQ(clip.error().message, "b: 'rise' does not start where 'squat' ends: humanoid_root jumps 0.1025 m");
  steps = {{"squat", {{"hip_height", "5"}}, "a"}};
  clip = GenerateSequence(sk, steps, kOptions);
  ASSERT_FALSE(clip);
  EXPECT_EQ(clip.error().message, "a: squat: hip_height = 5 m is outside [0.1, 1.5] m");
  EXPECT_FALSE(GenerateSequence(sk, {}, kOptions));
}

}  // namespace
}  // namespace imhap
