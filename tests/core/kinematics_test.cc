#include "imhap/core/kinematics.h"

#include <gtest/gtest.h>

#include "fixture.h"

namespace imhap {
namespace {

using test::PresetSkeleton;
using test::Rng;
using test::Uniform;

TEST(ForwardKinematics, RestPoseSumsTheOffsets) {
  const Skeleton sk = PresetSkeleton("adult-male");
  ModelPose m;
  ForwardKinematics(sk, Pose::Rest(sk), &m);
  for (int j = 0; j < kJointCount; ++j) {
    IMHAP_EXPECT_VEC_NEAR(m.joint_positions[j], Vec3(sk.root_rest_position + RestOffsetFromRoot(sk, j)), 1e-15);
  }
}

TEST(ForwardKinematics, ChildInheritsParentRotation) {
  const Skeleton sk = PresetSkeleton("adult-male");
  Pose pose = Pose::Rest(sk);
  // flex the left hip 90 deg: the knee swings forward to hip height
  pose.rotations[Index(Joint::kLHip)] = PitchRotation(-kPi / 2);
  ModelPose m;
  ForwardKinematics(sk, pose, &m);
  const Vec3 hip = m.joint_positions[Index(Joint::kLHip)];
  const Vec3 knee = m.joint_positions[Index(Joint::kLKnee)];
  const Vec3 ankle = m.joint_positions[Index(Joint::kLTalocrural)];
  const double thigh = sk.segment_length[Index(Joint::kLHip)];
  const double shank = sk.segment_length[Index(Joint::kLKnee)];
  IMHAP_EXPECT_VEC_NEAR(knee, Vec3(hip + Vec3(0, 0, thigh)), 1e-12);
  IMHAP_EXPECT_VEC_NEAR(ankle, Vec3(knee + Vec3(0, 0, shank)), 1e-12);
  // the right leg did not move
  ModelPose rest;
  ForwardKinematics(sk, Pose::Rest(sk), &rest);
  IMHAP_EXPECT_VEC_NEAR(m.joint_positions[Index(Joint::kRTalocrural)], rest.joint_positions[Index(Joint::kRTalocrural)], 1e-15);
}

TEST(CenterOfMass, TwoIndependentComputationsAgree) {
  auto rng = Rng(11);
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = PresetSkeleton(name);
    for (int trial = 0; trial < 50; ++trial) {
      Pose pose;
      pose.root_translation = Vec3(Uniform(rng, -2, 2), Uniform(rng, 0, 2), Uniform(rng, -2, 2));
      for (Quat& q : pose.rotations) q = test::RandomRotation(rng);
      ModelPose m;
      ForwardKinematics(sk, pose, &m);
      IMHAP_EXPECT_VEC_NEAR(CenterOfMass(sk, m), CenterOfMassComposite(sk, pose), 1e-12);
    }
  }
}

TEST(CenterOfMass, RestPoseByHand) {
  // by hand: sum of mass * (joint rest position + segment CoM offset)
  const Skeleton sk = PresetSkeleton("adult-female");
  Vec3 moment = Vec3::Zero();
  for (int j = 0; j < kJointCount; ++j) {
    moment += sk.segment_mass[j] * (sk.root_rest_position + RestOffsetFromRoot(sk, j) + sk.segment_com[j]);
  }
  ModelPose m;
  ForwardKinematics(sk, Pose::Rest(sk), &m);
  IMHAP_EXPECT_VEC_NEAR(CenterOfMass(sk, m), Vec3(moment / sk.total_mass), 1e-14);
}

TEST(SagittalForwardKinematics, MatchesTheGenericLiftAndForwardKinematics) {
  auto rng = Rng(12);
  const Skeleton sk = PresetSkeleton("tall-adult");
  for (int trial = 0; trial < 200; ++trial) {
    SagittalPose s;
    s.root_forward = Uniform(rng, -3, 3);
    s.root_height = Uniform(rng, 0, 2);
    for (double& p : s.pitch) p = trial % 3 == 0 ? 0.0 : Uniform(rng, -kPi, kPi);
    if (trial % 4 == 1) s.pitch[Index(Joint::kRKnee)] = s.pitch[Index(Joint::kLKnee)];  // shared angles
    const double heading = trial % 2 ? Uniform(rng, -kPi, kPi) : 0.0;
    const double root_x = Uniform(rng, -1, 1);
    Pose lifted;
    LiftToPose(s, root_x, heading, &lifted);
    ModelPose expected;
    ForwardKinematics(sk, lifted, &expected);
    Pose pose;
    ModelPose model;
    const Vec3 com = SagittalForwardKinematics(sk, s, root_x, heading, &pose, &model);
    IMHAP_EXPECT_VEC_NEAR(pose.root_translation, lifted.root_translation, 1e-12);
    for (int j = 0; j < kJointCount; ++j) {
      EXPECT_LT(pose.rotations[j].angularDistance(lifted.rotations[j]), 1e-9) << j;
      IMHAP_EXPECT_VEC_NEAR(model.joint_positions[j], expected.joint_positions[j], 1e-12);
      EXPECT_LT(model.joint_orientations[j].angularDistance(expected.joint_orientations[j]), 1e-9);
    }
    for (int i = 0; i < kSiteCount; ++i) IMHAP_EXPECT_VEC_NEAR(model.site_positions[i], expected.site_positions[i], 1e-12);
    IMHAP_EXPECT_VEC_NEAR(com, CenterOfMass(sk, expected), 1e-12);
  }
}

TEST(SagittalLift, PitchBecomesARotationAboutX) {
  SagittalPose s;
  s.root_forward = 0.5;
  s.root_height = 0.9;
  s.pitch[Index(Joint::kLKnee)] = 0.3;
  Pose pose;
  LiftToPose(s, 0.0, 0.0, &pose);
  IMHAP_EXPECT_VEC_NEAR(pose.root_translation, Vec3(0, 0.9, 0.5), 1e-15);
  const Eigen::AngleAxisd aa(pose.rotations[Index(Joint::kLKnee)]);
  EXPECT_NEAR(aa.angle(), 0.3, 1e-12);
  IMHAP_EXPECT_VEC_NEAR(aa.axis(), Vec3::UnitX(), 1e-12);
  // a heading of 90 deg turns "forward" from +Z to +X
  LiftToPose(s, 0.0, kPi / 2, &pose);
  IMHAP_EXPECT_VEC_NEAR(pose.root_translation, Vec3(0.5, 0.9, 0), 1e-12);
}

TEST(TwoLinkIk, ReachesTargetsWithTheMiddleJointOnTheChosenSide) {
  auto rng = Rng(13);
  for (int trial = 0; trial < 500; ++trial) {
    const Vec2 root(Uniform(rng, -1, 1), Uniform(rng, 0.5, 1.5));
    const double upper = Uniform(rng, 0.2, 0.5), lower = Uniform(rng, 0.2, 0.5);
    const double angle = Uniform(rng, -kPi, kPi);
    const double distance = Uniform(rng, std::abs(upper - lower) + 0.01, upper + lower - 0.01);
    const Vec2 target = root + distance * Vec2(std::sin(angle), -std::cos(angle));
    for (bool forward : {true, false}) {
      const TwoLinkSolution s = SolveTwoLink(root, target, upper, lower, forward);
      ASSERT_TRUE(s.reached);
      const Vec2 middle = root + upper * Vec2(-std::sin(s.upper_pitch), -std::cos(s.upper_pitch));
      const Vec2 end = middle + lower * Vec2(-std::sin(s.lower_pitch), -std::cos(s.lower_pitch));
      IMHAP_EXPECT_VEC_NEAR(middle, s.middle, 1e-12);
      IMHAP_EXPECT_VEC_NEAR(end, target, 1e-9);
      // side of the root-target line: cross product sign in (z, y)
      const Vec2 d = target - root, m = middle - root;
      const double side = d.x() * m.y() - d.y() * m.x();
      if (forward) {
        EXPECT_GE(side, -1e-12);
      } else {
        EXPECT_LE(side, 1e-12);
      }
    }
  }
}

TEST(TwoLinkIk, KneesBendForwardForALegBelowTheHip) {
  const TwoLinkSolution s = SolveTwoLink(Vec2(0, 0.9), Vec2(0, 0.1), 0.43, 0.43, true);
  EXPECT_TRUE(s.reached);
  EXPECT_GT(s.middle.x(), 0.0);  // knee ahead of the hip-ankle line
}

TEST(TwoLinkIk, OutOfReachStretchesTowardTheTarget) {
  const TwoLinkSolution s = SolveTwoLink(Vec2(0, 1), Vec2(0, 0), 0.3, 0.3, true);
  EXPECT_FALSE(s.reached);
  EXPECT_NEAR(s.upper_pitch, 0.0, 1e-12);
  EXPECT_NEAR(s.lower_pitch, 0.0, 1e-12);
  IMHAP_EXPECT_VEC_NEAR(s.middle, Vec2(0, 0.7), 1e-12);
}

}  // namespace
}  // namespace imhap
