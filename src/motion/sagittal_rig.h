// Private helpers for generators that design a symmetric motion in the sagittal plane: both
// sides move alike, every joint turns about the lateral axis, feet are planted by leg IK.
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <string_view>

#include "imhap/core/clip.h"
#include "imhap/core/fast_math.h"
#include "imhap/core/kinematics.h"

namespace imhap::detail {

// (z, y) vector rotated by pitch p (the sagittal part of a rotation about +X)
inline Vec2 RotatePitch(const Vec2& v, double p) {
  double s, c;
  SinCos(p, &s, &c);
  return Vec2(v.y() * s + v.x() * c, v.y() * c - v.x() * s);
}

// The trunk's forward flexion is shared between pelvis tilt (this part) and lumbar flexion.
inline constexpr double kPelvisShare = 0.4;
// Flexion limits the generators keep to, in degrees: the range-of-motion table's (hip 125,
// lumbar 80, knee 140) less a margin, so that interpolated frames stay inside it.
inline constexpr double kHipFlexionLimit = 124.0, kLumbarFlexionLimit = 79.0, kKneeFlexionLimit = 139.5;

// Lengths and rest points of a skeleton, in the sagittal plane, (z, y).
struct SagittalRig {
  explicit SagittalRig(const Skeleton& skeleton);

  const Skeleton* skeleton;
  double thigh, shank, upper_arm, forearm;
  Vec2 root_to_hip;       // rest offset root -> hip joint centres
  Vec2 root_to_vl5;
  Vec2 vl5_to_shoulder;
  Vec2 ankle_rest;        // world rest position of the ankles
  double heel_z, ball_z, toe_z;  // along the flat foot, relative to the ankle
  double hip_standing_height;    // world y of the hips in the rest pose
  double ischial_height;         // hip joint centre above the sitting bones
};

// A symmetric sagittal pose described by what the generators control.
struct SymmetricPose {
  Vec2 hip = Vec2::Zero();   // (z, y) of the hip joint centres
  double pelvis_tilt = 0.0;  // rad, root pitch (anterior tilt positive)
  double lumbar = 0.0;       // rad, vl5 pitch relative to the pelvis (flexion positive)
  Vec2 ankle = Vec2::Zero(); // (z, y) of the planted ankles
  double shoulder = 0.0;     // rad, local shoulder pitch (flexion negative)
  double elbow = 0.0;        // rad, local elbow pitch (flexion negative)
  // when set, the legs' world pitches (thigh, shank) are taken as given instead of solved by
  // IK; `hip` must then be HipFromLegAngles of them
  bool legs_given = false;
  double thigh_pitch = 0.0, shank_pitch = 0.0;
  double trunk() const { return pelvis_tilt + lumbar; }
};

// The symmetric generators need equal left and right legs and arms: the error names the first
// segment whose sides differ.
Status CheckSymmetricLimbs(const Skeleton& skeleton, std::string_view motion);

// The sagittal pose (head half raised against the lean, feet flat, legs by IK). Returns false
// when the ankle is out of the leg's reach (the leg is then stretched toward it).
bool BuildSagittal(const SagittalRig& rig, const SymmetricPose& symmetric, SagittalPose* sagittal);

// The same as a local pose.
bool BuildPose(const SagittalRig& rig, const SymmetricPose& symmetric, Pose* pose);

// World (z, y) of the hips when the legs stand on `ankle` with thigh and shank world pitches.
inline Vec2 HipFromLegAngles(const SagittalRig& rig, const Vec2& ankle, double thigh, double shank) {
  double st, ct, ss, cs;
  SinCos(thigh, &st, &ct);
  SinCos(shank, &ss, &cs);
  return ankle + rig.shank * Vec2(ss, cs) + rig.thigh * Vec2(st, ct);
}

// World (z, y) of the shoulders for a pelvis and trunk.
Vec2 ShoulderPosition(const SagittalRig& rig, const Vec2& hip, double pelvis_tilt, double lumbar);

// Local shoulder and elbow pitches that put the wrists on the top of the thighs, 55 % of the way
// from hip to knee (the hands resting on the thighs); out of reach, the arms point at it.
void RestHandsOnThighs(const SagittalRig& rig, SymmetricPose* symmetric);

// Whole-body CoM of a symmetric pose (m, world).
Vec3 ComOf(const SagittalRig& rig, const SymmetricPose& symmetric);

// Appends a frame of a symmetric pose: forward kinematics, CoM, contacts, labels.
void AppendFrame(Clip* clip, const SagittalRig& rig, const SymmetricPose& symmetric, double time,
                 std::uint32_t contacts, int motion, int phase);

// The first anatomical range-of-motion violation of a pose, as "<joint> <movement> <angle> deg
// (allowed [min, max])"; nullopt when every joint is in range.
std::optional<std::string> RomViolationOf(const Pose& pose);

// The same for a sagittal pose, whose joints turn about X only (no trigonometry: fast enough to
// check every frame).
std::optional<std::string> RomViolationOf(const SagittalPose& pose);

// Contact bits of both feet flat on the floor.
std::uint32_t FeetFlatContacts();

// Finds x in [lo, hi] with f(x) = target for a continuous increasing f, where f(lo) <= target
// <= f(hi), by regula falsi with the Illinois correction: a handful of evaluations reach
// |f(x) - target| < 1e-9 (generators solve CoM positions in metres).
template <class F>
double SolveIncreasing(F&& f, double lo, double hi, double target) {
  double f_lo = f(lo) - target, f_hi = f(hi) - target;
  if (f_lo >= 0.0) return lo;
  if (f_hi <= 0.0) return hi;
  int side = 0;
  double x = lo;
  for (int i = 0; i < 100; ++i) {
    x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
    if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
    const double fx = f(x) - target;
    if (std::abs(fx) < 1e-9 || hi - lo < 1e-12) return x;
    if (fx < 0.0) {
      lo = x;
      f_lo = fx;
      if (side == -1) f_hi *= 0.5;
      side = -1;
    } else {
      hi = x;
      f_hi = fx;
      if (side == 1) f_lo *= 0.5;
      side = 1;
    }
  }
  return x;
}

// The values from `from` in steps of `step` (below `to`) for which works(value) holds, for
// messages naming a parameter's working range: the first and last that work, and whether some
// in between do not. lo < 0 when none works.
struct ScannedRange {
  double lo = -1.0, hi = -1.0;
  bool gaps = false;
};
template <class F>
ScannedRange ScanRange(double from, double to, double step, F&& works) {
  ScannedRange r;
  for (int i = 0;; ++i) {
    const double v = from + i * step;
    if (v > to + 1e-9) break;
    if (!works(v)) continue;
    if (r.lo < 0.0) r.lo = v;
    r.gaps |= r.hi >= 0.0 && v - r.hi > 1.01 * step;
    r.hi = v;
  }
  return r;
}

}  // namespace imhap::detail

namespace imhap {
struct SquatParams;
namespace detail {
// The bottom of a squat (the squat's last pose, which rise starts from), or the squat's error
// for those parameters with the working hip_height range. Defined in squat.cc.
// (suggest_range: name the hip heights that work in the error, GenerateOptions::suggest_ranges)
Expected<SymmetricPose> SquatBottom(const SagittalRig& rig, const SquatParams& params, bool suggest_range = true);
}  // namespace detail
}  // namespace imhap
