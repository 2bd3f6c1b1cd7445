#include "imhap/core/leg_ik.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fixture.h"
#include "imhap/core/body.h"
#include "imhap/core/kinematics.h"

namespace imhap {
namespace {

using test::PresetSkeleton;
using test::Rng;
using test::Uniform;

constexpr Side kSides[] = {Side::kLeft, Side::kRight};

const char* SideName(Side side) { return side == Side::kLeft ? "left" : "right"; }

Quat RollRotation(double angle) { return Quat(Eigen::AngleAxisd(angle, Vec3::UnitZ())); }

double Thigh(const Skeleton& sk, Side side) { return sk.offsets[Index(KneeJoint(side))].norm(); }
double Shank(const Skeleton& sk, Side side) { return sk.offsets[Index(AnkleJoint(side))].norm(); }

// knee flexion of a pure pitch (w >= 0): in [0, pi] when the x part is not negative
double Flexion(const Quat& knee) { return 2.0 * std::atan2(knee.x(), knee.w()); }

// a pose with the pelvis yawed, listed and tilted and the rest of the body moved at random
Pose RandomBodyPose(std::mt19937_64& rng, const Skeleton& sk, double* pelvis_yaw) {
  Pose pose = Pose::Rest(sk);
  *pelvis_yaw = Uniform(rng, -kPi, kPi);
  pose.root_translation = Vec3(Uniform(rng, -3, 3), sk.root_rest_position.y() + Uniform(rng, -0.3, 0.1), Uniform(rng, -3, 3));
  pose.rotations[0] = YawRotation(*pelvis_yaw) * RollRotation(DegreesToRadians(Uniform(rng, -15, 15))) *
                      PitchRotation(DegreesToRadians(Uniform(rng, -25, 25)));
  pose.rotations[Index(Joint::kSacroiliac)] = PitchRotation(DegreesToRadians(Uniform(rng, -5, 5))) *
                                              RollRotation(DegreesToRadians(Uniform(rng, -5, 5)));
  for (Joint j : {Joint::kVl5, Joint::kSkullbase, Joint::kLShoulder, Joint::kLElbow, Joint::kRShoulder,
                  Joint::kRElbow}) {
    pose.rotations[Index(j)] = PitchRotation(Uniform(rng, -1, 1));
  }
  return pose;
}

// a unit direction at most `cone` radians from straight down, at any azimuth
Vec3 RandomDownDirection(std::mt19937_64& rng, double cone) {
  return YawRotation(Uniform(rng, -kPi, kPi)) * PitchRotation(Uniform(rng, 0, cone)) * Vec3(0, -1, 0);
}

// a planted foot: heading within 60 deg of the pelvis, pitch within 30 deg, a little roll
Quat RandomFoot(std::mt19937_64& rng, double pelvis_yaw) {
  return YawRotation(pelvis_yaw + DegreesToRadians(Uniform(rng, -60, 60))) *
         PitchRotation(DegreesToRadians(Uniform(rng, -30, 30))) * RollRotation(DegreesToRadians(Uniform(rng, -10, 10)));
}

struct Solved {
  LegIkResult ik;
  ModelPose model;
  Vec3 hip, knee, ankle;
};

// solves the leg in `pose` (pelvis and hip as forward kinematics puts them), writes the result
// into the pose and runs forward kinematics again
Solved SolveInPose(const Skeleton& sk, Side side, Pose pose, const Vec3& target, const Quat& foot) {
  ModelPose before;
  ForwardKinematics(sk, pose, &before);
  const int h = Index(HipJoint(side));
  Solved s;
  s.ik = SolveLegIk(sk, side, before.joint_orientations[Index(Joint::kSacroiliac)], before.joint_positions[h], target,
                    foot);
  pose.rotations[h] = s.ik.hip;
  pose.rotations[h + 1] = s.ik.knee;
  pose.rotations[h + 2] = s.ik.ankle;
  ForwardKinematics(sk, pose, &s.model);
  s.hip = s.model.joint_positions[h];
  s.knee = s.model.joint_positions[h + 1];
  s.ankle = s.model.joint_positions[h + 2];
  return s;
}

bool AllFinite(const LegIkResult& r) {
  return r.hip.coeffs().allFinite() && r.knee.coeffs().allFinite() && r.ankle.coeffs().allFinite();
}

// knee is a pure pitch about +X with flexion in [0, pi]
void ExpectPureFlexion(const Quat& knee) {
  EXPECT_NEAR(knee.norm(), 1.0, 1e-15);
  EXPECT_EQ(knee.y(), 0.0);
  EXPECT_EQ(knee.z(), 0.0);
  EXPECT_GE(knee.w(), 0.0);
  EXPECT_GE(knee.x(), 0.0);
}

TEST(LegIk, RandomTargetsLandTheAnkleAndOrientTheFoot) {
  auto rng = Rng(301);
  int checked = 0;
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = PresetSkeleton(name);
    for (Side side : kSides) {
      const double thigh = Thigh(sk, side), shank = Shank(sk, side);
      for (int trial = 0; trial < 400; ++trial) {
        double yaw;
        const Pose pose = RandomBodyPose(rng, sk, &yaw);
        ModelPose m;
        ForwardKinematics(sk, pose, &m);
        const Vec3 hip = m.joint_positions[Index(HipJoint(side))];
        const double reach = Uniform(rng, std::abs(thigh - shank) + 0.05 * (thigh + shank), 0.9999 * (thigh + shank));
        const Vec3 target = hip + reach * RandomDownDirection(rng, DegreesToRadians(50));
        const Quat foot = RandomFoot(rng, yaw);
        const Solved s = SolveInPose(sk, side, pose, target, foot);
        SCOPED_TRACE(name + " " + SideName(side) + " trial " + std::to_string(trial));
        EXPECT_TRUE(s.ik.reached);
        IMHAP_EXPECT_VEC_NEAR(s.hip, hip, 1e-15);
        IMHAP_EXPECT_VEC_NEAR(s.ankle, target, 1e-9);
        EXPECT_LE(s.model.joint_orientations[Index(AnkleJoint(side))].angularDistance(foot), 1e-9);
        ExpectPureFlexion(s.ik.knee);
        // the flexion is the angle between thigh and shank, measured on the forward kinematics
        const Vec3 u = s.knee - s.hip, v = s.ankle - s.knee;
        EXPECT_NEAR(Flexion(s.ik.knee), std::atan2(u.cross(v).norm(), u.dot(v)), 1e-9);
        EXPECT_GT(Flexion(s.ik.knee), 0.0);
        // the knee is ahead of the hip-ankle line, toward the foot's forward direction
        const Vec3 forward = foot * Vec3::UnitZ();
        const Vec3 line = (target - hip).normalized();
        const Vec3 off_line = u - u.dot(line) * line;
        EXPECT_GT(off_line.dot(forward), 0.0);
        // one rigid plane: the knee and the foot's forward direction lie in the plane of hip and
        // ankle, whose normal is the knee's flexion axis (thigh and shank +X)
        const Vec3 normal = forward.cross(target - hip).normalized();
        EXPECT_LE(std::abs(normal.dot(u)), 1e-9);
        const Vec3 thigh_x = s.model.joint_orientations[Index(HipJoint(side))] * Vec3::UnitX();
        const Vec3 shank_x = s.model.joint_orientations[Index(KneeJoint(side))] * Vec3::UnitX();
        IMHAP_EXPECT_VEC_NEAR(thigh_x, normal, 1e-9);
        IMHAP_EXPECT_VEC_NEAR(shank_x, normal, 1e-9);
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 400 * 2 * static_cast<int>(test::PresetNames().size()));
}

TEST(LegIk, SagittalCaseMatchesTheTwoLinkSolution) {
  auto rng = Rng(302);
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = PresetSkeleton(name);
    ModelPose rest;
    ForwardKinematics(sk, Pose::Rest(sk), &rest);
    for (Side side : kSides) {
      const double thigh = Thigh(sk, side), shank = Shank(sk, side);
      const Vec3 hip = rest.joint_positions[Index(HipJoint(side))];
      for (int trial = 0; trial < 300; ++trial) {
        SCOPED_TRACE(name + " " + SideName(side) + " trial " + std::to_string(trial));
        // the target in the hip's sagittal plane, within 50 deg of straight down
        const double reach = Uniform(rng, 0.3, 0.9999) * (thigh + shank);
        const Vec3 target = hip + reach * (PitchRotation(Uniform(rng, -0.87, 0.87)) * Vec3(0, -1, 0));
        const double foot_pitch = DegreesToRadians(Uniform(rng, -30, 30));
        const Quat foot = PitchRotation(foot_pitch);
        const LegIkResult ik = SolveLegIk(sk, side, Quat::Identity(), hip, target, foot);
        const TwoLinkSolution two = SolveTwoLink(Vec2(hip.z(), hip.y()), Vec2(target.z(), target.y()), thigh, shank, true);
        EXPECT_EQ(ik.reached, two.reached);
        EXPECT_LE(ik.hip.angularDistance(PitchRotation(two.upper_pitch)), 1e-9);
        EXPECT_LE(ik.knee.angularDistance(PitchRotation(two.lower_pitch - two.upper_pitch)), 1e-9);
        EXPECT_LE(ik.ankle.angularDistance(PitchRotation(foot_pitch - two.lower_pitch)), 1e-9);
        EXPECT_NEAR(Flexion(ik.knee), two.lower_pitch - two.upper_pitch, 1e-9);
        // and forward kinematics agrees with the 2D knee
        Pose pose = Pose::Rest(sk);
        const Solved s = SolveInPose(sk, side, pose, target, foot);
        EXPECT_NEAR(s.knee.z(), two.middle.x(), 1e-9);
        EXPECT_NEAR(s.knee.y(), two.middle.y(), 1e-9);
        EXPECT_NEAR(s.knee.x(), hip.x(), 1e-12);
      }
    }
  }
}

TEST(LegIk, UnreachableTargetsStretchTheLegTowardThem) {
  auto rng = Rng(303);
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = PresetSkeleton(name);
    for (Side side : kSides) {
      const double leg = Thigh(sk, side) + Shank(sk, side);
      for (int trial = 0; trial < 200; ++trial) {
        SCOPED_TRACE(name + " " + SideName(side) + " trial " + std::to_string(trial));
        double yaw;
        const Pose pose = RandomBodyPose(rng, sk, &yaw);
        ModelPose m;
        ForwardKinematics(sk, pose, &m);
        const Vec3 hip = m.joint_positions[Index(HipJoint(side))];
        const Vec3 direction = RandomDownDirection(rng, DegreesToRadians(60));
        const Vec3 target = hip + Uniform(rng, 1.0 + 1e-6, 1.5) * leg * direction;
        const Quat foot = RandomFoot(rng, yaw);
        const Solved s = SolveInPose(sk, side, pose, target, foot);
        EXPECT_FALSE(s.ik.reached);
        ExpectPureFlexion(s.ik.knee);
        EXPECT_LE(s.ik.knee.angularDistance(Quat::Identity()), 1e-12);  // straight
        IMHAP_EXPECT_VEC_NEAR(s.ankle, Vec3(hip + leg * direction), 1e-9);
        IMHAP_EXPECT_VEC_NEAR(Vec3((s.knee - hip).normalized()), direction, 1e-12);
        EXPECT_LE(s.model.joint_orientations[Index(AnkleJoint(side))].angularDistance(foot), 1e-9);
        // the twist still puts the knee axis across the foot's forward direction
        const Vec3 normal = (foot * Vec3::UnitZ()).cross(direction).normalized();
        IMHAP_EXPECT_VEC_NEAR(Vec3(s.model.joint_orientations[Index(HipJoint(side))] * Vec3::UnitX()), normal, 1e-9);
      }
    }
  }
}

TEST(LegIk, TargetsJustWithinReachAreReached) {
  const Skeleton sk = PresetSkeleton("adult-male");
  for (Side side : kSides) {
    const double leg = Thigh(sk, side) + Shank(sk, side);
    ModelPose rest;
    ForwardKinematics(sk, Pose::Rest(sk), &rest);
    const Vec3 hip = rest.joint_positions[Index(HipJoint(side))];
    for (double fraction : {1.0, 1.0 - 1e-15, 1.0 - 1e-12, 1.0 - 1e-9, 1.0 - 1e-6}) {
      const Vec3 target = hip + fraction * leg * Vec3(0, -0.6, 0.8);
      const LegIkResult ik = SolveLegIk(sk, side, Quat::Identity(), hip, target, Quat::Identity());
      EXPECT_TRUE(ik.reached) << fraction;
      ExpectPureFlexion(ik.knee);
      // flexion t of the triangle (thigh, shank, d): sin^2(t/2) = (leg - d)(leg + d) / (4 thigh shank),
      // with leg - d = (1 - fraction) leg exact; a law-of-cosines solver would be off by ~1e-8 here
      const double thigh = Thigh(sk, side), shank = Shank(sk, side);
      const double expected =
          2.0 * std::asin(std::sqrt((1.0 - fraction) * (1.0 + fraction) * leg * leg / (4.0 * thigh * shank)));
      EXPECT_NEAR(Flexion(ik.knee), expected, 2e-9) << fraction;
      Pose pose = Pose::Rest(sk);
      const Solved s = SolveInPose(sk, side, pose, target, Quat::Identity());
      IMHAP_EXPECT_VEC_NEAR(s.ankle, target, 1e-12);
    }
  }
}

TEST(LegIkDegenerate, StraightLegStraightBelowTwistsTheThighToTheFootHeading) {
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = PresetSkeleton(name);
    ModelPose rest;
    ForwardKinematics(sk, Pose::Rest(sk), &rest);
    for (Side side : kSides) {
      const Vec3 hip = rest.joint_positions[Index(HipJoint(side))];
      const Vec3 ankle = rest.joint_positions[Index(AnkleJoint(side))];
      const double leg = Thigh(sk, side) + Shank(sk, side);
      // the rest pose solves to identity everywhere. The rest ankle, summed by forward kinematics,
      // is within rounding (~1e-16 m) of full extension, and a chain shortened by 1e-16 m really
      // bends by ~sqrt(1e-16 / leg) ~ 1e-8 rad: the angles agree to 1e-7, the ankle exactly
      const LegIkResult at_rest = SolveLegIk(sk, side, Quat::Identity(), hip, ankle, Quat::Identity());
      EXPECT_TRUE(at_rest.reached);
      EXPECT_LE(at_rest.hip.angularDistance(Quat::Identity()), 1e-7);
      EXPECT_LE(at_rest.knee.angularDistance(Quat::Identity()), 1e-7);
      EXPECT_LE(at_rest.ankle.angularDistance(Quat::Identity()), 1e-7);
      Pose pose = Pose::Rest(sk);
      IMHAP_EXPECT_VEC_NEAR(SolveInPose(sk, side, pose, ankle, Quat::Identity()).ankle, ankle, 1e-15);
      // a turned foot turns the whole straight leg about its axis; the ankle stays at rest. At
      // (1e-13 m beyond) full extension the leg is exactly straight.
      const Vec3 beyond = hip + Vec3(0, -(leg + 1e-13), 0);
      for (double heading_deg : {-60.0, -25.0, 10.0, 45.0, 60.0, 179.0}) {
        const Quat foot = YawRotation(DegreesToRadians(heading_deg));
        const LegIkResult ik = SolveLegIk(sk, side, Quat::Identity(), hip, ankle, foot);
        EXPECT_TRUE(ik.reached);
        EXPECT_LE(ik.hip.angularDistance(foot), 1e-7) << heading_deg;
        EXPECT_LE(ik.knee.angularDistance(Quat::Identity()), 1e-7) << heading_deg;
        EXPECT_LE(ik.ankle.angularDistance(Quat::Identity()), 1e-7) << heading_deg;
        const LegIkResult straight = SolveLegIk(sk, side, Quat::Identity(), hip, beyond, foot);
        EXPECT_TRUE(straight.reached);  // within the 1e-12 relative tolerance of SolveTwoLink
        EXPECT_EQ(straight.knee.coeffs(), Quat::Identity().coeffs()) << heading_deg;
        EXPECT_LE(straight.hip.angularDistance(foot), 1e-15) << heading_deg;
        EXPECT_LE(straight.ankle.angularDistance(Quat::Identity()), 1e-15) << heading_deg;
      }
    }
  }
}

