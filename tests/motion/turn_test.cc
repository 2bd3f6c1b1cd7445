#include "imhap/motion/turn.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fixture.h"
#include "imhap/core/rom.h"
#include "motion_checks.h"

namespace imhap {
namespace {

using test::PresetSkeleton;
using test::Uniform;

const GenerateOptions kOptions{60.0};

TEST(Turn, EndsStandingOnTheSpotTurnedByTheAngle) {
  auto rng = test::Rng(501);
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = PresetSkeleton(name);
    ModelPose rest;
    ForwardKinematics(sk, Pose::Rest(sk), &rest);
    for (int trial = 0; trial < 8; ++trial) {
      TurnParams p;
      p.angle = Uniform(rng, -180, 180);
      p.max_step_angle = Uniform(rng, 25, 50);
      p.step_height = Uniform(rng, 0.01, 0.03);
      p.step_duration = Uniform(rng, 0.3, 0.8);
      p.lead = int(Uniform(rng, 0, 2.99));
      const std::string label = name + " angle " + std::to_string(p.angle);
      auto clip = GenerateTurn(sk, p, kOptions);
      ASSERT_TRUE(clip.has_value()) << label << ": " << clip.error().message;
      test::ExpectValidClip(*clip, label);
      // the end pose is the rest pose turned about the vertical through the point between the feet
      // (to 0.1 um: a straight leg solved by IK bends by ~1e-8 rad, see leg_ik.h)
      const Quat turn = YawRotation(DegreesToRadians(p.angle));
      for (int j = 0; j < kJointCount; ++j) {
        EXPECT_NEAR((clip->frames.front().model.joint_positions[j] - rest.joint_positions[j]).norm(), 0.0, 1e-7) << label;
        EXPECT_NEAR((clip->frames.back().model.joint_positions[j] - turn * rest.joint_positions[j]).norm(), 0.0, 1e-7)
            << label << " " << kJointNames[j];
      }
      EXPECT_NEAR(clip->motions[0].end_heading, DegreesToRadians(p.angle), 1e-12);
      EXPECT_EQ(clip->motions[0].end_position, Vec3::Zero());
      // feet take turns: at every frame at least one foot is flat on the floor; each steps
      // ceil(|angle| / max_step_angle) times
      const int parts = int(std::ceil(std::abs(p.angle) / p.max_step_angle - 1e-9));
      int downs[2] = {0, 0};
      for (const Keyframe& k : clip->keyframes) {
        if (k.name == "left down") ++downs[0];
        if (k.name == "right down") ++downs[1];
      }
      EXPECT_EQ(downs[0], parts) << label;
      EXPECT_EQ(downs[1], parts) << label;
      const std::uint32_t left = ContactBit(Site::kLHeel) | ContactBit(Site::kLToeTip);
      const std::uint32_t right = ContactBit(Site::kRHeel) | ContactBit(Site::kRToeTip);
      for (const ClipFrame& f : clip->frames) {
        EXPECT_TRUE((f.contacts & left) == left || (f.contacts & right) == right) << label << " t " << f.time;
      }
      // the first foot to lift is the lead: auto = the side of the turn
      const int lead = p.lead == 0 ? (p.angle >= 0 ? 0 : 1) : p.lead - 1;
      for (const ClipFrame& f : clip->frames) {
        if (f.contacts == (left | right)) continue;
        EXPECT_EQ(f.contacts, lead == 0 ? right : left) << label;
        break;
      }
    }
  }
}

TEST(Turn, APlantedFootDoesNotTurnWhileThePelvisDoes) {
  const Skeleton sk = PresetSkeleton("adult-male");
  TurnParams p;
  p.angle = 60;
  p.max_step_angle = 60;
  auto clip = GenerateTurn(sk, p, kOptions);
  ASSERT_TRUE(clip.has_value()) << clip.error().message;
  // while the left foot steps, the right stays where it was and the pelvis turns half as far
  for (const ClipFrame& f : clip->frames) {
    if (f.phase != 1) continue;
    const Quat right_foot = f.model.joint_orientations[Index(Joint::kRTalocrural)];
    EXPECT_NEAR(right_foot.angularDistance(Quat::Identity()), 0.0, 1e-9);
    const Quat left_foot = f.model.joint_orientations[Index(Joint::kLTalocrural)];
    const Quat pelvis = f.pose.rotations[Index(Joint::kHumanoidRoot)];
    // the pelvis faces the mean heading of the feet (the lifted foot may tip, about its own axis)
    const Vec3 forward = left_foot * Vec3::UnitZ();
    const double left_heading = std::atan2(forward.x(), forward.z());
    const Vec3 pf = pelvis * Vec3::UnitZ();
    EXPECT_NEAR(std::atan2(pf.x(), pf.z()), 0.5 * left_heading, 1e-9);
  }
}

TEST(Turn, RejectsWhatCannotBeDone) {
  const Skeleton sk = PresetSkeleton("adult-male");
  TurnParams p;
  p.angle = 200;
  auto wide = GenerateTurn(sk, p, kOptions);
  ASSERT_FALSE(wide);
  EXPECT_EQ(wide.error().message, "turn: angle = 200 deg is outside [-180, 180] deg");
  p = TurnParams{};
  p.max_step_angle = 60;
  p.dip = 0.0;  // straight legs cannot reach feet turned 30 deg against the pelvis
  auto stiff = GenerateTurn(sk, p, kOptions);
  ASSERT_FALSE(stiff);
  EXPECT_NE(stiff.error().message.find("raise dip"), std::string::npos) << stiff.error().message;
}

}  // namespace
}  // namespace imhap
