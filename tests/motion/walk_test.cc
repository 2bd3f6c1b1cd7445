#include "imhap/motion/walk.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fixture.h"
#include "imhap/core/quality.h"
#include "imhap/core/rom.h"
#include "motion_checks.h"

namespace imhap {
namespace {

using test::PresetSkeleton;
using test::Uniform;

const GenerateOptions kOptions{60.0};

Vec2 ZY(const Vec3& v) { return Vec2(v.z(), v.y()); }

Site HeelOf(int side) { return side == 0 ? Site::kLHeel : Site::kRHeel; }
Joint HipOf(int side) { return side == 0 ? Joint::kLHip : Joint::kRHip; }

std::vector<int> FramesOf(const Clip& clip, const std::string& keyframe) {
  std::vector<int> frames;
  for (const Keyframe& k : clip.keyframes) {
    if (k.name == keyframe) frames.push_back(k.frame);
  }
  return frames;
}

// a random walk the generator should accept for `sk`: step lengths from the smallest the angles
// allow to 0.8 of the leg length
WalkParams RandomWalk(std::mt19937_64& rng, const Skeleton& sk) {
  const double L = WalkLegLength(sk);
  const double standing = RadiansToDegrees(WalkStandingAngle(sk));
  WalkParams p;
  p.steps = int(Uniform(rng, 1, 6.99));
  p.forward_angle = Uniform(rng, standing + 1.0, 10.0);
  p.backward_angle = Uniform(rng, 6.0, 14.0);
  const double widest = std::max(p.forward_angle, p.backward_angle) + 1.0;
  p.step_length = Uniform(rng, 2.0 * L * std::sin(DegreesToRadians(widest)), 0.72 * L);
  p.step_height = Uniform(rng, 0.03, 0.15) * sk.stature / 1.75;
  p.cadence = Uniform(rng, 80, 130);
  p.double_support = Uniform(rng, 0.1, 0.3);
  p.lead = int(Uniform(rng, 0, 1.99));
  return p;
}

TEST(Walk, KeyframesFollowThePapersGeometry) {
  auto rng = test::Rng(301);
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = PresetSkeleton(name);
    const double L = WalkLegLength(sk);
    ModelPose rest;
    ForwardKinematics(sk, Pose::Rest(sk), &rest);
    for (int trial = 0; trial < 12; ++trial) {
      const WalkParams p = RandomWalk(rng, sk);
      const std::string label = name + " S=" + std::to_string(p.step_length) + " h=" + std::to_string(p.step_height);
      auto clip = GenerateWalk(sk, p, kOptions);
      ASSERT_TRUE(clip.has_value()) << label << ": " << clip.error().message;
      const std::vector<int> k1 = FramesOf(*clip, "K1"), k2 = FramesOf(*clip, "K2"), k3 = FramesOf(*clip, "K3");
      ASSERT_EQ(int(k2.size()), p.steps) << label;
      ASSERT_EQ(int(k3.size()), p.steps) << label;
      ASSERT_EQ(int(k1.size()), p.steps + 1) << label;  // the closing step's top too
      // the heel print of each foot: where its heel struck (or stood at the start)
      double print[2] = {rest.site_positions[Index(Site::kLHeel)].z(), rest.site_positions[Index(Site::kRHeel)].z()};
      for (int s = 0; s < p.steps; ++s) {
        const int front = (s % 2 == 0) ? p.lead : 1 - p.lead, rear = 1 - front;
        const ClipFrame& f = clip->frames[k2[s]];
        const Vec2 hip = ZY(f.model.joint_positions[Index(HipOf(front))]);
        const Vec2 heel = ZY(f.model.site_positions[Index(HeelOf(front))]);
        const Vec2 rear_print(print[rear], rest.site_positions[Index(HeelOf(rear))].y());
        // heel strike: the front heel on the floor, step_length ahead of the rear heel print
        EXPECT_NEAR(heel.y(), rest.site_positions[Index(HeelOf(front))].y(), 1e-9) << label;
        EXPECT_NEAR(heel.x() - rear_print.x(), p.step_length, 1e-3) << label << " step " << s;
        EXPECT_TRUE(HasContact(f, HeelOf(front))) << label;
        // the isosceles triangle: both legs L long, the angle between them 2 asin(S / 2L)
        EXPECT_NEAR((heel - hip).norm(), L, 1e-6) << label;
        EXPECT_NEAR((rear_print - hip).norm(), L, 1e-6) << label;
        const double between = std::acos((heel - hip).normalized().dot((rear_print - hip).normalized()));
        EXPECT_NEAR(RadiansToDegrees(between), RadiansToDegrees(2.0 * std::asin(p.step_length / (2.0 * L))), 0.05) << label;
        // the front leg is straight at heel strike
        EXPECT_NEAR(AnatomicalAngleDegrees(Joint(Index(HipOf(front)) + 1), f.pose.rotations[Index(HipOf(front)) + 1]), 0.0, 1e-4);
        print[front] = heel.x();
        // K3: the front leg backward_angle behind the vertical, turned about its heel
        const ClipFrame& t = clip->frames[k3[s]];
        const Vec2 hip3 = ZY(t.model.joint_positions[Index(HipOf(front))]);
        const Vec2 heel3(print[front], heel.y());
        EXPECT_NEAR((hip3 - heel3).norm(), L, 1e-6) << label;
        EXPECT_NEAR(RadiansToDegrees(std::atan2(heel3.x() - hip3.x(), hip3.y() - heel3.y())), p.backward_angle, 1e-6) << label;
        // toe off: only the rear toes are down
        EXPECT_TRUE(HasContact(t, rear == 0 ? Site::kLToeTip : Site::kRToeTip)) << label;
        EXPECT_FALSE(HasContact(t, HeelOf(rear))) << label;
      }
      // K1: the swing heel step_height above its standing height, the stance leg at forward_angle
      for (int s = 0; s < p.steps; ++s) {
        const int swing = (s % 2 == 0) ? p.lead : 1 - p.lead, stance = 1 - swing;
        const ClipFrame& f = clip->frames[k1[s]];
        EXPECT_NEAR(f.model.site_positions[Index(HeelOf(swing))].y() - rest.site_positions[Index(HeelOf(swing))].y(),
                    p.step_height, 1e-3) << label;
        const Vec2 hip = ZY(f.model.joint_positions[Index(HipOf(stance))]);
        const double stance_print = s == 0 ? rest.site_positions[Index(HeelOf(stance))].z()
                                           : clip->frames[k2[s - 1]].model.site_positions[Index(HeelOf(stance))].z();
        const Vec2 heel(stance_print, rest.site_positions[Index(HeelOf(stance))].y());
        EXPECT_NEAR(RadiansToDegrees(std::atan2(hip.x() - heel.x(), hip.y() - heel.y())), p.forward_angle, 1e-6) << label;
        EXPECT_EQ(f.contacts & (ContactBit(HeelOf(swing)) | ContactBit(swing == 0 ? Site::kLToeTip : Site::kRToeTip)), 0u);
      }
      test::ExpectValidClip(*clip, label);
    }
  }
}

TEST(Walk, StartsAndEndsStandingStepsTimesStepLengthApart) {
  const Skeleton sk = PresetSkeleton("adult-male");
  ModelPose rest;
  ForwardKinematics(sk, Pose::Rest(sk), &rest);
  for (int steps : {1, 2, 5}) {
    WalkParams p;
    p.steps = steps;
    p.step_length = 0.7;
    auto clip = GenerateWalk(sk, p, kOptions);
    ASSERT_TRUE(clip.has_value()) << clip.error().message;
    const ClipFrame& first = clip->frames.front();
    const ClipFrame& last = clip->frames.back();
    for (int j = 0; j < kJointCount; ++j) {
      EXPECT_NEAR((first.model.joint_positions[j] - rest.joint_positions[j]).norm(), 0.0, 1e-9);
      const Vec3 moved = rest.joint_positions[j] + Vec3(0, 0, steps * 0.7);
      EXPECT_NEAR((last.model.joint_positions[j] - moved).norm(), 0.0, 1e-9) << kJointNames[j];
    }
    EXPECT_EQ(first.contacts, last.contacts);
    EXPECT_NEAR(clip->motions[0].end_position.z(), steps * 0.7, 1e-12);
    EXPECT_EQ(clip->motions[0].next_lead, steps % 2 == 1 ? "left" : "right");
  }
}

TEST(Walk, PelvisMovesAtConstantSpeedWithinEachPhase) {
  auto rng = test::Rng(302);
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = PresetSkeleton(name);
    for (int trial = 0; trial < 6; ++trial) {
      const WalkParams p = RandomWalk(rng, sk);
      auto clip = GenerateWalk(sk, p, kOptions);
      ASSERT_TRUE(clip.has_value()) << clip.error().message;
      const MotionRecord& m = clip->motions[0];
      int checked = 0;
      for (std::size_t f = 2; f < clip->frames.size(); ++f) {
        const ClipFrame &a = clip->frames[f - 2], &b = clip->frames[f - 1], &c = clip->frames[f];
        if (a.phase != b.phase || b.phase != c.phase) continue;
        // three frames of one of the paper's phases (a phase's first frame is the keyframe that
        // ends the one before, so it is left out)
        if (m.phases[c.phase].rfind("P", 0) != 0) continue;
        const double v1 = (b.pose.root_translation - a.pose.root_translation).norm();
        const double v2 = (c.pose.root_translation - b.pose.root_translation).norm();
        EXPECT_NEAR(v2 / v1, 1.0, 0.01) << name << " " << m.phases[c.phase] << " frame " << f;
        ++checked;
      }
      EXPECT_GT(checked, 5 * p.steps);
    }
  }
}

