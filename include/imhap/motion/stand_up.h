// Stand up from a chair (paper §4.1) and sit down (its reverse, frame for frame).
//
// Four keyframes, three phases, interpolated per phase (linearly by default):
//   K1 seated: hips at chair_height above the floor plus the sitting-bone depth, sitting_depth
//      behind the seat's front edge; shins tilted by shank_angle; trunk upright; hands on thighs.
//   K2 the pelvis slides forward by pelvis_advance and the trunk flexes forward (solved) until
//      the CoM's ground projection reaches k2_com_target along the foot (0 = heel: the paper).
//      Past a comfortable 60 deg of lean the pelvis slides further along the seat instead, and
//      at the seat's edge the trunk leans on up to the hip and lumbar limits.
//   K3 the pelvis moves forward and up, the thighs turning up about the knees (the shins keep
//      their K2 tilt), until the CoM reaches k3_com_target (default 0.73: the ball of the foot,
//      where the toes join it); where 95 % of the turn is not enough the trunk flexes further.
//   K4 standing, arms down.
// The feet stay planted (leg IK to fixed ankles). The hands rest on the thighs at K1 and reach
// forward to arm_raise by K2, which helps bring the CoM over the feet; they come down by K4.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "imhap/core/curves.h"
#include "imhap/motion/motion.h"

namespace imhap {

struct StandUpParams {
  double chair_height = 0.45;   // m, seat surface above the floor
  double sitting_depth = 0.12;  // m, hip joint centres behind the seat's front edge
  double shank_angle = 5.0;     // deg, shins from vertical when seated (+: ankles behind knees)
  double pelvis_advance = 0.05; // m, forward slide of the pelvis on the seat, K1 -> K2
  double k2_com_target = 0.0;   // along the foot, 0 = heel, 1 = toe tip
  double k3_com_target = 0.73;  // along the foot; 0.73 = ball of the foot
  double arm_raise = 90.0;      // deg, arms forward at K2 and K3 (90 = horizontal)
  double duration = 2.0;        // s
  Easing easing = Easing::kLinear;

  static std::span<const ParamSpec> Specs();
  static StandUpParams FromValues(std::span<const double> values);
  std::vector<double> ToValues() const;
};

// MotionInfo::adapt_defaults of stand-up and sit-down: pelvis_advance, when not given, is at most
// sitting_depth - 0.01 m (so that sitting_depth 0.05 works); a given value is used as it is (and
// fails when it would slide the pelvis off the seat). Returns a note when it changed the value.
std::string AdaptStandUpDefaults(std::span<double> values, std::span<const bool> given);

// Generates stand-up for `skeleton`. Fails with a message naming the parameter and the range
// that would work for this body when the geometry is impossible.
Expected<Clip> GenerateStandUp(const Skeleton& skeleton, const StandUpParams& params,
                               const GenerateOptions& options);

// sit-down: GenerateStandUp reversed frame for frame.
Expected<Clip> GenerateSitDown(const Skeleton& skeleton, const StandUpParams& params,
                               const GenerateOptions& options);

}  // namespace imhap
