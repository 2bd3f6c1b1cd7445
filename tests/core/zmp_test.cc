#include "imhap/core/zmp.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "fixture.h"
#include "imhap/core/body.h"
#include "imhap/core/quality.h"
#include "imhap/motion/motion.h"

namespace imhap {
namespace {

constexpr std::uint32_t kFeet =
    (1u << Index(Site::kLHeel)) | (1u << Index(Site::kLToeTip)) | (1u << Index(Site::kRHeel)) | (1u << Index(Site::kRToeTip));

// a clip of `frames` frames at `fps` whose pose at time t is `pose_at(t)`
template <typename F>
Clip MakeClip(const Skeleton& sk, int frames, double fps, F pose_at) {
  Clip clip;
  clip.fps = fps;
  clip.skeleton = sk;
  for (int i = 0; i < frames; ++i) {
    ClipFrame f;
    f.time = i / fps;
    f.pose = pose_at(f.time);
    ForwardKinematics(sk, f.pose, &f.model);
    f.com = CenterOfMass(sk, f.model);
    f.contacts = kFeet;
    clip.frames.push_back(f);
  }
  return clip;
}

// a skeleton with all its mass in one segment
Skeleton OneMassSkeleton(Joint joint, double mass, const Vec3& com) {
  Skeleton sk = test::PresetSkeleton("adult-male");
  sk.segment_mass.fill(0.0);
  sk.segment_mass[Index(joint)] = mass;
  sk.segment_com[Index(joint)] = com;
  sk.total_mass = mass;
  return sk;
}

// a pose with every joint bent by a smooth function of time (all three axes)
Pose WavingPose(const Skeleton& sk, double t) {
  Pose p = Pose::Rest(sk);
  p.root_translation += Vec3(0.1 * std::sin(1.3 * t), 0.03 * std::sin(2.1 * t), 0.4 * t + 0.05 * t * t);
  for (int j = 0; j < kJointCount; ++j) {
    const double a = 0.3 + 0.05 * j;
    p.rotations[j] = Quat(Eigen::AngleAxisd(a * std::sin(2.0 * t + j), Vec3::UnitX()) *
                          Eigen::AngleAxisd(0.5 * a * std::sin(1.7 * t + 2 * j), Vec3::UnitY()) *
                          Eigen::AngleAxisd(0.4 * a * std::cos(2.3 * t + j), Vec3::UnitZ()));
  }
  return p;
}

TEST(SegmentInertia, DempsterRadiiAndPrincipalAxes) {
  const Skeleton sk = test::PresetSkeleton("adult-male");
  // thigh: transverse radius 0.323 L about the CoM (Winter Table 4.1), axis along the thigh
  const int thigh = Index(Joint::kLHip);
  const SegmentGyration g = SegmentGyrationOf(sk, thigh);
  EXPECT_NEAR(g.transverse, 0.323 * sk.segment_length[thigh], 1e-12);
  IMHAP_EXPECT_VEC_NEAR(g.axis, Vec3(0, -1, 0), 1e-12);
  // axial from the equivalent cylinder: r² = 4 k_t² − L²/3, k_a² = r²/2
  const double L = sk.segment_length[thigh];
  EXPECT_NEAR(g.axial, std::sqrt(0.5 * (4 * std::pow(0.323 * L, 2) - L * L / 3)), 1e-12);
  EXPECT_GT(g.axial, 0.05);
  EXPECT_LT(g.axial, g.transverse);
  const Eigen::Matrix3d i = SegmentInertia(sk, thigh);
  const double m = sk.segment_mass[thigh];
  EXPECT_NEAR(i(0, 0), m * g.transverse * g.transverse, 1e-12);
  EXPECT_NEAR(i(2, 2), m * g.transverse * g.transverse, 1e-12);
  EXPECT_NEAR(i(1, 1), m * g.axial * g.axial, 1e-12);
  EXPECT_NEAR(i(0, 1), 0.0, 1e-15);
  // adult-male thigh: 7.5 kg, L = 0.4288 m: I_t = 7.5 (0.323 × 0.4288)² ≈ 0.1439 kg m²
  EXPECT_NEAR(i(0, 0), 0.1439, 5e-4);
  // the foot's axis is the slanted ankle -> ball line; inertia symmetric positive definite
  for (int j = 0; j < kJointCount; ++j) {
    const Eigen::Matrix3d ij = SegmentInertia(sk, j);
    EXPECT_LT((ij - ij.transpose()).norm(), 1e-15) << kSegmentNames[j];
    if (sk.segment_mass[j] > 0) {
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(ij).eigenvalues().minCoeff(), 0.0) << kSegmentNames[j];
    }
  }
  const SegmentGyration foot = SegmentGyrationOf(sk, Index(Joint::kRTalocrural));
  EXPECT_GT(foot.axis.z(), 0.5);
  EXPECT_LT(foot.axis.y(), -0.1);
  // torso cylinders: pelvis and l5 have positive radii
  EXPECT_GT(SegmentGyrationOf(sk, Index(Joint::kVl5)).transverse, 0.1);
  EXPECT_GT(SegmentGyrationOf(sk, Index(Joint::kSacroiliac)).transverse, 0.05);
}

TEST(Zmp, StaticPoseIsTheComProjection) {
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = test::PresetSkeleton(name);
    auto rng = test::Rng(7);
    Pose pose = Pose::Rest(sk);
    for (int j = 1; j < kJointCount; ++j) pose.rotations[j] = Quat::Identity().slerp(0.2, test::RandomRotation(rng));
    const Clip clip = MakeClip(sk, 5, 60.0, [&](double) { return pose; });
    const std::vector<Vec3> zmp = ComputeZmp(clip);
    ASSERT_EQ(zmp.size(), 5u);
    for (const Vec3& p : zmp) {
      IMHAP_EXPECT_VEC_NEAR(p, Vec3(clip.frames[0].com.x(), 0, clip.frames[0].com.z()), 1e-12);
    }
  }
}