TEST(Walk, ArmSwingCountersTheLegsAndOffIsThePaper) {
  const Skeleton sk = PresetSkeleton("adult-male");
  WalkParams p;
  auto plain = GenerateWalk(sk, p, kOptions);
  p.arm_swing = 20.0;
  auto swung = GenerateWalk(sk, p, kOptions);
  ASSERT_TRUE(plain && swung);
  ASSERT_EQ(plain->frames.size(), swung->frames.size());
  const int k2 = FramesOf(*swung, "K2").front();  // left heel strike: left leg forward
  const ClipFrame& f = swung->frames[k2];
  // the right arm forward (flexion), the left one back
  EXPECT_NEAR(AnatomicalAngleDegrees(Joint::kRShoulder, f.pose.rotations[Index(Joint::kRShoulder)]), 20.0, 1e-6);
  EXPECT_NEAR(AnatomicalAngleDegrees(Joint::kLShoulder, f.pose.rotations[Index(Joint::kLShoulder)]), -20.0, 1e-6);
  for (const ClipFrame& g : plain->frames) {
    EXPECT_TRUE(g.pose.rotations[Index(Joint::kLShoulder)].isApprox(Quat::Identity(), 1e-12));
  }
  // the legs are the same either way
  for (std::size_t i = 0; i < plain->frames.size(); ++i) {
    EXPECT_NEAR((plain->frames[i].model.site_positions[Index(Site::kLHeel)] -
                 swung->frames[i].model.site_positions[Index(Site::kLHeel)]).norm(), 0.0, 1e-12);
  }
  test::ExpectValidClip(*swung, "arm swing");
}