TEST(LegIkDegenerate, FootAlongTheLegUsesTheFootUpAxis) {
  const Skeleton sk = PresetSkeleton("adult-female");
  ModelPose rest;
  ForwardKinematics(sk, Pose::Rest(sk), &rest);
  for (Side side : kSides) {
    const Vec3 hip = rest.joint_positions[Index(HipJoint(side))];
    const double leg = Thigh(sk, side) + Shank(sk, side);
    const Vec3 target = hip + Vec3(0, -0.9 * leg, 0);
    for (double heading_deg : {0.0, 30.0, -75.0}) {
      const Quat heading = YawRotation(DegreesToRadians(heading_deg));
      // toes straight down (pitch +90) and straight up (pitch -90), also a hair off exact
      for (double pitch : {kPi / 2, -kPi / 2, kPi / 2 - 1e-12, -kPi / 2 + 1e-13}) {
        SCOPED_TRACE(std::string(SideName(side)) + " heading " + std::to_string(heading_deg) + " pitch " +
                     std::to_string(pitch));
        const Quat foot = heading * PitchRotation(pitch);
        Pose pose = Pose::Rest(sk);
        const Solved s = SolveInPose(sk, side, pose, target, foot);
        ASSERT_TRUE(AllFinite(s.ik));
        EXPECT_TRUE(s.ik.reached);
        ExpectPureFlexion(s.ik.knee);
        IMHAP_EXPECT_VEC_NEAR(s.ankle, target, 1e-9);
        EXPECT_LE(s.model.joint_orientations[Index(AnkleJoint(side))].angularDistance(foot), 1e-9);
        // the knee goes ahead along the heading, the knee axis is the heading's left
        const Vec3 ahead = heading * Vec3::UnitZ();
        const Vec3 off_line = s.knee - hip - (s.knee - hip).dot(Vec3(0, -1, 0)) * Vec3(0, -1, 0);
        IMHAP_EXPECT_VEC_NEAR(Vec3(off_line.normalized()), ahead, 1e-9);
        IMHAP_EXPECT_VEC_NEAR(Vec3(s.model.joint_orientations[Index(HipJoint(side))] * Vec3::UnitX()),
                              Vec3(heading * Vec3::UnitX()), 1e-9);
      }
    }
  }
}

