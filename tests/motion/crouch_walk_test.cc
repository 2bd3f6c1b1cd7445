#include "imhap/motion/crouch_walk.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fixture.h"
#include "imhap/motion/squat.h"
#include "motion_checks.h"

namespace imhap {
namespace {

using test::PresetSkeleton;
using test::Uniform;

const GenerateOptions kOptions{60.0};

Vec3 HipCentre(const ClipFrame& f) {
  return 0.5 * (f.model.joint_positions[Index(Joint::kLHip)] + f.model.joint_positions[Index(Joint::kRHip)]);
}

double LowestPoint(const ClipFrame& f, int side) {
  const Site heel = side == 0 ? Site::kLHeel : Site::kRHeel, toe = side == 0 ? Site::kLToeTip : Site::kRToeTip;
  const Joint ball = side == 0 ? Joint::kLMetatarsophalangeal : Joint::kRMetatarsophalangeal;
  return std::min({f.model.site_positions[Index(heel)].y(), f.model.site_positions[Index(toe)].y(),
                   f.model.joint_positions[Index(ball)].y()});
}

std::uint32_t FootBits(int side) {
  return side == 0 ? ContactBit(Site::kLHeel) | ContactBit(Site::kLToeTip)
                   : ContactBit(Site::kRHeel) | ContactBit(Site::kRToeTip);
}

CrouchWalkParams RandomCrouch(std::mt19937_64& rng, const Skeleton& sk) {
  CrouchWalkParams p;
  p.steps = int(Uniform(rng, 1, 5.99));
  p.hip_height = Uniform(rng, 0.28, 0.44) * sk.stature;
  // the deeper the crouch, the shorter the steps the knees allow
  p.step_length = Uniform(rng, 0.12, p.hip_height < 0.33 * sk.stature ? 0.17 : 0.25) * sk.stature;
  p.foot_lift = Uniform(rng, 0.02, 0.10);
  p.foot_shape = Uniform(rng, 0.0, 0.5);
  p.hip_bob = Uniform(rng, 0.0, 0.02);
  p.cadence = Uniform(rng, 60, 120);
  p.lead = int(Uniform(rng, 0, 1.99));
  return p;
}

TEST(CrouchWalk, StartsAndEndsInTheSquatAndKeepsTheHipsOnTheirCurve) {
  auto rng = test::Rng(401);
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = PresetSkeleton(name);
    for (int trial = 0; trial < 10; ++trial) {
      const CrouchWalkParams p = RandomCrouch(rng, sk);
      const std::string label = name + " hip " + std::to_string(p.hip_height) + " S " + std::to_string(p.step_length);
      auto clip = GenerateCrouchWalk(sk, p, kOptions);
      ASSERT_TRUE(clip.has_value()) << label << ": " << clip.error().message;
      test::ExpectValidClip(*clip, label);
      // the squat at the same depth ends exactly where the crouch walk starts, and the crouch walk
      // ends in the same squat steps * step_length further on
      SquatParams sp;
      sp.hip_height = p.hip_height;
      auto squat = GenerateSquat(sk, sp, kOptions);
      ASSERT_TRUE(squat.has_value()) << squat.error().message;
      const ClipFrame& bottom = squat->frames.back();
      for (int j = 0; j < kJointCount; ++j) {
        EXPECT_NEAR((clip->frames.front().model.joint_positions[j] - bottom.model.joint_positions[j]).norm(), 0.0, 1e-9) << label;
        const Vec3 moved = bottom.model.joint_positions[j] + Vec3(0, 0, p.steps * p.step_length);
        EXPECT_NEAR((clip->frames.back().model.joint_positions[j] - moved).norm(), 0.0, 1e-9) << label << " " << kJointNames[j];
      }
      EXPECT_NEAR(clip->motions[0].end_position.z(), p.steps * p.step_length, 1e-12);
      // per step: the hips on their Bezier curve (evenly spaced controls in z, so the height is
      // the start height + 4 hip_bob s (1 - s) with s the fraction of the way), at constant
      // speed; the swinging foot off the floor in between, the stance foot down throughout
      std::vector<int> bounds = {0};
      for (const Keyframe& k : clip->keyframes) {
        if (k.frame > 0) bounds.push_back(k.frame);
      }
      ASSERT_EQ(int(bounds.size()), p.steps + 2) << label;
      for (std::size_t s = 0; s + 1 < bounds.size(); ++s) {
        const int a = bounds[s], b = bounds[s + 1];
        const Vec3 h0 = HipCentre(clip->frames[a]), h1 = HipCentre(clip->frames[b]);
        EXPECT_NEAR(h0.y(), h1.y(), 1e-9);
        const int swing = (s % 2 == 0) ? p.lead : 1 - p.lead, stance = 1 - swing;
        const double step0 = (HipCentre(clip->frames[a + 2]) - HipCentre(clip->frames[a + 1])).norm();
        const bool constant = s > 0 && s + 2 < bounds.size();  // the half steps at the ends ease in and out
        for (int f = a + 1; f < b; ++f) {
          const ClipFrame& fr = clip->frames[f];
          const Vec3 h = HipCentre(fr);
          const double u = (h.z() - h0.z()) / (h1.z() - h0.z());
          EXPECT_NEAR(h.y(), h0.y() + 4.0 * p.hip_bob * u * (1.0 - u), 1e-6) << label << " frame " << f;
          if (constant) {
            EXPECT_NEAR((HipCentre(clip->frames[f + 1]) - h).norm() / step0, 1.0, 0.01) << label << " frame " << f;
          }
          EXPECT_GT(LowestPoint(fr, swing), 1e-9) << label << " frame " << f;
          EXPECT_EQ(fr.contacts & FootBits(swing), 0u) << label << " frame " << f;
          EXPECT_NE(fr.contacts & FootBits(stance), 0u) << label << " frame " << f;
          EXPECT_NEAR(LowestPoint(fr, stance), 0.0, 1e-6) << label << " frame " << f;
        }
        EXPECT_EQ(clip->frames[b].contacts & FootBits(swing), FootBits(swing)) << label;  // lands flat
      }
    }
  }
}

TEST(CrouchWalk, RejectsWhatCannotBeDoneNamingWhatWorks) {
  const Skeleton sk = PresetSkeleton("adult-male");
  CrouchWalkParams p;
  p.step_length = 1.1;
  auto long_step = GenerateCrouchWalk(sk, p, kOptions);
  ASSERT_FALSE(long_step);
  EXPECT_NE(long_step.error().message.find("step_length works within [0.05, "), std::string::npos) << long_step.error().message;
  p = CrouchWalkParams{};
  p.hip_height = 0.2;  // deeper than the heels-down squat goes
  auto deep = GenerateCrouchWalk(sk, p, kOptions);
  ASSERT_FALSE(deep);
  EXPECT_NE(deep.error().message.find("crouch-walk: the crouch is the squat's bottom, and hip_height = 0.2 m"), std::string::npos)
      << deep.error().message;
  p = CrouchWalkParams{};
  p.hip_height = 0.40;  // the squat works, but a long step needs the rear knee bent beyond its range
  auto tight = GenerateCrouchWalk(sk, p, kOptions);
  ASSERT_FALSE(tight);
  EXPECT_NE(tight.error().message.find("knee flexion"), std::string::npos) << tight.error().message;
  EXPECT_NE(tight.error().message.find("step_length works within [0.05, "), std::string::npos) << tight.error().message;
  p.hip_height = 0.30;
  auto deeper = GenerateCrouchWalk(sk, p, kOptions);
  ASSERT_FALSE(deeper);
  EXPECT_NE(deeper.error().message.find("hip_height"), std::string::npos) << deeper.error().message;
  p = CrouchWalkParams{};
  p.steps = -1;
  auto none = GenerateCrouchWalk(sk, p, kOptions);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("steps = -1 is outside [1, 200]"), std::string::npos) << none.error().message;
}

}  // namespace
}  // namespace imhap