TEST(Walk, NaturalDetailMovesThePelvisNotTheFeet) {
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = PresetSkeleton(name);
    WalkParams p;
    p.step_length = 0.37 * sk.stature;
    auto plain = GenerateWalk(sk, p, kOptions);
    p.pelvic_rotation = 5.0;
    p.pelvic_list = 4.0;
    p.lateral_sway = 0.02;
    p.arm_swing = 15.0;
    auto natural = GenerateWalk(sk, p, kOptions);
    ASSERT_TRUE(plain && natural) << name << ": " << (natural ? plain.error().message : natural.error().message);
    ASSERT_EQ(plain->frames.size(), natural->frames.size());
    test::ExpectValidClip(*natural, name + " natural");
    double widest_sway = 0.0, widest_yaw = 0.0, widest_roll = 0.0;
    for (std::size_t i = 0; i < plain->frames.size(); ++i) {
      const ClipFrame &a = plain->frames[i], &b = natural->frames[i];
      // planted feet are where the paper puts them: ankles and foot sites to 1e-9 m (a swinging
      // foot may tip a little further down to keep its ankle in range)
      for (int side = 0; side < 2; ++side) {
        const std::uint32_t bits = side == 0 ? ContactBit(Site::kLHeel) | ContactBit(Site::kLToeTip)
                                             : ContactBit(Site::kRHeel) | ContactBit(Site::kRToeTip);
        if ((a.contacts & bits) == 0) continue;
        for (Joint j : {side == 0 ? Joint::kLTalocrural : Joint::kRTalocrural,
                        side == 0 ? Joint::kLMetatarsophalangeal : Joint::kRMetatarsophalangeal}) {
          EXPECT_NEAR((a.model.joint_positions[Index(j)] - b.model.joint_positions[Index(j)]).norm(), 0.0, 1e-9) << name << " " << i;
        }
        for (Site s : {side == 0 ? Site::kLHeel : Site::kRHeel, side == 0 ? Site::kLToeTip : Site::kRToeTip}) {
          EXPECT_NEAR((a.model.site_positions[Index(s)] - b.model.site_positions[Index(s)]).norm(), 0.0, 1e-9) << name << " " << i;
        }
      }
      EXPECT_EQ(a.contacts, b.contacts);
      const Vec3 hips = 0.5 * (b.model.joint_positions[Index(Joint::kLHip)] + b.model.joint_positions[Index(Joint::kRHip)]);
      widest_sway = std::max(widest_sway, std::abs(hips.x()));
      const Vec3 forward = b.pose.rotations[0] * Vec3::UnitZ();
      widest_yaw = std::max(widest_yaw, std::abs(RadiansToDegrees(std::atan2(forward.x(), forward.z()))));
      const Vec3 left = b.pose.rotations[0] * Vec3::UnitX();
      widest_roll = std::max(widest_roll, std::abs(RadiansToDegrees(std::asin(left.y()))));
      // the trunk stays upright and facing ahead
      EXPECT_NEAR(b.model.joint_orientations[Index(Joint::kVl5)].angularDistance(Quat::Identity()), 0.0, 1e-9);
    }
    // the pelvis sways toward each stance foot and turns and lists by up to the amplitudes
    EXPECT_GT(widest_sway, 0.9 * 0.02) << name;
    EXPECT_LE(widest_sway, 0.02 + 1e-12) << name;
    EXPECT_GT(widest_yaw, 0.9 * 5.0) << name;
    EXPECT_LE(widest_yaw, 5.0 + 1e-9) << name;
    EXPECT_GT(widest_roll, 0.9 * 4.0) << name;
    EXPECT_LE(widest_roll, 4.0 + 1e-9) << name;
  }
}

