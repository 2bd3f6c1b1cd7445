#include "imhap/motion/sequence.h"

#include <gtest/gtest.h>

#include <cmath>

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
  p.easing = Easing::kEaseInOut;  // a sequence's default, so that it starts and ends at rest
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
            "seq.json: sequence[1]: 'rise' starts squatting but 'stand-up' before it ends standing; insert 'squat' between "
            "them (or let the sequence insert it: insert_transitions)");
  const std::vector<SequenceStep> seated = {{"sit-down", {}, "a"}, {"squat", {}, "b"}};
  clip = GenerateSequence(sk, seated, kOptions);
  ASSERT_FALSE(clip);
  EXPECT_EQ(clip.error().message,
            "b: 'squat' starts standing but 'sit-down' before it ends seated; insert 'stand-up' between them (or let the "
            "sequence insert it: insert_transitions)");
  const std::vector<SequenceStep> low = {{"walk", {}, "a"}, {"crouch-walk", {}, "b"}};
  clip = GenerateSequence(sk, low, kOptions);
  ASSERT_FALSE(clip);
  EXPECT_EQ(clip.error().message,
            "b: 'crouch-walk' starts squatting but 'walk' before it ends standing; insert 'squat' between them (or let the "
            "sequence insert it: insert_transitions)");
}

TEST(Sequence, ErrorsNameTheStep) {
  const Skeleton sk = test::PresetSkeleton("adult-male");
  std::vector<SequenceStep> steps = {{"squat", {}, "a"}, {"moonwalk", {}, "b"}};
  auto clip = GenerateSequence(sk, steps, kOptions);
  ASSERT_FALSE(clip);
  EXPECT_EQ(clip.error().message, "b: unknown motion 'moonwalk' (motions: stand-up, sit-down, squat, rise, walk, crouch-walk, turn, crouch-turn)");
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

// largest change of any joint's per-frame step from one frame to the next at the frames listed,
// and over all other frames not next to one of `skip`
struct VelocityJumps {
  double at = 0.0, elsewhere = 0.0;
};
VelocityJumps Jumps(const Clip& clip, const std::vector<int>& at, const std::vector<int>& skip) {
  VelocityJumps out;
  for (std::size_t f = 1; f + 1 < clip.frames.size(); ++f) {
    double worst = 0.0;
    for (int j = 0; j < kJointCount; ++j) {
      const Vec3 before = clip.frames[f].model.joint_positions[j] - clip.frames[f - 1].model.joint_positions[j];
      const Vec3 after = clip.frames[f + 1].model.joint_positions[j] - clip.frames[f].model.joint_positions[j];
      worst = std::max(worst, (after - before).norm());
    }
    if (std::find(at.begin(), at.end(), int(f)) != at.end()) {
      out.at = std::max(out.at, worst);
    } else if (std::none_of(skip.begin(), skip.end(), [&](int k) { return std::abs(k - int(f)) <= 1; })) {
      out.elsewhere = std::max(out.elsewhere, worst);
    }
  }
  return out;
}

TEST(Sequence, TheFig15ChainIsPlacedOnTheFloorAndJoinsSmoothly) {
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = test::PresetSkeleton(name);
    const double S = 0.35 * sk.stature;  // a normal step for the body
    const std::vector<SequenceStep> steps = {{"stand-up", {}, "s[0]"},
                                             {"walk", {{"steps", "4"}, {"step_length", std::to_string(S)}}, "s[1]"},
                                             {"squat", {{"hip_height", std::to_string(0.28 * sk.stature)}}, "s[2]"},
                                             {"crouch-walk", {{"steps", "4"}, {"step_length", std::to_string(0.2 * sk.stature)}}, "s[3]"},
                                             {"rise", {}, "s[4]"}};
    auto clip = GenerateSequence(sk, steps, kOptions);
    ASSERT_TRUE(clip) << name << ": " << clip.error().message;
    ASSERT_EQ(clip->motions.size(), 5u);
    test::ExpectValidClip(*clip, name);
    // each motion starts where the one before left the character: the walk 4 S on, the squat
    // there, the crouch walk 4 steps further
    EXPECT_NEAR(clip->motions[1].end_position.z(), 4 * S, 1e-9);
    EXPECT_NEAR(clip->motions[2].end_position.z(), 4 * S, 1e-9);
    EXPECT_NEAR(clip->motions[3].end_position.z(), 4 * S + 0.8 * sk.stature, 1e-9);
    EXPECT_NEAR(clip->frames.back().pose.root_translation.z(), 4 * S + 0.8 * sk.stature, 1e-9);
    // the crouch walk carried the squat's depth, the rise the crouch walk's
    EXPECT_NEAR(clip->motions[3].parameters[2].value, 0.28 * sk.stature, 1e-9);
    EXPECT_NEAR(clip->motions[4].parameters[0].value, 0.28 * sk.stature, 1e-9);
    // where motions meet, joint velocities change no more than between ordinary frames
    std::vector<int> joins, keys;
    for (std::size_t m = 1; m < clip->motions.size(); ++m) joins.push_back(clip->motions[m].first_frame);
    for (const Keyframe& k : clip->keyframes) keys.push_back(k.frame);
    const VelocityJumps jumps = Jumps(*clip, joins, keys);
    EXPECT_LE(jumps.at, 0.25 * jumps.elsewhere) << name;
    EXPECT_LT(jumps.at, 0.01) << name;  // m per frame per frame at 60 fps
  }
}

