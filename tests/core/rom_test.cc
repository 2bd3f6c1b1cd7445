#include "imhap/core/rom.h"

#include <gtest/gtest.h>

namespace imhap {
namespace {

TEST(Rom, PitchOfRecoversTheAngle) {
  for (double a = -1.5; a <= 1.5; a += 0.1) EXPECT_NEAR(PitchOf(PitchRotation(a)), a, 1e-12);
}

TEST(Rom, AnatomicalSignsFollowFlexion) {
  // a thigh swinging forward has a negative pitch: hip flexion is positive
  EXPECT_NEAR(AnatomicalAngleDegrees(Joint::kLHip, PitchRotation(DegreesToRadians(-30))), 30.0, 1e-9);
  // a shank swinging back relative to the thigh: knee flexion positive
  EXPECT_NEAR(AnatomicalAngleDegrees(Joint::kRKnee, PitchRotation(DegreesToRadians(60))), 60.0, 1e-9);
  // toes up relative to the shank: dorsiflexion positive
  EXPECT_NEAR(AnatomicalAngleDegrees(Joint::kLTalocrural, PitchRotation(DegreesToRadians(-10))), 10.0, 1e-9);
  // trunk leaning forward: lumbar flexion positive
  EXPECT_NEAR(AnatomicalAngleDegrees(Joint::kVl5, PitchRotation(DegreesToRadians(20))), 20.0, 1e-9);
}

TEST(Rom, AnglesPastAHalfTurnReadNearTheirRange) {
  // shoulder flexion 190 deg is a pitch of -190 = +170 deg; it must read 190, outside [-50, 180]
  EXPECT_NEAR(AnatomicalAngleDegrees(Joint::kLShoulder, PitchRotation(DegreesToRadians(-190))), 190.0, 1e-9);
  EXPECT_NEAR(AnatomicalAngleDegrees(Joint::kLShoulder, PitchRotation(DegreesToRadians(-170))), 170.0, 1e-9);
  // 330 deg of flexion is 30 deg of extension, inside the range
  EXPECT_NEAR(AnatomicalAngleDegrees(Joint::kLShoulder, PitchRotation(DegreesToRadians(-330))), -30.0, 1e-9);
}

TEST(Rom, LimitsComeFromTheReferenceTable) {
  const auto knee = FindRomLimit(Joint::kLKnee);
  ASSERT_TRUE(knee);
  EXPECT_EQ(knee->max_degrees, 140.0);
  EXPECT_EQ(knee->min_degrees, 0.0);
  const auto ankle = FindRomLimit(Joint::kRTalocrural);
  ASSERT_TRUE(ankle);
  EXPECT_EQ(ankle->max_degrees, 20.0);
  EXPECT_EQ(ankle->min_degrees, -50.0);
  EXPECT_EQ(FindRomLimit(Joint::kLHip)->max_degrees, 125.0);
  EXPECT_FALSE(FindRomLimit(Joint::kHumanoidRoot));
}

}  // namespace
}  // namespace imhap
