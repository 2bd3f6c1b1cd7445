// Crouch walk (paper §4.4): low-posture walking, from the bottom of a squat to the same squat
// `steps` * step_length further on.
//
// Periodic with left and right alike: one keyframe and one phase per step. The keyframe K puts
// the feet step_length apart and the hips at hip_height, the hips keeping to the feet's midpoint
// the offset the squat had over its feet (so the upper body keeps the squat's balance: the same
// trunk lean and arms). During a step the hips move on a cubic Bezier curve (rising by hip_bob in
// the middle) at constant speed (arc-length timing); the swinging foot moves on a cubic Bezier
// curve that lifts its ball by foot_lift, shaped by foot_shape, easing in at lift-off and out at
// touch-down; the stance foot stays planted (flat, or rolling over its ball once its ankle
// reaches ankle_dorsiflexion). A first half step moves the lead foot step_length ahead and a
// closing half step brings the trailing foot beside it; in these the hips ease in from rest and
// out to rest (so the joins with the squat and the rise are smooth). The trunk keeps the squat's
// lean; where a thigh swinging forward would flex its hip beyond the limit, the pelvis tilts less
// and the lumbar spine takes the rest.
// hip_height, ankle_dorsiflexion and arm_flexion are the squat's: in a sequence they carry over
// from the squat before, so the crouch walk starts exactly where the squat ended.
#pragma once

#include <span>
#include <vector>

#include "imhap/motion/motion.h"

namespace imhap {

struct CrouchWalkParams {
  int steps = 4;
  double step_length = 0.40;       // m, footprint to the other foot's footprint
  double hip_height = 0.55;        // m, hip joint centres above the floor (the squat's)
  double ankle_dorsiflexion = 20;  // deg (the squat's)
  double arm_flexion = 90;         // deg (the squat's)
  double foot_lift = 0.05;         // m, how high the swinging foot's ball rises
  double foot_shape = 0.25;        // 0 = straight up and down, 0.5 = a flat arc
  double hip_bob = 0.01;           // m, hips rise by this much in the middle of each step
  double cadence = 90.0;           // steps per minute
  int lead = 0;                    // 0 left, 1 right

  static std::span<const ParamSpec> Specs();
  static CrouchWalkParams FromValues(std::span<const double> values);
  std::vector<double> ToValues() const;
};

Expected<Clip> GenerateCrouchWalk(const Skeleton& skeleton, const CrouchWalkParams& params,
                                  const GenerateOptions& options);

}  // namespace imhap