TEST(Sequence, ATurnChangesTheHeadingOfWhatFollows) {
  const Skeleton sk = test::PresetSkeleton("adult-male");
  const std::vector<SequenceStep> steps = {{"walk", {{"steps", "2"}, {"step_length", "0.6"}}, "a"},
                                           {"turn", {{"angle", "90"}}, "b"},
                                           {"walk", {{"steps", "3"}, {"step_length", "0.5"}}, "c"},
                                           {"turn", {{"angle", "-45"}}, "d"},
                                           {"walk", {{"steps", "1"}, {"step_length", "0.5"}}, "e"}};
  auto clip = GenerateSequence(sk, steps, kOptions);
  ASSERT_TRUE(clip) << clip.error().message;
  test::ExpectValidClip(*clip, "turns");
  // 1.2 m along +Z, a left turn (to +X), 1.5 m along +X, then 45 deg right: 0.5 m diagonally
  const Vec3 expected = Vec3(1.5, 0, 1.2) + 0.5 * Vec3(std::sin(kPi / 4), 0, std::cos(kPi / 4));
  EXPECT_NEAR((clip->motions.back().end_position - expected).norm(), 0.0, 1e-9);
  EXPECT_NEAR(clip->motions.back().end_heading, kPi / 4, 1e-12);
  ModelPose rest;
  ForwardKinematics(sk, Pose::Rest(sk), &rest);
  const Quat heading = YawRotation(kPi / 4);
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_NEAR((clip->frames.back().model.joint_positions[j] - (heading * rest.joint_positions[j] + expected)).norm(), 0.0, 1e-7);
  }
  // the second walk leads with the foot the turn left free, the first walk's lead otherwise
  EXPECT_EQ(clip->motions[1].parameters.back().choice, "auto");  // a left turn leads with the left foot
  EXPECT_EQ(clip->motions[1].next_lead, "left");
  EXPECT_EQ(clip->motions[2].parameters[7].choice, "left");
}

TEST(Sequence, PartsArePlacedAndTimedBeforeTheyAreJoined) {
  const Skeleton sk = test::PresetSkeleton("short-adult");
  const std::vector<SequenceStep> steps = {{"walk", {{"steps", "2"}, {"step_length", "0.5"}}, "a"},
                                           {"turn", {{"angle", "180"}}, "b"},
                                           {"walk", {{"steps", "2"}, {"step_length", "0.5"}}, "c"}};
  std::vector<double> micros;
  SequenceOptions timed;
  timed.part_microseconds = &micros;
  auto parts = GenerateSequenceParts(sk, steps, kOptions, timed);
  ASSERT_TRUE(parts) << parts.error().message;
  ASSERT_EQ(parts->size(), 3u);
  ASSERT_EQ(micros.size(), 3u);
  for (double m : micros) EXPECT_GT(m, 0.0);
  // each part starts where the one before it ends, to rounding
  for (std::size_t i = 1; i < parts->size(); ++i) {
    const ClipFrame& end = (*parts)[i - 1].frames.back();
    const ClipFrame& start = (*parts)[i].frames.front();
    for (int j = 0; j < kJointCount; ++j) {
      EXPECT_NEAR((end.model.joint_positions[j] - start.model.joint_positions[j]).norm(), 0.0, 1e-7) << i;
    }
  }
  // walking back after the half turn: the character ends where it started, facing -Z
  EXPECT_NEAR(parts->back().motions.back().end_position.norm(), 0.0, 1e-9);
  auto joined = GenerateSequence(sk, steps, kOptions);
  ASSERT_TRUE(joined);
  EXPECT_EQ(joined->frames.size(),
            (*parts)[0].frames.size() + (*parts)[1].frames.size() + (*parts)[2].frames.size() - 2);
  EXPECT_EQ(joined->frames.back().model.joint_positions[0], parts->back().frames.back().model.joint_positions[0]);
}

TEST(Sequence, AnInsertedRiseStartsAtTheDepthBeforeIt) {
  const Skeleton sk = test::PresetSkeleton("adult-male");
  SequenceOptions insert;
  insert.insert_transitions = true;
  const std::vector<SequenceStep> steps = {{"crouch-walk", {{"steps", "2"}, {"hip_height", "0.55"}}, "a"},
                                           {"squat", {{"hip_height", "0.7"}}, "b"}};
  auto clip = GenerateSequence(sk, steps, kOptions, insert);
  ASSERT_TRUE(clip) << clip.error().message;
  ASSERT_EQ(clip->motions.size(), 3u);
  EXPECT_EQ(clip->motions[1].motion, "rise");
  EXPECT_NEAR(clip->motions[1].parameters[0].value, 0.55, 1e-12);
  test::ExpectValidClip(*clip, "inserted rise");
}