TEST(Walk, RejectsImpossibleStepsNamingTheRange) {
  const Skeleton sk = PresetSkeleton("adult-male");
  WalkParams p;
  p.step_length = 1.3;
  auto too_long = GenerateWalk(sk, p, kOptions);
  ASSERT_FALSE(too_long);
  // (the scan reports gaps: with the defaults 0.78 m needs the hip extended 0.2 deg too far)
  EXPECT_NE(too_long.error().message.find("for this body step_length works"), std::string::npos) << too_long.error().message;
  p.step_length = 0.2;  // the legs open less than backward_angle allows
  p.forward_angle = 4.0;
  auto too_short = GenerateWalk(sk, p, kOptions);
  ASSERT_FALSE(too_short);
  EXPECT_NE(too_short.error().message.find("backward_angle = 12 deg must be below"), std::string::npos) << too_short.error().message;
  p = WalkParams{};
  p.forward_angle = 1.0;
  auto upright = GenerateWalk(sk, p, kOptions);
  ASSERT_FALSE(upright);
  EXPECT_NE(upright.error().message.find("forward_angle = 1 deg must be above the standing angle"), std::string::npos);
  p = WalkParams{};
  p.steps = 0;
  auto none = GenerateWalk(sk, p, kOptions);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("steps = 0 is outside [1, 200]"), std::string::npos) << none.error().message;
  // the ranges reported work
  p = WalkParams{};
  p.step_length = 1.3;
  const std::string message = GenerateWalk(sk, p, kOptions).error().message;
  const std::size_t at = message.find(" [", message.find("step_length works"));
  ASSERT_NE(at, std::string::npos) << message;
  const double lo = std::stod(message.substr(at + 2));
  const double hi = std::stod(message.substr(message.find(", ", at) + 2));
  p.step_length = lo;
  EXPECT_TRUE(GenerateWalk(sk, p, kOptions)) << lo;
  p.step_length = hi;
  EXPECT_TRUE(GenerateWalk(sk, p, kOptions)) << hi;
  p.step_length = hi + 0.02;
  EXPECT_FALSE(GenerateWalk(sk, p, kOptions)) << hi;
}