TEST(LegIkDegenerate, TargetAtTheHipIsFiniteAndFolded) {
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = PresetSkeleton(name);
    for (Side side : kSides) {
      const double thigh = Thigh(sk, side), shank = Shank(sk, side);
      const Vec3 hip(0.0, 1.0, 0.0);
      for (double distance : {0.0, 1e-15, 1e-10}) {
        const Vec3 target = hip + Vec3(0, -distance, 0);
        const Quat pelvis = YawRotation(0.3);
        const LegIkResult ik = SolveLegIk(sk, side, pelvis, hip, target, YawRotation(0.5));
        ASSERT_TRUE(AllFinite(ik)) << name;
        ExpectPureFlexion(ik.knee);
        EXPECT_EQ(ik.reached, distance >= std::abs(thigh - shank)) << name;
        // the folded leg: the ankle as near the hip as the segments allow, straight below it
        const Quat thigh_world = pelvis * ik.hip;
        const Vec3 knee = hip + thigh_world * sk.offsets[Index(KneeJoint(side))];
        const Vec3 ankle = knee + thigh_world * ik.knee * sk.offsets[Index(AnkleJoint(side))];
        EXPECT_NEAR((ankle - hip).norm(), std::max(distance, std::abs(thigh - shank)), 1e-9) << name;
        EXPECT_NEAR(Flexion(ik.knee), kPi, 1e-6) << name;
      }
    }
  }
}

