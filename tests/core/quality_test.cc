#include "imhap/core/quality.h"

#include <gtest/gtest.h>

#include "fixture.h"
#include "imhap/core/format.h"
#include "imhap/core/zmp.h"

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

// a standing body whose root accelerates forward at `a` while the feet stay planted where
// they began: the ZMP moves (h/g) a behind the CoM projection
// (the feet go along, so they skate: Lenient() lets that pass)
Clip LeaningClip(int frames, double a) {
  Clip clip = StandingClip(frames);
  for (ClipFrame& f : clip.frames) {
    f.pose.root_translation.z() += 0.5 * a * f.time * f.time;
    ForwardKinematics(clip.skeleton, f.pose, &f.model);
    f.com = CenterOfMass(clip.skeleton, f.model);
  }
  clip.motions[0].quasi_static = false;
  return clip;
}

// every threshold but the ZMP's out of the way
QualityThresholds Lenient() {
  QualityThresholds t;
  t.skate_mm = 1e3;
  return t;
}

TEST(Quality, ReportsTheZeroMomentPointOfEveryMotion) {
  const QualityReport still = CheckClip(StandingClip(10));
  ASSERT_EQ(still.zmp.size(), 1u);
  EXPECT_EQ(still.zmp[0].motion, "stand");
  EXPECT_EQ(still.zmp[0].checked_frames, 10);
  EXPECT_EQ(still.zmp[0].max_outside_mm, 0.0);
  EXPECT_EQ(still.zmp[0].frame, -1);
  ASSERT_EQ(still.zmp_distance_mm.size(), 10u);
  EXPECT_LT(still.zmp_distance_mm[5], -40.0);  // the CoM is 4 cm and more inside the feet
  // 1 m/s² forward: the ZMP is h/g · 1 ≈ 10 cm behind the CoM, ≈ 5.7 cm behind the heels, in
  // every frame (the feet go along)
  const Clip leaning = LeaningClip(10, 1.0);
  const QualityReport r = CheckClip(leaning, Lenient());
  ASSERT_EQ(r.zmp.size(), 1u);
  for (int f = 0; f < 10; ++f) {
    const ClipFrame& frame = leaning.frames[f];
    const double heel_z = frame.model.site_positions[Index(Site::kLHeel)].z();
    const double expected_mm = (heel_z - (frame.com.z() - frame.com.y() / kGravity * 1.0)) * 1000.0;
    EXPECT_GT(expected_mm, 50.0);
    EXPECT_NEAR(r.zmp_distance_mm[f], expected_mm, 1e-6) << f;
    EXPECT_NEAR(r.zmp[0].max_outside_mm, expected_mm, 1e-6) << f;
  }
  EXPECT_GE(r.zmp[0].frame, 0);
  EXPECT_EQ(r.zmp[0].over_limit_frames, 10);
  // not a dynamic motion: reported, not failed
  EXPECT_FALSE(r.zmp[0].dynamic);
  EXPECT_TRUE(r.passed()) << r.failures.front();
  EXPECT_EQ(r.max_zmp_outside_mm, 0.0);
  EXPECT_EQ(r.dynamic_frames, 0);
  // marked dynamic it fails, with the frame and the limit
  Clip dynamic = leaning;
  dynamic.motions[0].dynamic = true;
  const QualityReport d = CheckClip(dynamic, Lenient());
  ASSERT_FALSE(d.passed());
  EXPECT_EQ(d.dynamic_frames, 10);
  EXPECT_NEAR(d.max_zmp_outside_mm, r.zmp[0].max_outside_mm, 1e-12);
  EXPECT_EQ(d.zmp_outside_frame, r.zmp[0].frame);
  EXPECT_EQ(d.failures.back(), "stand: zero-moment point " + FormatFixed(r.zmp[0].max_outside_mm, 3) +
                                   " mm outside the support at frame " + std::to_string(r.zmp[0].frame) +
                                   " (10 frames over the limit 20 mm)");
  // a looser limit passes it
  QualityThresholds loose = Lenient();
  loose.zmp_outside_mm = 100.0;
  EXPECT_TRUE(CheckClip(dynamic, loose).passed());
  // 0.2 m/s² stays within the default 2 cm
  Clip gentle = LeaningClip(10, 0.2);
  gentle.motions[0].dynamic = true;
  EXPECT_TRUE(CheckClip(gentle, Lenient()).passed());
}