TEST(Walk, MirroredStepsEqualComputedOnes) {
  // later steps are step 2 mirrored: a body 1 mg off mirror symmetry has every step computed,
  // and the two walks agree to within what that milligram moves
  const Skeleton even = PresetSkeleton("adult-male");
  BodyDescription body = *MakePresetBody("adult-male");
  ASSERT_TRUE(SetBodyValue(&body, "l_hand.mass", body.segments[Index(Joint::kLRadiocarpal)].mass + 1e-6));
  const Skeleton odd = *BuildSkeleton(body);
  for (int lead : {0, 1}) {
    for (int steps : {5, 6}) {
      WalkParams p;
      p.steps = steps;
      p.lead = lead;
      p.arm_swing = 10;
      auto a = GenerateWalk(even, p, kOptions), b = GenerateWalk(odd, p, kOptions);
      ASSERT_TRUE(a && b);
      ASSERT_EQ(a->frames.size(), b->frames.size());
      for (std::size_t i = 0; i < a->frames.size(); ++i) {
        EXPECT_EQ(a->frames[i].contacts, b->frames[i].contacts) << i;
        EXPECT_EQ(a->frames[i].phase, b->frames[i].phase) << i;
        EXPECT_NEAR(a->frames[i].time, b->frames[i].time, 1e-12);
        for (int j = 0; j < kJointCount; ++j) {
          EXPECT_NEAR((a->frames[i].model.joint_positions[j] - b->frames[i].model.joint_positions[j]).norm(), 0.0, 1e-9)
              << "frame " << i << " " << kJointNames[j];
        }
      }
    }
  }
}

TEST(Walk, IsDeterministic) {
  const Skeleton sk = PresetSkeleton("adult-female");
  WalkParams p;
  p.arm_swing = 15;
  auto a = GenerateWalk(sk, p, kOptions), b = GenerateWalk(sk, p, kOptions);
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a->frames.size(), b->frames.size());
  for (std::size_t i = 0; i < a->frames.size(); ++i) {
    for (int j = 0; j < kJointCount; ++j) EXPECT_EQ(a->frames[i].model.joint_positions[j], b->frames[i].model.joint_positions[j]);
  }
}

}  // namespace
}  // namespace imhap