TEST(LegIkProportions, UnequalSegmentsReachAndFoldOnEitherSide) {
  auto body = MakePresetBody("adult-male");
  ASSERT_TRUE(body.has_value());
  ASSERT_TRUE(SetBodyValue(&*body, "l_thigh.length", 0.30).ok());
  ASSERT_TRUE(SetBodyValue(&*body, "l_calf.length", 0.55).ok());
  ASSERT_TRUE(SetBodyValue(&*body, "r_thigh.length", 0.50).ok());
  ASSERT_TRUE(SetBodyValue(&*body, "r_calf.length", 0.36).ok());
  auto built = BuildSkeleton(*body);
  ASSERT_TRUE(built.has_value());
  const Skeleton& sk = *built;
  EXPECT_DOUBLE_EQ(Thigh(sk, Side::kLeft), 0.30);
  EXPECT_DOUBLE_EQ(Shank(sk, Side::kRight), 0.36);
  auto rng = Rng(304);
  for (Side side : kSides) {
    const double thigh = Thigh(sk, side), shank = Shank(sk, side);
    const double near = std::abs(thigh - shank), far = thigh + shank;
    for (int trial = 0; trial < 300; ++trial) {
      SCOPED_TRACE(std::string(SideName(side)) + " trial " + std::to_string(trial));
      double yaw;
      const Pose pose = RandomBodyPose(rng, sk, &yaw);
      ModelPose m;
      ForwardKinematics(sk, pose, &m);
      const Vec3 hip = m.joint_positions[Index(HipJoint(side))];
      const Vec3 direction = RandomDownDirection(rng, DegreesToRadians(50));
      const Quat foot = RandomFoot(rng, yaw);
      // within reach, nearer than the fold allows, farther than the stretch allows
      const int kind = trial % 3;
      const double distance = kind == 0   ? Uniform(rng, near + 0.01, far - 0.01)
                              : kind == 1 ? Uniform(rng, 0.0, 0.95 * near)
                                          : Uniform(rng, 1.01 * far, 2.0 * far);
      const Vec3 target = hip + distance * direction;
      const Solved s = SolveInPose(sk, side, pose, target, foot);
      ASSERT_TRUE(AllFinite(s.ik));
      ExpectPureFlexion(s.ik.knee);
      EXPECT_EQ(s.ik.reached, kind == 0);
      const Vec3 expected = kind == 0 ? target : kind == 1 ? Vec3(hip + near * direction) : Vec3(hip + far * direction);
      IMHAP_EXPECT_VEC_NEAR(s.ankle, expected, 1e-9);
      EXPECT_LE(s.model.joint_orientations[Index(AnkleJoint(side))].angularDistance(foot), 1e-9);
      if (kind == 0) {
        const Vec3 normal = (foot * Vec3::UnitZ()).cross(target - hip).normalized();
        IMHAP_EXPECT_VEC_NEAR(Vec3(s.model.joint_orientations[Index(HipJoint(side))] * Vec3::UnitX()), normal, 1e-9);
        EXPECT_GT((s.knee - hip - (s.knee - hip).dot(direction) * direction).dot(foot * Vec3::UnitZ()), 0.0);
      } else {
        EXPECT_NEAR(Flexion(s.ik.knee), kind == 1 ? kPi : 0.0, 1e-9);
      }
    }
  }
}

