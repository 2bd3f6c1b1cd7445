#include "imhap/motion/stand_up.h"

#include <gtest/gtest.h>

#include "fixture.h"
#include "imhap/core/rom.h"
#include "motion_checks.h"

namespace imhap {
namespace {

using test::PresetSkeleton;
using test::Uniform;

const GenerateOptions kOptions{60.0};

double TrunkLean(const ClipFrame& f) {
  return RadiansToDegrees(PitchOf(f.pose.rotations[Index(Joint::kHumanoidRoot)]) +
                          PitchOf(f.pose.rotations[Index(Joint::kVl5)]));
}

const ClipFrame& KeyframeFrame(const Clip& clip, const std::string& name) {
  for (const Keyframe& k : clip.keyframes) {
    if (k.name == name) return clip.frames.at(k.frame);
  }
  ADD_FAILURE() << "no keyframe " << name;
  return clip.frames.front();
}

TEST(StandUp, DefaultsWorkForEveryPreset) {
  for (const std::string& name : test::PresetNames()) {
    auto clip = GenerateStandUp(PresetSkeleton(name), StandUpParams{}, kOptions);
    ASSERT_TRUE(clip) << name << ": " << clip.error().message;
    test::ExpectValidClip(*clip, name);
  }
}

TEST(StandUp, HasThePapersFourKeyframesAndThreePhases) {
  auto clip = GenerateStandUp(PresetSkeleton("adult-male"), StandUpParams{}, kOptions);
  ASSERT_TRUE(clip);
  ASSERT_EQ(clip->keyframes.size(), 4u);
  EXPECT_EQ(clip->keyframes[0].name, "K1");
  EXPECT_EQ(clip->keyframes[0].frame, 0);
  EXPECT_EQ(clip->keyframes[1].name, "K2");
  EXPECT_EQ(clip->keyframes[2].name, "K3");
  EXPECT_EQ(clip->keyframes[3].name, "K4");
  EXPECT_EQ(clip->keyframes[3].frame, 120);
  EXPECT_EQ(clip->frames.size(), 121u);
  EXPECT_EQ(clip->motions[0].phases.size(), 3u);
  EXPECT_TRUE(clip->motions[0].quasi_static);
}

TEST(StandUp, KeyframesMatchTheirDefinitions) {
  const Skeleton sk = PresetSkeleton("adult-male");
  StandUpParams p;
  auto clip = GenerateStandUp(sk, p, kOptions);
  ASSERT_TRUE(clip);
  const ClipFrame& k1 = KeyframeFrame(*clip, "K1");
  const ClipFrame& k2 = KeyframeFrame(*clip, "K2");
  const ClipFrame& k3 = KeyframeFrame(*clip, "K3");
  const ClipFrame& k4 = KeyframeFrame(*clip, "K4");
  const Vec3 heel = k1.model.site_positions[Index(Site::kLHeel)];
  const Vec3 toe = k1.model.site_positions[Index(Site::kLToeTip)];
  // K1: sitting bones on the seat, trunk upright
  EXPECT_NEAR(k1.model.site_positions[Index(Site::kLIschialTuberosity)].y(), p.chair_height, 1e-9);
  EXPECT_TRUE(HasContact(k1, Site::kLIschialTuberosity));
  EXPECT_NEAR(TrunkLean(k1), 0.0, 1e-9);
  EXPECT_NEAR(clip->chairs.at(0).seat_front.z() - k1.model.joint_positions[Index(Joint::kLHip)].z(), p.sitting_depth, 1e-9);
  // K1 to K2: the sitting bones stay on the seat while the pelvis slides and tilts; then leave it
  for (int f = 0; f <= clip->keyframes[1].frame; ++f) {
    for (Site s : {Site::kLIschialTuberosity, Site::kRIschialTuberosity}) {
      EXPECT_NEAR(clip->frames[f].model.site_positions[Index(s)].y(), p.chair_height, 1e-9) << f;
      EXPECT_TRUE(HasContact(clip->frames[f], s)) << f;
    }
  }
  EXPECT_GT(clip->frames[clip->keyframes[1].frame + 1].model.site_positions[Index(Site::kLIschialTuberosity)].y(),
            p.chair_height);
  // K2: CoM over the heel (the paper), trunk leaning forward
  EXPECT_NEAR(k2.com.z(), heel.z(), 1e-6);
  EXPECT_GT(TrunkLean(k2), 20.0);
  // K3: CoM over the K3 target, off the seat
  EXPECT_NEAR(k3.com.z(), heel.z() + p.k3_com_target * (toe.z() - heel.z()), 1e-6);
  EXPECT_FALSE(HasContact(k3, Site::kLIschialTuberosity));
  EXPECT_GT(k3.model.joint_positions[Index(Joint::kLHip)].y(), k2.model.joint_positions[Index(Joint::kLHip)].y());
  // K4: the rest pose
  ModelPose rest;
  ForwardKinematics(sk, Pose::Rest(sk), &rest);
  for (int j = 0; j < kJointCount; ++j) IMHAP_EXPECT_VEC_NEAR(k4.model.joint_positions[j], rest.joint_positions[j], 1e-9);
}

TEST(StandUp, RandomSweepOverEveryPreset) {
  auto rng = test::Rng(21);
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = PresetSkeleton(name);
    const double h = sk.stature;
    int generated = 0;
    for (int trial = 0; trial < 30; ++trial) {
      StandUpParams p;
      p.chair_height = Uniform(rng, 0.245, 0.31) * h;
      p.sitting_depth = Uniform(rng, 0.05, 0.09) * h;
      p.shank_angle = Uniform(rng, 0.0, 10.0);
      p.pelvis_advance = Uniform(rng, 0.0, 0.04) * h;
      p.k2_com_target = Uniform(rng, 0.0, 0.15);
      p.k3_com_target = Uniform(rng, 0.5, 0.8);
      p.arm_raise = Uniform(rng, 60.0, 100.0);
      p.duration = Uniform(rng, 1.0, 3.0);
      p.easing = static_cast<Easing>(trial % 4);
      auto clip = GenerateStandUp(sk, p, kOptions);
      if (!clip) {
        // an impossible combination must say so, with a range that works
        EXPECT_EQ(clip.error().code, ErrorCode::kInfeasible) << clip.error().message;
        EXPECT_EQ(clip.error().message.rfind("stand-up: ", 0), 0u);
        EXPECT_NE(clip.error().message.find("works for this body"), std::string::npos) << clip.error().message;
        continue;
      }
      ++generated;
      const std::string label = name + " trial " + std::to_string(trial);
      test::ExpectValidClip(*clip, label);
      // smooth within each phase; with linear timing the velocity changes at the keyframes
      std::vector<int> kinks;
      if (p.easing != Easing::kEaseInOut) {
        for (const Keyframe& k : clip->keyframes) kinks.push_back(k.frame);
      }
      // (a second difference scales with 1 / duration^2)
      EXPECT_LT(test::MaxSecondDifference(*clip, kinks), 0.012 * std::pow(2.0 / p.duration, 2)) << label;
    }
    EXPECT_GE(generated, 20) << name;
  }
}

TEST(StandUp, SitDownIsStandUpReversedFrameForFrame) {
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = PresetSkeleton(name);
    StandUpParams p;
    p.easing = Easing::kEaseInOut;
    auto up = GenerateStandUp(sk, p, kOptions);
    auto down = GenerateSitDown(sk, p, kOptions);
    ASSERT_TRUE(up && down);
    test::ExpectExactReverse(*up, *down);
    EXPECT_EQ(down->keyframes.front().name, "K4");
    EXPECT_EQ(down->keyframes.back().name, "K1");
    EXPECT_EQ(down->motions[0].motion, "sit-down");
    test::ExpectValidClip(*down, name);
  }
}

