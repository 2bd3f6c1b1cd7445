#include "imhap/core/body.h"

#include <gtest/gtest.h>

#include "fixture.h"
#include "imhap/core/kinematics.h"

namespace imhap {
namespace {

using test::PresetSkeleton;

TEST(Body, PresetsHaveTheirStatureAndMass) {
  for (const BodyPreset& p : BodyPresets()) {
    const Skeleton sk = PresetSkeleton(p.name);
    EXPECT_NEAR(sk.stature, p.stature, 1e-12) << p.name;
    EXPECT_NEAR(sk.total_mass, p.mass, 1e-9) << p.name;
    double sum = 0;
    for (double m : sk.segment_mass) sum += m;
    EXPECT_NEAR(sum, sk.total_mass, 1e-9);
  }
}

TEST(Body, SegmentLengthsFollowWinterRatios) {
  const Skeleton sk = PresetSkeleton("adult-male");
  const double h = sk.stature;
  EXPECT_NEAR(sk.segment_length[Index(Joint::kLHip)] / h, 0.245, 1e-12);     // thigh 0.530 - 0.285
  EXPECT_NEAR(sk.segment_length[Index(Joint::kLKnee)] / h, 0.246, 1e-12);    // leg 0.285 - 0.039
  EXPECT_NEAR(sk.segment_length[Index(Joint::kLShoulder)] / h, 0.186, 1e-12);
  EXPECT_NEAR(sk.segment_length[Index(Joint::kLElbow)] / h, 0.146, 1e-12);
  EXPECT_NEAR(sk.segment_length[Index(Joint::kLRadiocarpal)] / h, 0.108, 1e-12);
  // Dempster masses
  EXPECT_NEAR(sk.segment_mass[Index(Joint::kLHip)] / sk.total_mass, 0.100, 1e-12);
  EXPECT_NEAR(sk.segment_mass[Index(Joint::kSkullbase)] / sk.total_mass, 0.081, 1e-12);
  EXPECT_NEAR(sk.segment_mass[Index(Joint::kSacroiliac)] / sk.total_mass, 0.142, 1e-12);
  // foot: heel to toe tip is 0.152 H
  const Pose rest = Pose::Rest(sk);
  ModelPose m;
  ForwardKinematics(sk, rest, &m);
  EXPECT_NEAR((m.site_positions[Index(Site::kLToeTip)] - m.site_positions[Index(Site::kLHeel)]).norm() / h, 0.152, 1e-12);
}

TEST(Body, RestPoseStandsOnTheFloorFacingForward) {
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = PresetSkeleton(name);
    ModelPose m;
    ForwardKinematics(sk, Pose::Rest(sk), &m);
    for (Site s : {Site::kLHeel, Site::kLToeTip, Site::kRHeel, Site::kRToeTip}) {
      EXPECT_NEAR(m.site_positions[Index(s)].y(), 0.0, 1e-12) << name << " " << kSiteNames[Index(s)];
    }
    EXPECT_NEAR(m.site_positions[Index(Site::kSkullTip)].y(), sk.stature, 1e-12);
    // toes ahead (+Z) of heels; left side at +X
    EXPECT_GT(m.site_positions[Index(Site::kLToeTip)].z(), m.site_positions[Index(Site::kLHeel)].z());
    EXPECT_GT(m.joint_positions[Index(Joint::kLHip)].x(), 0.0);
    EXPECT_LT(m.joint_positions[Index(Joint::kRHip)].x(), 0.0);
    // legs straight: hip, knee and ankle on one vertical
    EXPECT_NEAR(m.joint_positions[Index(Joint::kLHip)].z(), m.joint_positions[Index(Joint::kLTalocrural)].z(), 1e-12);
  }
}

TEST(Body, StandingCentreOfMassIsAtAboutFiftySixPercentOfStature) {
  // standing CoM height is about 0.55-0.57 H in the literature (BIOMECH.md §5, [U])
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = PresetSkeleton(name);
    ModelPose m;
    ForwardKinematics(sk, Pose::Rest(sk), &m);
    const Vec3 com = CenterOfMass(sk, m);
    EXPECT_GT(com.y() / sk.stature, 0.54) << name;
    EXPECT_LT(com.y() / sk.stature, 0.59) << name;
    EXPECT_NEAR(com.x(), 0.0, 1e-12);
    // over the feet: between heel and toe
    EXPECT_GT(com.z(), m.site_positions[Index(Site::kLHeel)].z());
    EXPECT_LT(com.z(), m.site_positions[Index(Site::kLToeTip)].z());
  }
}