// mirror through the sagittal plane (x -> -x): positions negate x, rotations become (w, x, -y, -z)
Vec3 Mirror(const Vec3& v) { return Vec3(-v.x(), v.y(), v.z()); }
Quat Mirror(const Quat& q) { return Quat(q.w(), q.x(), -q.y(), -q.z()); }

TEST(LegIkMirror, TheRightLegMirrorsTheLeft) {
  auto rng = Rng(305);
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = PresetSkeleton(name);
    for (int trial = 0; trial < 200; ++trial) {
      const Quat pelvis = test::RandomRotation(rng);
      const Vec3 hip(Uniform(rng, -1, 1), Uniform(rng, 0.5, 1.2), Uniform(rng, -1, 1));
      const double leg = Thigh(sk, Side::kLeft) + Shank(sk, Side::kLeft);
      const Vec3 target = hip + Uniform(rng, 0.2, 1.2) * leg * RandomDownDirection(rng, 1.0);
      const Quat foot = RandomFoot(rng, Uniform(rng, -kPi, kPi));
      const LegIkResult left = SolveLegIk(sk, Side::kLeft, pelvis, hip, target, foot);
      const LegIkResult right = SolveLegIk(sk, Side::kRight, Mirror(pelvis), Mirror(hip), Mirror(target), Mirror(foot));
      EXPECT_EQ(left.reached, right.reached);
      EXPECT_LE(right.hip.angularDistance(Mirror(left.hip)), 1e-12) << name << " " << trial;
      EXPECT_LE(right.knee.angularDistance(Mirror(left.knee)), 1e-12) << name << " " << trial;
      EXPECT_LE(right.ankle.angularDistance(Mirror(left.ankle)), 1e-12) << name << " " << trial;
    }
  }
}

}  // namespace
}  // namespace imhap