TEST(Zmp, PointMassAcceleratingShiftsTheZmpByMinusHOverGTimesA) {
  const double h = 0.95;
  const Vec3 a(0.8, 0.0, -1.7);  // m/s², horizontal
  const Skeleton sk = OneMassSkeleton(Joint::kHumanoidRoot, 70.0, Vec3(0, 0.1, 0));
  const Clip clip = MakeClip(sk, 31, 100.0, [&](double t) {
    Pose p = Pose::Rest(sk);
    p.root_translation = Vec3(0.2, h - 0.1, -0.3) + 0.5 * a * t * t;
    return p;
  });
  const std::vector<Vec3> zmp = ComputeZmp(clip);
  for (int f = 0; f < 31; ++f) {  // the end frames too (constant acceleration)
    const Vec3& c = clip.frames[f].com;
    EXPECT_NEAR(c.y(), h, 1e-12);
    IMHAP_EXPECT_VEC_NEAR(zmp[f], Vec3(c.x(), 0, c.z()) - (h / kGravity) * a, 1e-9);
  }
  // a vertical acceleration scales the weight: a_y = −g/2 doubles the horizontal offset
  const Vec3 av(1.0, -0.5 * kGravity, 0.0);
  const Clip falling = MakeClip(sk, 11, 100.0, [&](double t) {
    Pose p = Pose::Rest(sk);
    p.root_translation = Vec3(0, h - 0.1, 0) + 0.5 * av * t * t;
    return p;
  });
  const std::vector<Vec3> zf = ComputeZmp(falling);
  for (int f = 0; f < 11; ++f) {
    const Vec3& c = falling.frames[f].com;
    EXPECT_NEAR(zf[f].x(), c.x() - c.y() * 1.0 / (0.5 * kGravity), 1e-9);
  }
  // free fall: no vertical force, no ZMP
  const Clip free_fall = MakeClip(sk, 5, 100.0, [&](double t) {
    Pose p = Pose::Rest(sk);
    p.root_translation = Vec3(0, 2.0 - 0.5 * kGravity * t * t, 0);
    return p;
  });
  for (const Vec3& p : ComputeZmp(free_fall)) EXPECT_TRUE(std::isnan(p.x()));
}