TEST(Body, StatureAndMassRescaleThePreset) {
  auto body = MakePresetBody("adult-male", 1.90, 90.0);
  ASSERT_TRUE(body);
  auto sk = BuildSkeleton(*body);
  ASSERT_TRUE(sk);
  EXPECT_NEAR(sk->stature, 1.90, 1e-12);
  EXPECT_NEAR(sk->total_mass, 90.0, 1e-9);
  Status scaled = ScaleBody(&*body, 1.60, 50.0);
  ASSERT_TRUE(scaled);
  sk = BuildSkeleton(*body);
  EXPECT_NEAR(sk->stature, 1.60, 1e-12);
  EXPECT_NEAR(sk->total_mass, 50.0, 1e-9);
}

TEST(Body, SetBodyValueOverridesOneOrBothSides) {
  auto body = *MakePresetBody("adult-female");
  ASSERT_TRUE(SetBodyValue(&body, "pelvis.mass", 40.0));
  EXPECT_EQ(body.segments[Index(Joint::kSacroiliac)].mass, 40.0);
  ASSERT_TRUE(SetBodyValue(&body, "thigh.length", 0.5));
  EXPECT_EQ(body.segments[Index(Joint::kLHip)].length, 0.5);
  EXPECT_EQ(body.segments[Index(Joint::kRHip)].length, 0.5);
  ASSERT_TRUE(SetBodyValue(&body, "r_upperarm.length", 0.4));
  EXPECT_EQ(body.segments[Index(Joint::kRShoulder)].length, 0.4);
  EXPECT_NE(body.segments[Index(Joint::kLShoulder)].length, 0.4);
  auto sk = BuildSkeleton(body);
  ASSERT_TRUE(sk);
  // longer thighs raise the body
  EXPECT_NEAR(sk->stature, 1.62 + 0.5 - 0.245 * 1.62, 1e-9);
  EXPECT_NEAR(sk->offsets[Index(Joint::kLKnee)].norm(), 0.5, 1e-12);
}

TEST(Body, InvalidValuesAreRejectedNamingTheField) {
  auto body = *MakePresetBody("adult-male");
  struct Case {
    const char* key;
    double value;
    const char* message;
  };
  const Case cases[] = {
      {"pelvis.mass", -1.0, "body.pelvis.mass = -1 kg is outside [0, 400] kg"},
      {"l_thigh.length", 0.0, "body.l_thigh.length = 0 m is outside (0, 2] m"},
      {"l_thigh.length", 3.0, "body.l_thigh.length = 3 m is outside (0, 2] m"},
      {"tail.mass", 1.0, "body.tail.mass: unknown segment 'tail'"},
      {"pelvis.width", 1.0, "body.pelvis.width: unknown field 'width' (fields: length, mass)"},
      {"pelvis", 1.0, "body.pelvis: expected body.<segment>.length or body.<segment>.mass"},
      {"pelvis.mass", std::nan(""), "body.pelvis.mass must be a finite number"},
  };
  for (const Case& c : cases) {
    Status s = SetBodyValue(&body, c.key, c.value);
    ASSERT_FALSE(s) << c.key;
    EXPECT_EQ(s.error().message.rfind(c.message, 0), 0u) << s.error().message;
  }
}

TEST(Body, BuildRejectsNonPhysicalBodies) {
  auto body = *MakePresetBody("adult-male");
  body.segments[Index(Joint::kLKnee)].length = -0.1;
  auto sk = BuildSkeleton(body);
  ASSERT_FALSE(sk);
  EXPECT_EQ(sk.error().message, "body.l_calf.length = -0.1 m: a segment length must be positive");
  body = *MakePresetBody("adult-male");
  body.segments[Index(Joint::kSkullbase)].mass = -2;
  sk = BuildSkeleton(body);
  ASSERT_FALSE(sk);
  EXPECT_EQ(sk.error().message, "body.skull.mass = -2 kg: a segment mass cannot be negative");
  for (SegmentSpec& s : body.segments) s.mass = 0.1;
  sk = BuildSkeleton(body);
  ASSERT_FALSE(sk);
  EXPECT_EQ(sk.error().message, "body: total mass 1.8 kg (sum of the segments) is outside [5, 400] kg");
}

TEST(Body, UnknownPresetAndBadStatureAreRejected) {
  auto body = MakePresetBody("giant");
  ASSERT_FALSE(body);
  EXPECT_EQ(body.error().message,
            "unknown body preset 'giant' (presets: adult-male, adult-female, tall-adult, short-adult, child)");
  body = MakePresetBody("adult-male", 3.0);
  ASSERT_FALSE(body);
  EXPECT_EQ(body.error().message, "body.stature = 3 m is outside [0.5, 2.6] m");
  body = MakePresetBody("adult-male", std::nullopt, 1.0);
  ASSERT_FALSE(body);
  EXPECT_EQ(body.error().message, "body.mass = 1 kg is outside [5, 400] kg");
}

}  // namespace
}  // namespace imhap
