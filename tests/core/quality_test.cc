#include "imhap/core/quality.h"

#include <gtest/gtest.h>

#include "fixture.h"

namespace imhap {
namespace {

// a still clip of the rest pose with both feet planted
Clip StandingClip(int frames) {
  Clip clip;
  clip.skeleton = test::PresetSkeleton("adult-male");
  MotionRecord m;
  m.motion = "stand";
  m.phases = {"still"};
  m.last_frame = frames - 1;
  m.quasi_static = true;
  clip.motions.push_back(m);
  for (int i = 0; i < frames; ++i) {
    ClipFrame f;
    f.time = i / 60.0;
    f.pose = Pose::Rest(clip.skeleton);
    ForwardKinematics(clip.skeleton, f.pose, &f.model);
    f.com = CenterOfMass(clip.skeleton, f.model);
    f.contacts = ContactBit(Site::kLHeel) | ContactBit(Site::kLToeTip) | ContactBit(Site::kRHeel) | ContactBit(Site::kRToeTip);
    clip.frames.push_back(f);
  }
  return clip;
}

TEST(Quality, StillStandingPasses) {
  const QualityReport r = CheckClip(StandingClip(10));
  EXPECT_TRUE(r.passed());
  EXPECT_EQ(r.max_skate_mm, 0.0);
  EXPECT_NEAR(r.max_penetration_mm, 0.0, 1e-9);
  EXPECT_EQ(r.max_com_outside_mm, 0.0);
  EXPECT_EQ(r.quasi_static_frames, 10);
  EXPECT_TRUE(r.rom_violations.empty());
}

TEST(Quality, MeasuresSkateOfAPlantedSite) {
  Clip clip = StandingClip(5);
  clip.frames[3].model.site_positions[Index(Site::kRToeTip)] += Vec3(0.003, 0, 0.004);  // 5 mm
  const QualityReport r = CheckClip(clip);
  EXPECT_NEAR(r.max_skate_mm, 5.0, 1e-9);
  EXPECT_EQ(r.skate_site, "r_toe_tip");
  EXPECT_EQ(r.skate_frame, 3);
  ASSERT_FALSE(r.passed());
  EXPECT_EQ(r.failures.front().rfind("foot skate 5.000 mm at r_toe_tip, frame 3", 0), 0u);
  // a site that lifts is not skating
  clip.frames[3].contacts &= ~ContactBit(Site::kRToeTip);
  EXPECT_EQ(CheckClip(clip).max_skate_mm, 0.0);
}

TEST(Quality, ComparesStoredPositionsWithTheRotationsAndMasses) {
  Clip clip = StandingClip(3);
  clip.frames[2].model.joint_positions[Index(Joint::kRElbow)].x() += 0.003;
  clip.frames[1].com.y() += 0.002;
  const QualityReport r = CheckClip(clip);
  EXPECT_NEAR(r.max_fk_error_m, 0.003, 1e-12);
  EXPECT_EQ(r.fk_error_point, "r_elbow");
  EXPECT_EQ(r.fk_error_frame, 2);
  EXPECT_NEAR(r.max_com_error_m, 0.002, 1e-12);
  EXPECT_EQ(r.com_error_frame, 1);
  EXPECT_FALSE(r.passed());
}

TEST(Quality, ThresholdsMustBeNonNegative) {
  QualityThresholds t;
  EXPECT_TRUE(ValidateThresholds(t));
  t.com_target_mm = -2;
  Status s = ValidateThresholds(t);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().message, "threshold com_target_mm = -2 must be a non-negative number");
}

TEST(Quality, MeasuresFloorPenetrationAndBoneDrift) {
  Clip clip = StandingClip(3);
  clip.frames[1].model.site_positions[Index(Site::kLHeel)].y() = -0.002;
  clip.frames[2].model.joint_positions[Index(Joint::kLKnee)].y() += 0.01;
  const QualityReport r = CheckClip(clip);
  EXPECT_NEAR(r.max_penetration_mm, 2.0, 1e-9);
  EXPECT_EQ(r.penetration_point, "l_heel");
  EXPECT_NEAR(r.max_bone_drift_m, 0.01, 1e-9);
  EXPECT_FALSE(r.passed());
}

TEST(Quality, MeasuresCentreOfMassOutsideTheSupport) {
  Clip clip = StandingClip(2);
  const double toe = clip.frames[1].model.site_positions[Index(Site::kLToeTip)].z();
  clip.frames[1].com.z() = toe + 0.05;
  const QualityReport r = CheckClip(clip);
  EXPECT_NEAR(r.max_com_outside_mm, 50.0, 1e-9);
  EXPECT_EQ(r.com_outside_frame, 1);
}

TEST(Quality, ReportsRangeOfMotionViolations) {
  Clip clip = StandingClip(3);
  clip.frames[2].pose.rotations[Index(Joint::kLKnee)] = PitchRotation(DegreesToRadians(150));
  clip.frames[1].pose.rotations[Index(Joint::kLKnee)] = PitchRotation(DegreesToRadians(145));
  const QualityReport r = CheckClip(clip);
  ASSERT_EQ(r.rom_violations.size(), 1u);
  EXPECT_EQ(r.rom_violations[0].joint, "l_knee");
  EXPECT_EQ(r.rom_violations[0].frame, 2);
  EXPECT_NEAR(r.rom_violations[0].angle_degrees, 150.0, 1e-9);
  // a tolerance of 10 deg lets 145 and 150 pass
  QualityThresholds loose;
  loose.rom_tolerance_deg = 10.0;
  EXPECT_TRUE(CheckClip(clip, loose).rom_violations.empty());
}

TEST(Quality, SupportRegionIsTheHullOfPlantedFeet) {
  const Clip clip = StandingClip(1);
  const ClipFrame& f = clip.frames[0];
  const Skeleton& sk = clip.skeleton;
  const Vec3 heel = f.model.site_positions[Index(Site::kLHeel)];
  const Vec3 toe = f.model.site_positions[Index(Site::kLToeTip)];
  const double outer = heel.x() + 0.5 * sk.foot_breadth;  // left edge of the left foot
  // inside, between the feet
  EXPECT_LT(SupportDistance(sk, f, Vec2(0.0, 0.5 * (heel.z() + toe.z()))), 0.0);
  // 10 cm left of the left foot's outer edge
  EXPECT_NEAR(SupportDistance(sk, f, Vec2(outer + 0.1, 0.5 * (heel.z() + toe.z()))), 0.1, 1e-12);
  // 2 cm behind the heels
  EXPECT_NEAR(SupportDistance(sk, f, Vec2(0.0, heel.z() - 0.02)), 0.02, 1e-12);
  ClipFrame lifted = f;
  lifted.contacts = 0;
  EXPECT_TRUE(std::isinf(SupportDistance(sk, lifted, Vec2(0, 0))));
}

}  // namespace
}  // namespace imhap