TEST(Sequence, RejectsABadFrameRate) {
  const Skeleton sk = test::PresetSkeleton("adult-male");
  const std::vector<SequenceStep> steps = {{"walk", {}, "a"}};
  for (double fps : {0.0, 1e9, std::nan("")}) {
    auto clip = GenerateSequence(sk, steps, GenerateOptions{fps});
    ASSERT_FALSE(clip) << fps;
    EXPECT_NE(clip.error().message.find("is outside [1, 1000]"), std::string::npos) << clip.error().message;
  }
}

TEST(Sequence, InsertsTheMissingTransitionsWhenAsked) {
  const Skeleton sk = test::PresetSkeleton("adult-male");
  SequenceOptions insert;
  insert.insert_transitions = true;
  const std::vector<SequenceStep> steps = {{"walk", {{"steps", "2"}}, "a"},
                                           {"crouch-walk", {{"steps", "2"}, {"hip_height", "0.5"}}, "b"},
                                           {"sit-down", {}, "c"}};
  auto clip = GenerateSequence(sk, steps, kOptions, insert);
  ASSERT_TRUE(clip) << clip.error().message;
  std::vector<std::string> names;
  for (const MotionRecord& m : clip->motions) names.push_back(m.motion);
  EXPECT_EQ(names, (std::vector<std::string>{"walk", "squat", "crouch-walk", "rise", "sit-down"}));
  EXPECT_EQ(clip->motions[1].notes.back(), "inserted before b: 'crouch-walk' starts squatting but 'walk' before it ends standing");
  // the inserted squat goes to the depth the crouch walk asks for
  EXPECT_NEAR(clip->frames[clip->motions[2].first_frame].model.joint_positions[Index(Joint::kLHip)].y(), 0.5, 1e-9);
  test::ExpectValidClip(*clip, "inserted");
}

TEST(SequenceBuilder, JoinedModeGivesTheSameClipAsJoiningTheParts) {
  const Skeleton skeleton = test::PresetSkeleton("adult-female");
  const std::vector<SequenceStep> steps = {{"stand-up", {}, "a"},     {"turn", {{"angle", "-70"}}, "b"},
                                           {"walk", {{"steps", "3"}}, "c"}, {"squat", {{"hip_height", "0.5"}}, "d"},
                                           {"crouch-walk", {{"steps", "2"}}, "e"}, {"crouch-turn", {{"angle", "40"}}, "f"},
                                           {"rise", {}, "g"},          {"walk", {{"steps", "1"}}, "h"}};
  const Vec3 start(1.5, 0.0, -2.0);
  SequenceBuilder kept(skeleton, {60}, start, 0.7), joined(skeleton, {60}, start, 0.7, false);
  for (const SequenceStep& step : steps) {
    ASSERT_TRUE(kept.Add(step).has_value()) << step.where;
    ASSERT_TRUE(joined.Add(step).has_value()) << step.where;
    IMHAP_EXPECT_VEC_NEAR(joined.position(), kept.position(), 1e-12);
    EXPECT_NEAR(joined.heading(), kept.heading(), 1e-12);
  }
  auto a = kept.Join();
  auto b = joined.Join();
  ASSERT_TRUE(a.has_value() && b.has_value());
  ASSERT_EQ(a->frames.size(), b->frames.size());
  double worst = 0.0;
  for (std::size_t f = 0; f < a->frames.size(); ++f) {
    for (int j = 0; j < kJointCount; ++j) {
      worst = std::max(worst, (a->frames[f].model.joint_positions[j] - b->frames[f].model.joint_positions[j]).norm());
      worst = std::max(worst, a->frames[f].model.joint_orientations[j].angularDistance(b->frames[f].model.joint_orientations[j]));
    }
    EXPECT_EQ(a->frames[f].contacts, b->frames[f].contacts);
    EXPECT_EQ(a->frames[f].motion, b->frames[f].motion);
  }
  EXPECT_LT(worst, 1e-12);
  ASSERT_EQ(a->motions.size(), b->motions.size());
  for (std::size_t m = 0; m < a->motions.size(); ++m) {
    EXPECT_EQ(a->motions[m].first_frame, b->motions[m].first_frame);
    IMHAP_EXPECT_VEC_NEAR(a->motions[m].end_position, b->motions[m].end_position, 1e-12);
  }
  ASSERT_EQ(a->chairs.size(), b->chairs.size());
  IMHAP_EXPECT_VEC_NEAR(a->chairs[0].seat_front, b->chairs[0].seat_front, 1e-12);
}

}  // namespace
}  // namespace imhap
