// Squat (paper §4.2) and rise (its reverse, frame for frame).
//
// Two keyframes: K1 standing; K2 the pelvis back and down until the hip joint centres are at
// hip_height, the knees forward until the ankles dorsiflex by ankle_dorsiflexion (less when the
// squat is shallow), the trunk leaning forward (solved) so that, with the arms raised forward
// to arm_flexion, the CoM stays where it is when standing. Between them the leg angles and the
// trunk are interpolated and the arm swing is solved in closed form every frame, so the CoM's
// ground projection holds its standing position: it never leaves the feet.
// Heels stay down. A hip height that cannot be balanced with the heels down (the ankle's
// dorsiflexion limit keeps the knees back) is rejected, naming the lowest that works: heel lift
// is not implemented.
#pragma once

#include <span>
#include <vector>

#include "imhap/core/curves.h"
#include "imhap/motion/motion.h"

namespace imhap {

struct SquatParams {
  double hip_height = 0.45;         // m, hip joint centres above the floor at the bottom
  double ankle_dorsiflexion = 15.0; // deg, knees forward at the bottom (limit 20)
  double arm_flexion = 90.0;        // deg, shoulders at the bottom (90 = arms horizontal)
  double duration = 1.5;            // s
  Easing easing = Easing::kLinear;

  static std::span<const ParamSpec> Specs();
  static SquatParams FromValues(std::span<const double> values);
  std::vector<double> ToValues() const;
};

Expected<Clip> GenerateSquat(const Skeleton& skeleton, const SquatParams& params,
                             const GenerateOptions& options);

// rise: GenerateSquat reversed frame for frame.
Expected<Clip> GenerateRise(const Skeleton& skeleton, const SquatParams& params,
                            const GenerateOptions& options);

}  // namespace imhap