TEST(Quality, ZeroMomentPointOfEachMotionStopsAtItsJoin) {
  // standing, then accelerating: two motions sharing frame 5; the first is still in its own
  // frames and its ZMP stays inside, the second's is outside
  Clip clip = LeaningClip(11, 1.0);
  const Clip still = StandingClip(6);
  for (int f = 0; f <= 5; ++f) {
    const double t = clip.frames[f].time;
    clip.frames[f] = still.frames[f];
    clip.frames[f].time = t;
  }
  // the second motion starts from rest at frame 5
  const Clip moving = LeaningClip(6, 1.0);
  for (int f = 5; f <= 10; ++f) {
    const double t = clip.frames[f].time;
    clip.frames[f] = moving.frames[f - 5];
    clip.frames[f].time = t;
  }
  clip.motions[0].last_frame = 5;
  clip.motions[0].dynamic = true;
  MotionRecord go = clip.motions[0];
  go.motion = "go";
  go.first_frame = 5;
  go.last_frame = 10;
  clip.motions.push_back(go);
  const QualityReport r = CheckClip(clip, Lenient());
  ASSERT_EQ(r.zmp.size(), 2u);
  EXPECT_EQ(r.zmp[0].max_outside_mm, 0.0);
  EXPECT_EQ(r.zmp[0].checked_frames, 6);
  EXPECT_GT(r.zmp[1].max_outside_mm, 40.0);
  EXPECT_GE(r.zmp[1].frame, 5);
  EXPECT_EQ(r.dynamic_frames, 11);
  ASSERT_EQ(r.failures.size(), 1u);
  EXPECT_EQ(r.failures[0].rfind("go: zero-moment point", 0), 0u) << r.failures[0];
}

TEST(Quality, ZeroMomentPointUndefinedWhilePlantedFailsADynamicMotion) {
  // the body drops faster than gravity with the feet planted: no ZMP exists
  Clip clip = StandingClip(5);
  for (ClipFrame& f : clip.frames) {
    const auto sites = f.model.site_positions;
    f.pose.root_translation.y() -= 0.5 * 2.0 * kGravity * f.time * f.time;
    ForwardKinematics(clip.skeleton, f.pose, &f.model);
    f.com = CenterOfMass(clip.skeleton, f.model);
    f.model.site_positions = sites;
  }
  clip.motions[0].quasi_static = false;
  QualityReport r = CheckClip(clip);
  EXPECT_EQ(r.zmp[0].undefined_frames, 5);
  EXPECT_EQ(r.zmp[0].first_undefined_frame, 0);
  EXPECT_TRUE(std::isnan(r.zmp_points[2].x()));
  clip.motions[0].dynamic = true;
  r = CheckClip(clip);
  bool found = false;
  for (const std::string& f : r.failures) {
    found = found || f == "stand: no zero-moment point at frame 0 (5 frames): the body falls faster than gravity while a "
                          "contact is planted";
  }
  EXPECT_TRUE(found);
  // in flight (nothing planted) the frames are counted, not checked
  for (ClipFrame& f : clip.frames) f.contacts = 0;
  r = CheckClip(clip);
  EXPECT_EQ(r.zmp[0].unsupported_frames, 5);
  EXPECT_EQ(r.zmp[0].undefined_frames, 0);
}

TEST(Quality, ZmpThresholdMustBeNonNegative) {
  QualityThresholds t;
  EXPECT_EQ(t.zmp_outside_mm, 20.0);
  t.zmp_outside_mm = -1;
  const Status s = ValidateThresholds(t);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().message, "threshold zmp_outside_mm = -1 must be a non-negative number");
}

}  // namespace
}  // namespace imhap