TEST(Zmp, WholeBodyTranslatingRigidlyShiftsByItsComHeight) {
  const Skeleton sk = test::PresetSkeleton("adult-female");
  const Vec3 a(0.0, 0.0, 2.5);
  const Clip clip = MakeClip(sk, 21, 60.0, [&](double t) {
    Pose p = Pose::Rest(sk);
    p.rotations[Index(Joint::kLShoulder)] = PitchRotation(-0.6);
    p.root_translation += 0.5 * a * t * t;
    return p;
  });
  const std::vector<Vec3> zmp = ComputeZmp(clip);
  for (int f = 0; f < 21; ++f) {
    const Vec3& c = clip.frames[f].com;
    IMHAP_EXPECT_VEC_NEAR(zmp[f], Vec3(c.x(), 0, c.z()) - (c.y() / kGravity) * a, 1e-9);
  }
}

TEST(Zmp, RigidBodyRotatingAboutItsComAddsTheSpinMoment) {
  // one massive segment (the thigh) turning about +X through its own CoM with constant angular
  // acceleration α: the CoM stays, dL/dt = I_t α, so the ZMP moves by −I_t α / (m g) along Z
  const int thigh = Index(Joint::kLHip);
  const Skeleton full = test::PresetSkeleton("adult-male");
  const Skeleton sk = OneMassSkeleton(Joint::kLHip, 10.0, full.segment_com[thigh]);
  const double alpha = 3.0, omega0 = 0.5;  // rad/s², rad/s
  const Vec3 centre(0.1, 0.7, 0.2);
  const Pose rest = Pose::Rest(sk);
  ModelPose rest_model;
  ForwardKinematics(sk, rest, &rest_model);
  const Vec3 hip_from_root = rest_model.joint_positions[thigh] - rest.root_translation;
  const Clip clip = MakeClip(sk, 41, 120.0, [&](double t) {
    Pose p = rest;
    const Quat r = PitchRotation(omega0 * t + 0.5 * alpha * t * t);
    p.rotations[thigh] = r;
    // place the root so that the thigh's CoM stays at `centre`
    p.root_translation = centre - hip_from_root - r * sk.segment_com[thigh];
    return p;
  });
  const double it = SegmentInertia(sk, thigh)(0, 0);
  EXPECT_NEAR(it, 10.0 * std::pow(0.323 * sk.segment_length[thigh], 2), 1e-12);
  const std::vector<Vec3> zmp = ComputeZmp(clip);
  for (int f = 0; f < 41; ++f) {
    IMHAP_EXPECT_VEC_NEAR(SegmentCom(sk, clip.frames[f].model, thigh), centre, 1e-12);
    IMHAP_EXPECT_VEC_NEAR(zmp[f], Vec3(centre.x(), 0, centre.z() - it * alpha / (10.0 * kGravity)), 1e-9);
  }
}

TEST(Zmp, GyroscopicMomentOfASteadySpinAboutATiltedAxis) {
  // a steady spin ω about an axis that is not principal: dL/dt = ω × (R I Rᵀ ω), O(h²) accurate
  const int thigh = Index(Joint::kRHip);
  const Skeleton full = test::PresetSkeleton("adult-male");
  const Skeleton sk = OneMassSkeleton(Joint::kRHip, 8.0, full.segment_com[thigh]);
  const Vec3 w = Vec3(1.0, 2.0, 0.5).normalized() * 4.0;  // rad/s
  const Vec3 centre(0.0, 0.8, 0.0);
  const Pose rest = Pose::Rest(sk);
  ModelPose rest_model;
  ForwardKinematics(sk, rest, &rest_model);
  const Vec3 hip_from_root = rest_model.joint_positions[thigh] - rest.root_translation;
  const double fps = 1000.0;
  const Clip clip = MakeClip(sk, 21, fps, [&](double t) {
    Pose p = rest;
    const Quat r(Eigen::AngleAxisd(w.norm() * t, w.normalized()));
    p.rotations[thigh] = r;
    p.root_translation = centre - hip_from_root - r * sk.segment_com[thigh];
    return p;
  });
  const std::vector<Vec3> zmp = ComputeZmp(clip);
  const Eigen::Matrix3d inertia = SegmentInertia(sk, thigh);
  for (int f = 1; f < 20; ++f) {
    const Eigen::Matrix3d r = clip.frames[f].model.joint_orientations[thigh].toRotationMatrix();
    const Vec3 rate = w.cross(r * inertia * r.transpose() * w);
    const double weight = 8.0 * kGravity;
    const Vec3 expected(centre.x() + rate.z() / weight, 0, centre.z() - rate.x() / weight);
    EXPECT_GT(rate.norm(), 0.05);  // the spin moment is not negligible
    IMHAP_EXPECT_VEC_NEAR(zmp[f], expected, 1e-6);
  }
}

