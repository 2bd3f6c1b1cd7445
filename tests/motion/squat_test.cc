#include "imhap/motion/squat.h"

#include <gtest/gtest.h>

#include "fixture.h"
#include "imhap/core/quality.h"
#include "motion_checks.h"

namespace imhap {
namespace {

using test::PresetSkeleton;
using test::Uniform;

const GenerateOptions kOptions{60.0};

double StandingHip(const Skeleton& sk) {
  ModelPose m;
  ForwardKinematics(sk, Pose::Rest(sk), &m);
  return m.joint_positions[Index(Joint::kLHip)].y();
}

// lowest hip height the squat accepts for a body (by bisection on the generator itself)
double LowestHip(const Skeleton& sk, SquatParams p) {
  double lo = 0.1, hi = StandingHip(sk) - 0.02;
  for (int i = 0; i < 30; ++i) {
    p.hip_height = 0.5 * (lo + hi);
    (GenerateSquat(sk, p, kOptions) ? hi : lo) = p.hip_height;
  }
  return hi;
}

TEST(Squat, ReachesTheHipHeightWithTheCentreOfMassOverTheFeet) {
  auto rng = test::Rng(31);
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = PresetSkeleton(name);
    // the lowest balanced squat with the heels down is below thighs-parallel
    EXPECT_LT(LowestHip(sk, SquatParams{}), 0.27 * sk.stature) << name;
    int generated = 0;
    for (int trial = 0; trial < 25; ++trial) {
      SquatParams p;
      p.ankle_dorsiflexion = trial < 5 ? 20.0 : Uniform(rng, 10.0, 20.0);
      p.arm_flexion = trial < 5 ? 90.0 : Uniform(rng, 40.0, 110.0);
      const double lowest = LowestHip(sk, p);
      if (lowest > StandingHip(sk) - 0.03) continue;
      p.hip_height = Uniform(rng, lowest + 0.005, StandingHip(sk) - 0.02);
      p.duration = Uniform(rng, 0.8, 2.5);
      p.easing = static_cast<Easing>(trial % 4);
      auto clip = GenerateSquat(sk, p, kOptions);
      if (!clip) {
        // the heights that work need not be one interval when the arms and ankles are varied
        EXPECT_EQ(clip.error().code, ErrorCode::kInfeasible) << clip.error().message;
        EXPECT_NE(clip.error().message.find("hip_height"), std::string::npos) << clip.error().message;
        continue;
      }
      ++generated;
      const std::string label = name + " hip_height " + std::to_string(p.hip_height);
      test::ExpectValidClip(*clip, label);
      // smooth at 60 fps: no point's per-frame step changes by 1.2 cm from one frame to
      // the next (a joint that jumps fails this by far); linear timing starts and stops abruptly
      std::vector<int> kinks;
      if (p.easing != Easing::kEaseInOut) kinks = {0, int(clip->frames.size()) - 1};
      // (a second difference scales with 1 / duration^2)
      EXPECT_LT(test::MaxSecondDifference(*clip, kinks), 0.012 * std::pow(1.5 / p.duration, 2)) << label;
      const ClipFrame& bottom = clip->frames.back();
      EXPECT_NEAR(bottom.model.joint_positions[Index(Joint::kLHip)].y(), p.hip_height, 1e-3) << label;
      EXPECT_NEAR(bottom.model.joint_positions[Index(Joint::kRHip)].y(), p.hip_height, 1e-3) << label;
      // every frame: the CoM's ground projection inside the foot support
      for (const ClipFrame& f : clip->frames) {
        EXPECT_LE(SupportDistance(sk, f, Vec2(f.com.x(), f.com.z())), 1e-3) << label << " t " << f.time;
      }
      // the arms swing forward to keep the balance
      EXPECT_GT(bottom.model.site_positions[Index(Site::kLHandTip)].z(), bottom.model.joint_positions[Index(Joint::kLShoulder)].z());
      // the CoM ends 35 % of the way from heel to toe, or where it stands for the deepest squats
      const double heel = bottom.model.site_positions[Index(Site::kLHeel)].z(), toe = bottom.model.site_positions[Index(Site::kLToeTip)].z();
      const double standing = clip->frames.front().com.z();
      EXPECT_TRUE(std::abs(bottom.com.z() - (heel + 0.35 * (toe - heel))) < 1e-6 || std::abs(bottom.com.z() - standing) < 1e-6)
          << label << ": " << bottom.com.z();
    }
    EXPECT_GE(generated, 15) << name;
  }
}

TEST(Squat, HasThePapersTwoKeyframes) {
  auto clip = GenerateSquat(PresetSkeleton("child"), SquatParams{.hip_height = 0.40}, kOptions);
  ASSERT_TRUE(clip) << clip.error().message;
  ASSERT_EQ(clip->keyframes.size(), 2u);
  EXPECT_EQ(clip->keyframes[0].name, "K1");
  EXPECT_EQ(clip->keyframes[1].name, "K2");
  EXPECT_EQ(clip->keyframes[1].frame, int(clip->frames.size()) - 1);
  EXPECT_EQ(clip->frames.size(), 91u);
}

TEST(Squat, RiseIsTheSquatReversedFrameForFrame) {
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = PresetSkeleton(name);
    const SquatParams p{.hip_height = 0.3 * sk.stature, .easing = Easing::kEaseInOut};
    auto down = GenerateSquat(sk, p, kOptions);
    auto up = GenerateRise(sk, p, kOptions);
    ASSERT_TRUE(down && up) << name;
    test::ExpectExactReverse(*down, *up);
    EXPECT_EQ(up->motions[0].motion, "rise");
    EXPECT_EQ(up->keyframes.front().name, "K2");
  }
}

TEST(Squat, TooDeepForHeelsDownIsRejectedSayingWhy) {
  auto clip = GenerateSquat(PresetSkeleton("adult-male"), SquatParams{.hip_height = 0.20}, kOptions);
  ASSERT_FALSE(clip);
  EXPECT_EQ(clip.error().code, ErrorCode::kInfeasible);
  const std::string& m = clip.error().message;
  EXPECT_EQ(m.rfind("squat: hip_height = 0.2 m", 0), 0u) << m;
  EXPECT_NE(m.find("which is not implemented"), std::string::npos) << m;
  EXPECT_NE(m.find("for this body hip_height must be within ["), std::string::npos) << m;
}

TEST(Squat, AHipHeightAboveStandingIsRejected) {
  auto clip = GenerateSquat(PresetSkeleton("adult-male"), SquatParams{.hip_height = 1.2}, kOptions);
  ASSERT_FALSE(clip);
  EXPECT_NE(clip.error().message.find("hip_height = 1.2 m is not below the standing hip height of 0.927 m"), std::string::npos)
      << clip.error().message;
}

}  // namespace
}  // namespace imhap