TEST(StandUp, AHeavierPelvisLeansFurtherForward) {
  // the paper's Fig. 11(c): the body must lean further to bring the CoM over the feet; past the
  // comfortable lean (60 deg) the pelvis slides further forward on the seat instead
  auto light = *MakePresetBody("adult-female");
  auto heavy = light;
  ASSERT_TRUE(SetBodyValue(&heavy, "pelvis.mass", 1.5 * light.segments[Index(Joint::kSacroiliac)].mass));
  const Skeleton light_body = *BuildSkeleton(light), heavy_body = *BuildSkeleton(heavy);
  StandUpParams p;
  p.chair_height = 0.55;
  auto a = GenerateStandUp(light_body, p, kOptions);
  auto b = GenerateStandUp(heavy_body, p, kOptions);
  ASSERT_TRUE(a) << a.error().message;
  ASSERT_TRUE(b) << b.error().message;
  EXPECT_GT(TrunkLean(KeyframeFrame(*b, "K2")), TrunkLean(KeyframeFrame(*a, "K2")) + 5.0);
  test::ExpectValidClip(*b, "heavy pelvis");
  p.chair_height = 0.45;
  a = GenerateStandUp(light_body, p, kOptions);
  b = GenerateStandUp(heavy_body, p, kOptions);
  ASSERT_TRUE(a && b);
  EXPECT_NEAR(TrunkLean(KeyframeFrame(*b, "K2")), 60.0, 1e-6);
  EXPECT_GT(KeyframeFrame(*b, "K2").model.joint_positions[Index(Joint::kLHip)].z(),
            KeyframeFrame(*a, "K2").model.joint_positions[Index(Joint::kLHip)].z() + 0.01);
  test::ExpectValidClip(*b, "heavy pelvis, low chair");
}