TEST(Zmp, PerSegmentSumEqualsTheWholeBodyFormula) {
  const Skeleton sk = test::PresetSkeleton("tall-adult");
  for (double fps : {30.0, 60.0, 240.0}) {
    const Clip clip = MakeClip(sk, 40, fps, [&](double t) { return WavingPose(sk, t); });
    const std::vector<Vec3> a = ComputeZmpRange(clip, 0, 39);
    const std::vector<Vec3> b = ComputeZmpTotalMomentRange(clip, 0, 39);
    ASSERT_EQ(a.size(), 40u);
    ASSERT_EQ(b.size(), 40u);
    double spread = 0.0;
    for (int f = 0; f < 40; ++f) {
      IMHAP_EXPECT_VEC_NEAR(a[f], b[f], 1e-9) << "frame " << f << " at " << fps << " fps";
      spread = std::max(spread, (a[f] - Vec3(clip.frames[f].com.x(), 0, clip.frames[f].com.z())).norm());
    }
    EXPECT_GT(spread, 0.01);  // the motion is dynamic enough for the check to mean something
  }
}

TEST(Zmp, GeneratedMotionsAgreeWithTheWholeBodyFormula) {
  const Skeleton sk = test::PresetSkeleton("adult-male");
  for (const char* name : {"walk", "stand-up", "squat", "crouch-walk", "turn"}) {
    auto clip = GenerateMotion(name, sk, {}, GenerateOptions{});
    ASSERT_TRUE(clip.has_value()) << name << ": " << clip.error().message;
    const int last = int(clip->frames.size()) - 1;
    const std::vector<Vec3> a = ComputeZmpRange(*clip, 0, last);
    const std::vector<Vec3> b = ComputeZmpTotalMomentRange(*clip, 0, last);
    int defined = 0;
    for (int f = 0; f <= last; ++f) {
      // the paper's walk has frames where the body falls faster than g (its keyframe pops): there
      // the ZMP is undefined in both forms
      ASSERT_EQ(std::isnan(a[f].x()), std::isnan(b[f].x())) << name << " frame " << f;
      if (std::isnan(a[f].x())) continue;
      ++defined;
      // relative where the vertical force is small and the ZMP far away
      IMHAP_EXPECT_VEC_NEAR(a[f], b[f], 1e-9 * std::max(1.0, a[f].norm())) << name << " frame " << f;
    }
    EXPECT_GT(defined, last * 9 / 10) << name;
  }
}

