// Walk (paper §4.3, after Chen & Li 2002), from standing to standing.
//
// The paper's model is a compass on the heels: the hip joint centres move on circles of radius
// L (hip joint centre to heel point, knee straight: WalkLegLength) about the stance foot's heel
// print. Angles of "the leg" are angles of the line from that heel print to the hip, from the
// vertical (standing it is already a few degrees forward, WalkStandingAngle: the heel is behind
// the ankle). Three keyframes per step:
//   K1 the swing heel raised by step_height above its standing height, the swing foot flat and
//      ahead of the hip, its shank vertical under a knee bent just enough for that height; the
//      stance leg forward_angle ahead of the vertical.
//   K2 heel strike step_length ahead of the other foot's heel print: the hip is the apex of the
//      isosceles triangle with sides L and base step_length on the two heel prints, the angle
//      between the legs 2 asin(S / 2L); the front leg straight with the ankle in its rest angle.
//   K3 toe off: the front leg has turned about its heel until it is backward_angle behind the
//      vertical.
// Three phases: P1 K3 -> K1 and P2 K1 -> K2 (single support, the hip at one constant speed on the
// stance circle; the swing heel on straight lines, easing in to K1 and out of it), P3 K2 -> K3
// (double support, `double_support` of the step's time, the hip at constant speed; the rear foot
// rolls over its toes). A start step lifts the lead foot from standing (the hip easing in) and a
// closing step sets the trailing foot down beside the last one (the hip easing out), so a walk
// of `steps` steps moves the character steps * step_length forward, feet together at both ends.
// Stance feet roll: on the heel while the hip is behind it, flat, then with the heel rising over
// the ball once the ankle reaches 10 deg of dorsiflexion (Winter's peak in stance).
//
// Beyond the paper, each off by default: counter-swinging arms (arm_swing), pelvic rotation and
// list, lateral sway of the pelvis over the stance foot.
//
// That is the walk's `style=paper`. The motion table's walk defaults to `style=natural`
// (NaturalWalkParams below, src/motion/natural_walk.cc): human gait from the biomechanics of
// walking, its defaults derived from the body and the speed.
#pragma once

#include <limits>
#include <span>
#include <vector>

#include "imhap/motion/motion.h"

namespace imhap {

struct WalkParams {
  int steps = 4;                 // steps forward (heel strikes), the closing step not counted
  double step_length = 0.65;     // m, heel print to the other foot's heel print
  double step_height = 0.08;     // m, swing heel above its standing height at K1
  double forward_angle = 8.0;    // deg, stance leg at K1
  double backward_angle = 12.0;  // deg, front leg at K3
  double cadence = 110.0;        // steps per minute
  double double_support = 0.2;   // fraction of a step's time with both feet down (P3)
  int lead = 0;                  // 0 left foot first, 1 right
  double arm_swing = 0.0;        // deg, arms' swing amplitude (0 = hanging: the paper)
  double pelvic_rotation = 0.0;  // deg, pelvis yaw amplitude about the vertical
  double pelvic_list = 0.0;      // deg, pelvis roll amplitude (swing side drops)
  double lateral_sway = 0.0;     // m, pelvis sideways over the stance foot, amplitude

  static std::span<const ParamSpec> Specs();
  static WalkParams FromValues(std::span<const double> values);
  std::vector<double> ToValues() const;
};

// L of the paper's triangle: hip joint centre to heel point in the rest pose (knee straight).
double WalkLegLength(const Skeleton& skeleton);
// Angle (rad) of the heel-to-hip line from the vertical when standing.
double WalkStandingAngle(const Skeleton& skeleton);

// The paper's walk (style=paper).
Expected<Clip> GenerateWalk(const Skeleton& skeleton, const WalkParams& params, const GenerateOptions& options);

// The natural walk (style=natural). NaN (kAuto) = derived: speed from the leg length (Froude
// similarity, 1.36 m/s for a 0.9 m leg), step length from stature and speed (0.415 x stature at
// the comfortable speed, growing with its square root), cadence = speed / step; give speed, or
// cadence and step_length, or speed and one of them. step_length is the mean step: the walk ends
// steps * step_length forward, its first and last steps shorter than the steady ones.
inline constexpr double kAuto = std::numeric_limits<double>::quiet_NaN();
struct NaturalWalkParams {
  int steps = 4;
  int lead = 0;                   // 0 left foot first, 1 right
  double speed = kAuto;           // m/s
  double cadence = kAuto;         // steps per minute
  double step_length = kAuto;     // m, mean heel print to heel print
  double step_height = kAuto;     // m, least toe clearance in mid-swing
  double arm_swing = kAuto;       // deg, shoulder swing amplitude
  double pelvic_rotation = kAuto; // deg, amplitude
  double pelvic_list = kAuto;     // deg, amplitude
  double lateral_sway = kAuto;    // m, amplitude
};
Expected<Clip> GenerateNaturalWalk(const Skeleton& skeleton, const NaturalWalkParams& params, const GenerateOptions& options);

// The motion table's walk: its parameter specs (both styles; "auto" defaults are NaN) and the
// generator from values in that order. A parameter of one style set with the other is refused.
std::span<const ParamSpec> WalkSpecs();
Expected<Clip> GenerateWalkFromValues(const Skeleton& skeleton, std::span<const double> values, const GenerateOptions& options);

}  // namespace imhap