TEST(StandUp, ALongerSpineAndArmsStillBalance) {
  // the paper's Fig. 11(d)
  auto body = *MakePresetBody("adult-male");
  ASSERT_TRUE(SetBodyValue(&body, "l5.length", 0.75));
  ASSERT_TRUE(SetBodyValue(&body, "upperarm.length", 0.42));
  ASSERT_TRUE(SetBodyValue(&body, "forearm.length", 0.36));
  auto clip = GenerateStandUp(*BuildSkeleton(body), StandUpParams{}, kOptions);
  ASSERT_TRUE(clip) << clip.error().message;
  test::ExpectValidClip(*clip, "long spine");
}

TEST(StandUp, AChairAboveTheStandingHipIsRejected) {
  StandUpParams p;
  p.chair_height = 1.0;
  auto clip = GenerateStandUp(PresetSkeleton("adult-male"), p, kOptions);
  ASSERT_FALSE(clip);
  EXPECT_EQ(clip.error().code, ErrorCode::kInfeasible);
  EXPECT_EQ(clip.error().message,
            "stand-up: chair_height = 1 m is too high for this body: the seated thighs would slope 90 deg "
            "(at most 45); with shank_angle 5 deg chair_height must be within [0.108, 0.715] m");
}

TEST(StandUp, ASittingDepthThatPutsThePelvisOffTheSeatIsRejected) {
  StandUpParams p;
  p.sitting_depth = 0.45;
  auto clip = GenerateStandUp(PresetSkeleton("adult-male"), p, kOptions);
  ASSERT_FALSE(clip);
  EXPECT_NE(clip.error().message.find("sitting_depth = 0.45 m puts the seat's front edge under the knees"), std::string::npos)
      << clip.error().message;
  EXPECT_NE(clip.error().message.find("sitting_depth must be within [0.02, "), std::string::npos);
  p = StandUpParams{};
  p.pelvis_advance = 0.2;
  clip = GenerateStandUp(PresetSkeleton("adult-male"), p, kOptions);
  ASSERT_FALSE(clip);
  EXPECT_NE(clip.error().message.find("pelvis_advance = 0.2 m would slide the pelvis off the seat (sitting_depth 0.12 m); "
                                      "pelvis_advance must be within [0, 0.110] m"),
            std::string::npos)
      << clip.error().message;
}

TEST(StandUp, AnUnreachableCentreOfMassTargetIsRejected) {
  auto body = *MakePresetBody("adult-female");
  ASSERT_TRUE(SetBodyValue(&body, "pelvis.mass", 60.0));
  auto clip = GenerateStandUp(*BuildSkeleton(body), StandUpParams{}, kOptions);
  ASSERT_FALSE(clip);
  EXPECT_EQ(clip.error().code, ErrorCode::kInfeasible);
  EXPECT_NE(clip.error().message.find("the centre of mass cannot reach the K2 target (k2_com_target = 0) while seated"),
            std::string::npos)
      << clip.error().message;
  EXPECT_NE(clip.error().message.find("standing up needs momentum"), std::string::npos);
  EXPECT_NE(clip.error().message.find("chair_height"), std::string::npos);
}

TEST(StandUp, OutOfRangeValuesAreRejectedThroughTheTypedApiToo) {
  StandUpParams p;
  p.k3_com_target = 1.5;
  auto clip = GenerateStandUp(PresetSkeleton("adult-male"), p, kOptions);
  ASSERT_FALSE(clip);
  EXPECT_EQ(clip.error().message, "stand-up: k3_com_target = 1.5 is outside [0, 1]");
}

}  // namespace
}  // namespace imhap