TEST(Zmp, MotionJoinsAreDifferentiatedSeparately) {
  // two motions at constant but different velocities meet at frame 10: each is unaccelerated,
  // so the ZMP is the CoM projection everywhere; across the join it would spike
  const Skeleton sk = test::PresetSkeleton("adult-male");
  const double v1 = 0.5, v2 = 1.5, tj = 10 / 60.0;
  Clip clip = MakeClip(sk, 21, 60.0, [&](double t) {
    Pose p = Pose::Rest(sk);
    p.root_translation.z() += t < tj ? v1 * t : v1 * tj + v2 * (t - tj);
    return p;
  });
  MotionRecord first, second;
  first.motion = second.motion = "glide";
  first.first_frame = 0;
  first.last_frame = 10;
  second.first_frame = 10;
  second.last_frame = 20;
  clip.motions = {first, second};
  const auto ranges = ZmpRanges(clip);
  ASSERT_EQ(ranges.size(), 2u);
  EXPECT_EQ(ranges[0], std::make_pair(0, 10));
  EXPECT_EQ(ranges[1], std::make_pair(10, 20));
  const std::vector<Vec3> zmp = ComputeZmp(clip);
  for (int f = 0; f <= 20; ++f) {
    const Vec3& c = clip.frames[f].com;
    IMHAP_EXPECT_VEC_NEAR(zmp[f], Vec3(c.x(), 0, c.z()), 1e-9) << "frame " << f;
  }
  // as one range the join frame sees the velocity jump: a = Δv / h, offset (h_com / g) Δv fps
  const std::vector<Vec3> joined = ComputeZmpRange(clip, 0, 20);
  const Vec3& c = clip.frames[10].com;
  EXPECT_NEAR(joined[10].z(), c.z() - c.y() / kGravity * (v2 - v1) * 60.0, 1e-6);
  // frames no motion covers form their own range
  clip.motions = {second};
  const auto gaps = ZmpRanges(clip);
  ASSERT_EQ(gaps.size(), 2u);
  EXPECT_EQ(gaps[0], std::make_pair(0, 9));
  clip.motions.clear();
  ASSERT_EQ(ZmpRanges(clip).size(), 1u);
  EXPECT_EQ(ZmpRanges(clip)[0], std::make_pair(0, 20));
}

TEST(Zmp, ShortRangesAreStaticAndBadRangesEmpty) {
  const Skeleton sk = test::PresetSkeleton("child");
  const Clip clip = MakeClip(sk, 2, 60.0, [&](double t) {
    Pose p = Pose::Rest(sk);
    p.root_translation.z() += t;
    return p;
  });
  const std::vector<Vec3> zmp = ComputeZmp(clip);
  for (int f = 0; f < 2; ++f) IMHAP_EXPECT_VEC_NEAR(zmp[f], Vec3(clip.frames[f].com.x(), 0, clip.frames[f].com.z()), 1e-12);
  EXPECT_TRUE(ComputeZmpRange(clip, 1, 0).empty());
  EXPECT_TRUE(ComputeZmpRange(clip, 0, 2).empty());
  EXPECT_TRUE(ComputeZmp(Clip{}).empty());
}

TEST(Zmp, SupportDistanceOfTheZmp) {
  const Skeleton sk = test::PresetSkeleton("adult-male");
  const double a = 4.0;  // m/s² forward: the ZMP moves (h/g) a ≈ 0.4 m behind the heels
  Clip clip = MakeClip(sk, 9, 60.0, [&](double t) {
    Pose p = Pose::Rest(sk);
    p.root_translation.z() += 0.5 * a * t * t;
    return p;
  });
  // keep the feet where they were (contacts planted on the rest pose's feet)
  for (ClipFrame& f : clip.frames) f.model.site_positions = clip.frames[0].model.site_positions;
  const std::vector<Vec3> zmp = ComputeZmp(clip);
  const std::vector<double> d = ZmpSupportDistance(clip, zmp);
  ASSERT_EQ(d.size(), 9u);
  const double heel_z = clip.frames[0].model.site_positions[Index(Site::kLHeel)].z();
  for (int f = 0; f < 9; ++f) {
    const double expected = heel_z - zmp[f].z();  // straight behind the heel line
    EXPECT_NEAR(d[f], expected, 1e-9) << f;
    EXPECT_GT(d[f], 0.2);
  }
  // standing still: inside, negative
  const Clip still = MakeClip(sk, 3, 60.0, [&](double) { return Pose::Rest(sk); });
  for (double v : ZmpSupportDistance(still, ComputeZmp(still))) EXPECT_LT(v, -0.01);
  // nothing planted: +infinity; undefined ZMP: NaN
  Clip flying = still;
  for (ClipFrame& f : flying.frames) f.contacts = 0;
  for (double v : ZmpSupportDistance(flying, ComputeZmp(flying))) EXPECT_TRUE(std::isinf(v));
  std::vector<Vec3> undefined(3, Vec3(std::nan(""), 0, std::nan("")));
  for (double v : ZmpSupportDistance(still, undefined)) EXPECT_TRUE(std::isnan(v));
}

}  // namespace
}  // namespace imhap
