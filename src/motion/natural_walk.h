// Private: the natural walk (style=natural), human gait from the biomechanics of walking.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "imhap/core/clip.h"
#include "imhap/motion/motion.h"

namespace imhap::detail {

// Parameters as the user gave them; NaN = not given (derived from the body and the speed).
struct NaturalWalkInput {
  int steps = 8;
  int lead = 0;
  double speed = std::numeric_limits<double>::quiet_NaN();        // m/s
  double cadence = std::numeric_limits<double>::quiet_NaN();      // steps/min
  double step_length = std::numeric_limits<double>::quiet_NaN();  // m, the walk's mean step (steps * step_length forward)
  double step_height = std::numeric_limits<double>::quiet_NaN();  // m, least toe clearance in mid-swing
  double arm_swing = std::numeric_limits<double>::quiet_NaN();    // deg, shoulder swing amplitude (half of peak to peak)
  double pelvic_rotation = std::numeric_limits<double>::quiet_NaN();  // deg, amplitude
  double pelvic_list = std::numeric_limits<double>::quiet_NaN();      // deg, amplitude
  double lateral_sway = std::numeric_limits<double>::quiet_NaN();     // m, amplitude of the pelvis sideways
};

// The same, every value resolved.
struct NaturalWalkPlan {
  int steps = 8;
  int lead = 0;
  double speed = 0.0, cadence = 0.0, step_length = 0.0, steady_step = 0.0, step_height = 0.0;
  double arm_swing = 0.0, pelvic_rotation = 0.0, pelvic_list = 0.0, lateral_sway = 0.0;
  double stance = 0.6;  // fraction of the cycle a foot is down
};

// Derives what was left out from the body (leg length, stature) and the speed: comfortable speed
// by Froude similarity (1.36 m/s for a 0.9 m leg), step length ~0.42 x stature at that speed and
// growing with the square root of speed, cadence = speed / step length. Fails naming the
// parameters when they contradict each other or fall outside what a walk can be.
Expected<NaturalWalkPlan> PlanNaturalWalk(const Skeleton& skeleton, const NaturalWalkInput& input);

// Generates the walk; `recorded` are the parameters the clip records.
Expected<Clip> GenerateNaturalWalk(const Skeleton& skeleton, const NaturalWalkPlan& plan,
                                   std::vector<RecordedParameter> recorded, const GenerateOptions& options);

}  // namespace imhap::detail
