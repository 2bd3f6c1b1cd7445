// Squat (paper §4.2) and rise (its reverse, frame for frame).
//
// Two keyframes: K1 standing; K2 the pelvis back and down until the hip joint centres are at
// hip_height, the arms raised forward to arm_flexion (their elevation from hanging), the CoM
// over a point 35 % of the way from heel to toe (deep squats: where it stands). Balance is
// solved in order of need: the knees move forward (ankle dorsiflexion, up to
// ankle_dorsiflexion), and deeper squats also lean the trunk; a squat so shallow that neither is
// needed raises the arms less than arm_flexion. Between the keyframes the leg angles and the
// arms' elevation grow steadily, and the trunk lean that keeps the CoM on its path (from its
// standing place to its place at the bottom) is solved at nine points and interpolated, so the
// CoM's ground projection never leaves the feet and every joint moves smoothly. Heels stay down: a hip height that would need the heels
// lifted (knee flexion beyond the range-of-motion table, or no balance within the ankle's
// dorsiflexion limit) is rejected, naming the range that works; heel lift is not implemented.
#pragma once

#include <span>
#include <vector>

#include "imhap/core/curves.h"
#include "imhap/motion/motion.h"

namespace imhap {

struct SquatParams {
  double hip_height = 0.45;         // m, hip joint centres above the floor at the bottom
  double ankle_dorsiflexion = 20.0; // deg, knees forward at the bottom (limit 20)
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
