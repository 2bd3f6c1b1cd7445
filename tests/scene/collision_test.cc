#include "imhap/scene/collision.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fixture.h"
#include "imhap/motion/motion.h"
#include "imhap/motion/sequence.h"

namespace imhap {
namespace {

Box MakeBox(const Vec3& center, const Vec3& size, double yaw = 0.0) {
  Box box;
  box.center = center;
  box.size = size;
  box.yaw = yaw;
  return box;
}

Capsule MakeCapsule(const Vec3& a, const Vec3& b, double radius) { return Capsule{a, b, radius}; }

// the least distance by sampling the axis, then a golden-section refinement of the best sample's
// bracket (the distance is convex along the axis)
double SampledDistance(const Capsule& c, const Box& box, int samples) {
  auto f = [&](double t) { return PointBoxDistance(c.a + t * (c.b - c.a), box) - c.radius; };
  int best = 0;
  double best_f = f(0.0);
  for (int i = 1; i <= samples; ++i) {
    if (const double v = f(double(i) / samples); v < best_f) best_f = v, best = i;
  }
  double lo = std::max(0.0, double(best - 1) / samples), hi = std::min(1.0, double(best + 1) / samples);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int k = 0; k < 100; ++k) {
    const double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    if (f(x1) < f(x2)) {
      hi = x2;
    } else {
      lo = x1;
    }
  }
  return std::min(best_f, f(0.5 * (lo + hi)));
}

// --- capsule to box distance ------------------------------------------------------------------

TEST(CapsuleBoxDistance, ParallelAboveTheTopFaceIsTheGapMinusTheRadius) {
  // top face at y = 1; the axis 0.3 m above it
  const Box box = MakeBox(Vec3(0.3, 0.5, -0.2), Vec3(2.0, 1.0, 1.5));
  Vec3 closest;
  const double d = CapsuleBoxDistance(MakeCapsule(Vec3(-0.5, 1.3, 0.0), Vec3(0.8, 1.3, 0.1), 0.1), box, &closest);
  EXPECT_NEAR(d, 0.2, 1e-12);
  EXPECT_NEAR(closest.y(), 1.3, 1e-12);
  // a capsule lying on the top face touches it
  EXPECT_NEAR(CapsuleBoxDistance(MakeCapsule(Vec3(-0.5, 1.1, 0.0), Vec3(0.8, 1.1, 0.1), 0.1), box), 0.0, 1e-12);
}

TEST(CapsuleBoxDistance, ACrossingCapsuleGivesMinusTheDepth) {
  const Box box = MakeBox(Vec3(0.0, 0.5, 0.0), Vec3(2.0, 1.0, 2.0));
  // through the centre: 0.5 below the top and bottom faces, plus the radius
  EXPECT_NEAR(CapsuleBoxDistance(MakeCapsule(Vec3(-2, 0.5, 0), Vec3(2, 0.5, 0), 0.1), box), -0.6, 1e-12);
  // 0.1 below the top face at its deepest
  EXPECT_NEAR(CapsuleBoxDistance(MakeCapsule(Vec3(-2, 0.9, 0.3), Vec3(2, 0.9, 0.3), 0.1), box), -0.2, 1e-12);
  // slanted down into the box from above: deepest at its end (0.5, 0.7, 0), 0.3 below the top
  // face and 0.5 inside the +x face
  Vec3 closest;
  EXPECT_NEAR(CapsuleBoxDistance(MakeCapsule(Vec3(2.5, 1.7, 0), Vec3(0.5, 0.7, 0), 0.05), box, &closest), -0.35,
              1e-12);
  IMHAP_EXPECT_VEC_NEAR(closest, Vec3(0.5, 0.7, 0), 1e-12);
  // wholly inside, ending at the centre: 0.5 deep
  EXPECT_NEAR(CapsuleBoxDistance(MakeCapsule(Vec3(0.8, 0.5, 0), Vec3(0, 0.5, 0), 0.0), box), -0.5, 1e-12);
}

TEST(CapsuleBoxDistance, AYawedBoxAt45DegreesPresentsItsEdge) {
  // a unit cube turned 45 degrees: its vertical edge at local (0.5, 0.5) is at world x + sqrt(0.5)
  const Box box = MakeBox(Vec3(1.0, 0.5, 2.0), Vec3(1.0, 1.0, 1.0), kPi / 4);
  Vec3 closest;
  const double d = CapsuleBoxDistance(MakeCapsule(Vec3(2.0, 0.2, 2.0), Vec3(2.0, 0.8, 2.0), 0.05), box, &closest);
  EXPECT_NEAR(d, 1.0 - std::sqrt(0.5) - 0.05, 1e-12);
  EXPECT_NEAR(closest.x(), 2.0, 1e-12);
  // the face whose normal is local +z, world (sin, 0, cos) of the yaw: a capsule along the face
  // 0.3 m out from it
  const Vec3 normal(std::sin(kPi / 4), 0.0, std::cos(kPi / 4));
  const Vec3 along(std::cos(kPi / 4), 0.0, -std::sin(kPi / 4));
  const Vec3 mid = box.center + 0.8 * normal;
  EXPECT_NEAR(CapsuleBoxDistance(MakeCapsule(mid - 0.3 * along, mid + 0.3 * along, 0.1), box), 0.2, 1e-12);
  // the same capsule by an unturned box passes its vertical edge at local (0.5, 0.5): the
  // capsule's middle, 0.8 sqrt(0.5) from the centre along both x and z, is nearest it
  const Box straight = MakeBox(box.center, box.size);
  const double beyond = 0.8 * std::sqrt(0.5) - 0.5;
  EXPECT_NEAR(CapsuleBoxDistance(MakeCapsule(mid - 0.3 * along, mid + 0.3 * along, 0.1), straight, &closest),
              std::sqrt(2.0) * beyond - 0.1, 1e-12);
  IMHAP_EXPECT_VEC_NEAR(closest, mid, 1e-12);
}

TEST(CapsuleBoxDistance, EdgesAndCornersByHand) {
  const Box cube = MakeBox(Vec3::Zero(), Vec3(2.0, 2.0, 2.0));
  Vec3 closest;
  // pointing away from the corner (1, 1, 1): its end is nearest
  EXPECT_NEAR(CapsuleBoxDistance(MakeCapsule(Vec3(2, 2, 2), Vec3(3, 3, 5), 0.1), cube, &closest),
              std::sqrt(3.0) - 0.1, 1e-12);
  IMHAP_EXPECT_VEC_NEAR(closest, Vec3(2, 2, 2), 1e-12);
  // across the edge x = y = 1: the line x + y = 4.5 is 2.5 / sqrt(2) from it, at (2.25, 2.25)
  EXPECT_NEAR(CapsuleBoxDistance(MakeCapsule(Vec3(3, 1.5, 0), Vec3(1.5, 3, 0), 0.1), cube, &closest),
              2.5 / std::sqrt(2.0) - 0.1, 1e-12);
  IMHAP_EXPECT_VEC_NEAR(closest, Vec3(2.25, 2.25, 0), 1e-12);
  // parallel to the edge x = z = 1
  EXPECT_NEAR(CapsuleBoxDistance(MakeCapsule(Vec3(1.5, -3, 1.5), Vec3(1.5, 3, 1.5), 0.2), cube),
              std::sqrt(0.5) - 0.2, 1e-12);
  // past the corner (1, 1, 1): the point (2 - s, 1 + s, 3) is (1 - s, s, 2) beyond the three
  // faces, least at s = 0.5
  EXPECT_NEAR(CapsuleBoxDistance(MakeCapsule(Vec3(2, 1, 3), Vec3(1, 2, 3), 0.0), cube, &closest),
              std::sqrt(0.5 + 4.0), 1e-12);
  IMHAP_EXPECT_VEC_NEAR(closest, Vec3(1.5, 1.5, 3), 1e-12);
  // a point capsule is a sphere
  EXPECT_NEAR(CapsuleBoxDistance(MakeCapsule(Vec3(1, 3, 0.5), Vec3(1, 3, 0.5), 0.5), cube), 1.5, 1e-12);
  EXPECT_NEAR(CapsuleBoxDistance(MakeCapsule(Vec3(0.2, 0.5, 0), Vec3(0.2, 0.5, 0), 0.1), cube), -0.6, 1e-12);
}

TEST(CapsuleBoxDistance, MatchesBruteForceSampling) {
  auto rng = test::Rng(7);
  for (int n = 0; n < 300; ++n) {
    const Box box = MakeBox(Vec3(test::Uniform(rng, -1, 1), test::Uniform(rng, 0, 1), test::Uniform(rng, -1, 1)),
                            Vec3(test::Uniform(rng, 0.05, 1.5), test::Uniform(rng, 0.05, 1.5),
                                 test::Uniform(rng, 0.05, 1.5)),
                            test::Uniform(rng, -kPi, kPi));
    // ends near the box so that about half of the capsules touch it
    const Vec3 a(test::Uniform(rng, -1.5, 1.5), test::Uniform(rng, -0.5, 1.5), test::Uniform(rng, -1.5, 1.5));
    const Vec3 b = a + Vec3(test::Uniform(rng, -1, 1), test::Uniform(rng, -1, 1), test::Uniform(rng, -1, 1));
    const Capsule capsule = MakeCapsule(a, b, test::Uniform(rng, 0.0, 0.15));
    Vec3 closest;
    const double d = CapsuleBoxDistance(capsule, box, &closest);
    EXPECT_NEAR(d, SampledDistance(capsule, box, 2000), 1e-9) << "case " << n;
    // the reported axis point reaches the distance
    EXPECT_NEAR(PointBoxDistance(closest, box) - capsule.radius, d, 1e-12) << "case " << n;
  }
}

TEST(CapsuleBoxDistance, IsSymmetric) {
  auto rng = test::Rng(11);
  for (int n = 0; n < 200; ++n) {
    const Box box = MakeBox(Vec3(test::Uniform(rng, -1, 1), test::Uniform(rng, 0, 1), test::Uniform(rng, -1, 1)),
                            Vec3(test::Uniform(rng, 0.1, 1), test::Uniform(rng, 0.1, 1), test::Uniform(rng, 0.1, 1)),
                            test::Uniform(rng, -kPi, kPi));
    const Vec3 a(test::Uniform(rng, -1.5, 1.5), test::Uniform(rng, -0.5, 1.5), test::Uniform(rng, -1.5, 1.5));
    const Vec3 b(test::Uniform(rng, -1.5, 1.5), test::Uniform(rng, -0.5, 1.5), test::Uniform(rng, -1.5, 1.5));
    const double d = CapsuleBoxDistance(MakeCapsule(a, b, 0.05), box);
    // the ends swapped
    EXPECT_NEAR(CapsuleBoxDistance(MakeCapsule(b, a, 0.05), box), d, 1e-12);
    // mirrored across x = 0: the yaw changes sign
    const Eigen::Vector3d m(-1, 1, 1);
    const Box mirrored = MakeBox(box.center.cwiseProduct(m), box.size, -box.yaw);
    EXPECT_NEAR(CapsuleBoxDistance(MakeCapsule(a.cwiseProduct(m), b.cwiseProduct(m), 0.05), mirrored), d, 1e-12);
    // everything turned about +Y and moved: the box's yaw adds
    const double turn = test::Uniform(rng, -kPi, kPi);
    const Quat q = YawRotation(turn);
    const Vec3 move(0.3, -0.2, 1.1);
    const Box turned = MakeBox(q * box.center + move, box.size, box.yaw + turn);
    EXPECT_NEAR(CapsuleBoxDistance(MakeCapsule(q * a + move, q * b + move, 0.05), turned), d, 1e-12);
  }
}

// --- capsule model ------------------------------------------------------------------------------

const Capsule& CapsuleOf(const CapsuleModel& model, std::span<const Capsule> capsules, std::string_view segment) {
  for (int i = 0; i < model.size(); ++i) {
    if (model.segments[i].segment == segment) return capsules[i];
  }
  ADD_FAILURE() << "no capsule for " << segment;
  return capsules[0];
}

std::vector<Capsule> RestCapsules(const Skeleton& skeleton, const CapsuleModel& model) {
  ModelPose rest;
  ForwardKinematics(skeleton, Pose::Rest(skeleton), &rest);
  std::vector<Capsule> capsules(model.size());
  PoseCapsules(model, rest, capsules);
  return capsules;
}

TEST(CapsuleModel, AdultMaleRadiiArePlausible) {
  const Skeleton skeleton = test::PresetSkeleton("adult-male");
  const CapsuleModel model = MakeCapsuleModel(skeleton);
  ASSERT_EQ(model.size(), 17);
  // every segment but the sacrum, in joint order
  for (int i = 0; i < model.size(); ++i) {
    EXPECT_EQ(model.segments[i].segment, kSegmentNames[i + 1]);
    EXPECT_EQ(Index(model.segments[i].joint), i + 1);
  }
  struct Range {
    std::string_view segment;
    double lo, hi;
  };
  for (const Range& r : {Range{"pelvis", 0.09, 0.14}, Range{"l5", 0.09, 0.15}, Range{"skull", 0.07, 0.10},
                         Range{"l_thigh", 0.06, 0.10}, Range{"r_thigh", 0.06, 0.10}, Range{"l_calf", 0.04, 0.065},
                         Range{"l_upperarm", 0.035, 0.055}, Range{"l_forearm", 0.03, 0.05},
                         Range{"r_hand", 0.02, 0.04}, Range{"l_hindfoot", 0.015, 0.035},
                         Range{"r_middistal", 0.015, 0.035}}) {
    bool found = false;
    for (const CapsuleSegment& s : model.segments) {
      if (s.segment != r.segment) continue;
      found = true;
      EXPECT_GE(s.radius, r.lo) << s.segment;
      EXPECT_LE(s.radius, r.hi) << s.segment;
    }
    EXPECT_TRUE(found) << r.segment;
  }
  // the thigh by hand: 7.5 kg over 0.4288 m of body density
  EXPECT_NEAR(model.segments[1].radius,
              std::sqrt(skeleton.segment_mass[Index(Joint::kLHip)] /
                        (kBodyDensity * kPi * skeleton.segment_length[Index(Joint::kLHip)])),
              1e-12);
  EXPECT_NEAR(model.segments[3].radius, kFootRadiusPerBreadth * skeleton.foot_breadth, 1e-12);
}

TEST(CapsuleModel, RestPoseTopIsTheStatureAndTheFeetStandOnTheFloor) {
  for (const std::string& name : test::PresetNames()) {
    const Skeleton skeleton = test::PresetSkeleton(name);
    const CapsuleModel model = MakeCapsuleModel(skeleton);
    const std::vector<Capsule> capsules = RestCapsules(skeleton, model);
    EXPECT_NEAR(CapsulesTop(capsules), skeleton.stature, 1e-9) << name;
    const Capsule& skull = CapsuleOf(model, capsules, "skull");
    EXPECT_NEAR(std::max(skull.a.y(), skull.b.y()) + skull.radius, skeleton.stature, 1e-9) << name;
    // nothing below the floor; the feet touch it
    double lowest = 1.0;
    for (const Capsule& c : capsules) lowest = std::min(lowest, std::min(c.a.y(), c.b.y()) - c.radius);
    EXPECT_GE(lowest, -1e-3) << name;
    for (std::string_view foot : {"l_hindfoot", "l_middistal", "r_hindfoot", "r_middistal"}) {
      const Capsule& c = CapsuleOf(model, capsules, foot);
      EXPECT_GE(std::min(c.a.y(), c.b.y()) - c.radius, -1e-12) << name << " " << foot;
      EXPECT_LE(std::min(c.a.y(), c.b.y()) - c.radius, 1e-12) << name << " " << foot;
    }
    // the hands end at the finger tips, the toes at the toe tips
    ModelPose rest;
    ForwardKinematics(skeleton, Pose::Rest(skeleton), &rest);
    const Capsule& hand = CapsuleOf(model, capsules, "l_hand");
    EXPECT_NEAR(hand.b.y() - hand.radius, rest.site_positions[Index(Site::kLHandTip)].y(), 1e-12) << name;
    const Capsule& toe = CapsuleOf(model, capsules, "r_middistal");
    EXPECT_NEAR(toe.b.z() + toe.radius, rest.site_positions[Index(Site::kRToeTip)].z(), 1e-12) << name;
    // the trunk ends at the skullbase
    const Capsule& trunk = CapsuleOf(model, capsules, "l5");
    EXPECT_NEAR(trunk.b.y() + trunk.radius, rest.joint_positions[Index(Joint::kSkullbase)].y(), 1e-12) << name;
  }
}

TEST(CapsuleModel, BodyHalfWidthIsTheUpperArmsOuterSide) {
  const Skeleton skeleton = test::PresetSkeleton("adult-male");
  const CapsuleModel model = MakeCapsuleModel(skeleton);
  const double half = BodyHalfWidth(model, skeleton);
  EXPECT_GE(half, 0.18);
  EXPECT_LE(half, 0.30);
  const std::vector<Capsule> capsules = RestCapsules(skeleton, model);
  const Capsule& arm = CapsuleOf(model, capsules, "l_upperarm");
  EXPECT_NEAR(half, arm.a.x() + arm.radius, 1e-12);
}

TEST(CapsuleModel, CapsulesAreRigidOnTheirSegments) {
  const Skeleton skeleton = test::PresetSkeleton("adult-female");
  const CapsuleModel model = MakeCapsuleModel(skeleton);
  ModelPose rest;
  ForwardKinematics(skeleton, Pose::Rest(skeleton), &rest);
  const std::vector<Capsule> at_rest = RestCapsules(skeleton, model);
  auto rng = test::Rng(3);
  for (int n = 0; n < 20; ++n) {
    Pose pose = Pose::Rest(skeleton);
    pose.root_translation += Vec3(test::Uniform(rng, -2, 2), 0.0, test::Uniform(rng, -2, 2));
    for (Quat& q : pose.rotations) q = test::RandomRotation(rng);
    ModelPose model_pose;
    ForwardKinematics(skeleton, pose, &model_pose);
    std::vector<Capsule> posed(model.size());
    PoseCapsules(model, model_pose, posed);
    // both ends in the segment joint's frame are where they are at rest
    for (int i = 0; i < model.size(); ++i) {
      const int j = Index(model.segments[i].joint);
      const Quat joint_from_world = model_pose.joint_orientations[j].conjugate();
      for (const auto& [end, rest_end] : {std::pair{posed[i].a, at_rest[i].a}, std::pair{posed[i].b, at_rest[i].b}}) {
        IMHAP_EXPECT_VEC_NEAR(joint_from_world * (end - model_pose.joint_positions[j]),
                              rest_end - rest.joint_positions[j], 1e-12);
      }
      EXPECT_EQ(posed[i].radius, model.segments[i].radius);
    }
  }
}

// --- clip checks --------------------------------------------------------------------------------

const Skeleton& AdultMale() {
  static const Skeleton skeleton = test::PresetSkeleton("adult-male");
  return skeleton;
}

Clip Walk(int steps) {
  const std::vector<ParamSetting> settings = {{"steps", std::to_string(steps)}};
  auto clip = GenerateMotion("walk", AdultMale(), settings, {60});
  EXPECT_TRUE(clip.has_value()) << clip.error().message;
  return *clip;
}

// every pair at every frame
CollisionReport BruteForce(const Clip& clip, std::span<const CollisionObject> objects, double margin) {
  const CapsuleModel model = MakeCapsuleModel(clip.skeleton);
  std::vector<Capsule> capsules(model.size());
  CollisionReport r;
  for (int f = 0; f < int(clip.frames.size()); ++f) {
    PoseCapsules(model, clip.frames[f].model, capsules);
    bool below = false;
    for (const CollisionObject& o : objects) {
      bool exempt = false;
      for (const auto& [first, last] : o.exempt_frames) exempt |= f >= first && f <= last;
      if (exempt) continue;
      for (int i = 0; i < model.size(); ++i) {
        const double d = CapsuleBoxDistance(capsules[i], o.box);
        below |= d < margin;
        if (d < r.min_distance) {
          r.min_distance = d, r.frame = f, r.object = o.name, r.segment = std::string(model.segments[i].segment);
        }
      }
    }
    if (below) {
      ++r.frames_below_margin;
      if (r.first_frame_below_margin < 0) r.first_frame_below_margin = f;
    }
  }
  return r;
}

void ExpectSameReport(const CollisionReport& r, const CollisionReport& expected) {
  EXPECT_NEAR(r.min_distance, expected.min_distance, 1e-12);
  EXPECT_EQ(r.frame, expected.frame);
  EXPECT_EQ(r.segment, expected.segment);
  EXPECT_EQ(r.object, expected.object);
  EXPECT_EQ(r.frames_below_margin, expected.frames_below_margin);
  EXPECT_EQ(r.first_frame_below_margin, expected.first_frame_below_margin);
}

TEST(CheckClipCollisions, ABoxBesideTheWalkMatchesBruteForce) {
  const Clip clip = Walk(4);
  // the walk goes along +Z from the origin; the box's inner face is 0.5 m to the left (+x)
  const std::vector<CollisionObject> objects = {{"cabinet", MakeBox(Vec3(0.7, 0.6, 1.3), Vec3(0.4, 1.2, 0.8)), {}}};
  const CollisionReport r = CheckClipCollisions(clip, objects, 0.05);
  ExpectSameReport(r, BruteForce(clip, objects, 0.05));
  // 0.5 m less the body's half width, give or take the sway and arm swing
  EXPECT_GT(r.min_distance, 0.15);
  EXPECT_LT(r.min_distance, 0.35);
  EXPECT_EQ(r.object, "cabinet");
  EXPECT_EQ(r.segment.substr(0, 2), "l_");
  EXPECT_EQ(r.frames_below_margin, 0);
  EXPECT_EQ(r.first_frame_below_margin, -1);
  // a margin just above the minimum counts the frames that come that close
  const double margin = r.min_distance + 0.01;
  const CollisionReport close = CheckClipCollisions(clip, objects, margin);
  ExpectSameReport(close, BruteForce(clip, objects, margin));
  EXPECT_GT(close.frames_below_margin, 0);
  EXPECT_LE(close.first_frame_below_margin, r.frame);
}

TEST(CheckClipCollisions, ManyBoxesMatchBruteForce) {
  const Clip clip = Walk(6);
  auto rng = test::Rng(5);
  std::vector<CollisionObject> objects;
  for (int n = 0; n < 30; ++n) {
    const double side = n % 2 == 0 ? 1.0 : -1.0;
    objects.push_back({"box " + std::to_string(n),
                       MakeBox(Vec3(side * test::Uniform(rng, 0.3, 2.0), test::Uniform(rng, 0.2, 2.0),
                                    test::Uniform(rng, -1.0, 5.0)),
                               Vec3(test::Uniform(rng, 0.1, 0.8), test::Uniform(rng, 0.1, 1.0),
                                    test::Uniform(rng, 0.1, 0.8)),
                               test::Uniform(rng, -kPi, kPi)),
                       {}});
  }
  objects[7].exempt_frames = {{10, 40}, {100, 120}};
  for (const double margin : {0.0, 0.05, 0.3, 1.0}) {
    SCOPED_TRACE(margin);
    ExpectSameReport(CheckClipCollisions(clip, objects, margin), BruteForce(clip, objects, margin));
  }
}

TEST(CheckClipCollisions, ABoxInTheWayPenetrates) {
  const Clip clip = Walk(4);
  // knee high, across the path 1.5 m ahead
  const std::vector<CollisionObject> objects = {
      {"bench", MakeBox(Vec3(0.0, 0.25, 1.5), Vec3(1.0, 0.5, 0.2)), {}},
      {"lamp", MakeBox(Vec3(-1.5, 1.0, 1.0), Vec3(0.3, 2.0, 0.3)), {}}};
  const CollisionReport r = CheckClipCollisions(clip, objects, 0.05);
  ExpectSameReport(r, BruteForce(clip, objects, 0.05));
  EXPECT_LT(r.min_distance, -0.05);
  EXPECT_EQ(r.object, "bench");
  EXPECT_GT(r.frames_below_margin, 10);
  EXPECT_GT(r.first_frame_below_margin, 0);
  EXPECT_LT(r.first_frame_below_margin, r.frame);
}

TEST(CheckClipCollisions, ExemptFramesAreNotChecked) {
  const Clip clip = Walk(4);
  const int last = int(clip.frames.size()) - 1;
  std::vector<CollisionObject> objects = {{"bench", MakeBox(Vec3(0.0, 0.25, 1.5), Vec3(1.0, 0.5, 0.2)), {}}};
  const CollisionReport all = CheckClipCollisions(clip, objects, 0.05);
  // exempt the whole clip: nothing is checked
  objects[0].exempt_frames = {{0, last}};
  const CollisionReport none = CheckClipCollisions(clip, objects, 0.05);
  EXPECT_EQ(none.min_distance, std::numeric_limits<double>::infinity());
  EXPECT_EQ(none.frame, -1);
  EXPECT_EQ(none.frames_below_margin, 0);
  EXPECT_EQ(none.first_frame_below_margin, -1);
  // exempt the frames that come within the margin, and one more on each side
  const int first_below = all.first_frame_below_margin;
  const int last_below = first_below + all.frames_below_margin - 1;  // one contiguous range
  objects[0].exempt_frames = {{first_below - 1, last_below + 1}};
  const CollisionReport around = CheckClipCollisions(clip, objects, 0.05);
  ExpectSameReport(around, BruteForce(clip, objects, 0.05));
  EXPECT_EQ(around.frames_below_margin, 0);
  EXPECT_GE(around.min_distance, 0.05);
  EXPECT_TRUE(around.frame < first_below - 1 || around.frame > last_below + 1) << around.frame;
  // part of the range: only the frames outside it count
  objects[0].exempt_frames = {{first_below, first_below + 4}};
  const CollisionReport part = CheckClipCollisions(clip, objects, 0.05);
  ExpectSameReport(part, BruteForce(clip, objects, 0.05));
  EXPECT_EQ(part.frames_below_margin, all.frames_below_margin - 5);
  EXPECT_EQ(part.first_frame_below_margin, first_below + 5);
}

TEST(CheckClipCollisions, NothingToCheckGivesInfinity) {
  const CollisionReport r = CheckClipCollisions(Walk(1), {}, 0.05);
  EXPECT_EQ(r.min_distance, std::numeric_limits<double>::infinity());
  EXPECT_EQ(r.frame, -1);
  EXPECT_TRUE(r.segment.empty());
  EXPECT_TRUE(r.object.empty());
}

// --- scene objects ------------------------------------------------------------------------------

// a scene chair under a clip chair, seat 0.42 deep
SceneChair ChairAt(const std::string& name, const Chair& c) {
  SceneChair chair;
  chair.name = name;
  chair.facing = c.facing;
  chair.seat_height = c.seat_front.y();
  chair.position = Vec2(c.seat_front.x(), c.seat_front.z()) - 0.5 * chair.seat_depth * HeadingDirection(c.facing);
  return chair;
}

const CollisionObject& Named(const std::vector<CollisionObject>& objects, const std::string& name) {
  for (const CollisionObject& o : objects) {
    if (o.name == name) return o;
  }
  ADD_FAILURE() << "no object " << name;
  return objects.front();
}

TEST(SceneCollisionObjects, ObstaclesAndBothBoxesOfEachChair) {
  Scene scene;
  scene.obstacles.push_back({"table", ObstacleKind::kOverhead, MakeBox(Vec3(2, 0.7, 1), Vec3(1, 0.05, 0.6)), ""});
  scene.obstacles.push_back({"pillar", ObstacleKind::kBlocking, MakeBox(Vec3(-1, 1.5, 3), Vec3(0.4, 3, 0.4), 0.3), ""});
  SceneChair chair;
  chair.name = "armchair";
  chair.position = Vec2(1, 2);
  chair.facing = 0.5;
  SceneChair stool = chair;
  stool.name = "stool";
  stool.position = Vec2(-2, 0);
  stool.back_height = 0.0;
  scene.chairs = {chair, stool};
  const std::vector<CollisionObject> objects = SceneCollisionObjects(scene, Clip());
  ASSERT_EQ(objects.size(), 5u);
  EXPECT_EQ(objects[0].name, "table");
  EXPECT_EQ(objects[1].name, "pillar");
  EXPECT_EQ(objects[1].box.yaw, 0.3);
  EXPECT_EQ(objects[2].name, "armchair");
  IMHAP_EXPECT_VEC_NEAR(objects[2].box.center, chair.seat_box().center, 0.0);
  EXPECT_EQ(objects[3].name, "armchair backrest");
  IMHAP_EXPECT_VEC_NEAR(objects[3].box.size, chair.back_box().size, 0.0);
  EXPECT_EQ(objects[4].name, "stool");
  for (const CollisionObject& o : objects) EXPECT_TRUE(o.exempt_frames.empty()) << o.name;
}

TEST(SceneCollisionObjects, AStandUpExemptsItsChairOnly) {
  auto generated = GenerateMotion("stand-up", AdultMale(), {}, {60});
  ASSERT_TRUE(generated.has_value());
  Clip clip = *generated;
  PlaceClip(&clip, Vec3(1.5, 0.0, -0.7), 0.6);
  ASSERT_EQ(clip.chairs.size(), 1u);
  const int last = int(clip.frames.size()) - 1;

  Scene scene;
  scene.chairs.push_back(ChairAt("desk chair", clip.chairs[0]));
  SceneChair other = ChairAt("other", clip.chairs[0]);
  other.position += Vec2(2.0, 0.0);
  scene.chairs.push_back(other);
  // a chair in the same place but 2 cm higher, and one 6 cm to the side, are other chairs
  SceneChair higher = ChairAt("higher", clip.chairs[0]);
  higher.seat_height += 0.02;
  scene.chairs.push_back(higher);
  SceneChair beside = ChairAt("beside", clip.chairs[0]);
  beside.position += Vec2(0.06, 0.0);
  scene.chairs.push_back(beside);

  const std::vector<CollisionObject> objects = SceneCollisionObjects(scene, clip);
  ASSERT_EQ(objects.size(), 8u);
  const std::vector<std::pair<int, int>> whole = {{0, last}};
  EXPECT_EQ(Named(objects, "desk chair").exempt_frames, whole);
  EXPECT_EQ(Named(objects, "desk chair backrest").exempt_frames, whole);
  for (const char* name : {"other", "other backrest", "higher", "higher backrest", "beside", "beside backrest"}) {
    EXPECT_TRUE(Named(objects, name).exempt_frames.empty()) << name;
  }

  // sitting on the chair goes into its seat box; exempt, the other chair is the nearest
  const std::vector<CollisionObject> desk_chair = {{"desk chair", scene.chairs[0].seat_box(), {}}};
  EXPECT_LT(CheckClipCollisions(clip, desk_chair, 0.05).min_distance, 0.0);
  const std::vector<CollisionObject> two = {Named(objects, "desk chair"), Named(objects, "desk chair backrest"),
                                            Named(objects, "other"), Named(objects, "other backrest")};
  const CollisionReport r = CheckClipCollisions(clip, two, 0.05);
  EXPECT_EQ(r.object.substr(0, 5), "other");
  EXPECT_GT(r.min_distance, 0.5);
}

TEST(SceneCollisionObjects, EachSeatedMotionExemptsTheChairItUses) {
  const std::vector<SequenceStep> steps = {
      {"stand-up", {}, "s0"}, {"walk", {{"steps", "3"}}, "s1"}, {"sit-down", {}, "s2"}, {"stand-up", {}, "s3"}};
  auto generated = GenerateSequence(AdultMale(), steps, {60});
  ASSERT_TRUE(generated.has_value()) << generated.error().message;
  const Clip& clip = *generated;
  // the second stand-up leaves the chair the sit-down went to: two chairs for three motions
  ASSERT_EQ(clip.chairs.size(), 2u);
  ASSERT_EQ(clip.motions.size(), 4u);

  Scene scene;
  scene.chairs = {ChairAt("first", clip.chairs[0]), ChairAt("second", clip.chairs[1])};
  const std::vector<CollisionObject> objects = SceneCollisionObjects(scene, clip);
  const MotionRecord& up = clip.motions[0];
  const MotionRecord& walk = clip.motions[1];
  const MotionRecord& down = clip.motions[2];
  const MotionRecord& up_again = clip.motions[3];
  // each chair while sitting on it, and the walk away from it and up to it
  EXPECT_EQ(Named(objects, "first").exempt_frames, (std::vector<std::pair<int, int>>{{up.first_frame, walk.last_frame}}));
  EXPECT_EQ(Named(objects, "second").exempt_frames,
            (std::vector<std::pair<int, int>>{{walk.first_frame, down.last_frame},
                                              {up_again.first_frame, up_again.last_frame}}));
  EXPECT_EQ(down.first_frame, walk.last_frame);
  EXPECT_EQ(Named(objects, "second backrest").exempt_frames, Named(objects, "second").exempt_frames);
}

TEST(CheckClipCollisions, FrameRangesMergedAreTheWholeCheck) {
  // a walk among boxes checked in pieces of frames, each bounded by the least distance so far, and
  // merged, against one check of the whole clip
  const Clip clip = Walk(6);
  std::mt19937_64 rng = test::Rng(71);
  std::vector<CollisionObject> objects;
  for (int i = 0; i < 12; ++i) {
    const Vec3 center(test::Uniform(rng, -1.0, 1.0), test::Uniform(rng, 0.1, 1.8), test::Uniform(rng, -0.5, 5.0));
    objects.push_back({"box " + std::to_string(i), MakeBox(center, Vec3(0.3, 0.3, 0.3), test::Uniform(rng, -1.0, 1.0)), {}});
  }
  objects[3].exempt_frames = {{10, 60}};
  const CapsuleModel model = MakeCapsuleModel(clip.skeleton);
  for (double margin : {0.0, 0.05, 0.3}) {
    const CollisionReport whole = CheckClipCollisions(clip, model, objects, margin);
    CollisionReport merged;
    const int last = int(clip.frames.size()) - 1;
    for (int first = 0; first <= last; first += 37) {
      MergeCollisionReport(&merged, CheckClipCollisions(clip, model, objects, margin, first, std::min(last, first + 36),
                                                        merged.min_distance));
    }
    EXPECT_EQ(merged.min_distance, whole.min_distance) << margin;
    EXPECT_EQ(merged.frame, whole.frame);
    EXPECT_EQ(merged.segment, whole.segment);
    EXPECT_EQ(merged.object, whole.object);
    EXPECT_EQ(merged.frames_below_margin, whole.frames_below_margin);
    EXPECT_EQ(merged.first_frame_below_margin, whole.first_frame_below_margin);
  }
  // a bound below every distance: nothing is placed, the frames below the margin still counted
  const CollisionReport bounded = CheckClipCollisions(clip, model, objects, 0.3, 0, -1, -1.0);
  EXPECT_EQ(bounded.frame, -1);
  EXPECT_EQ(bounded.frames_below_margin, CheckClipCollisions(clip, model, objects, 0.3).frames_below_margin);
}

}  // namespace
}  // namespace imhap
