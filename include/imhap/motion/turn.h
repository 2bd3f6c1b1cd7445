// Turn on the spot (beyond the paper): from standing to standing, by `angle` about the vertical
// through the point between the feet, stepping.
//
// The turn is split into ceil(|angle| / max_step_angle) equal parts; in each, the lead foot lifts,
// turns about that point to the new heading and sets down, then the other foot follows. A foot
// step lifts the foot by step_height (a half sine) while its heading and place ease in and out;
// the pelvis faces the mean of the two feet's headings, and dips by `dip` during the turn (easing
// in before the first step and out after the last) so that both legs reach feet that are turned
// against it. Legs are solved in 3D (the hips rotate against the planted feet).
#pragma once

#include <span>
#include <vector>

#include "imhap/motion/motion.h"

namespace imhap {

struct TurnParams {
  double angle = 90.0;           // deg, + turns left (toward +X), - right
  double max_step_angle = 45.0;  // deg, the most the feet turn in one pair of steps
  double step_height = 0.03;     // m, how high a stepping foot lifts
  double step_duration = 0.45;   // s, one foot's step
  double dip = 0.01;             // m, how far the hips lower while turning
  int lead = 0;                  // 0 auto (the foot on the side of the turn), 1 left, 2 right

  static std::span<const ParamSpec> Specs();
  static TurnParams FromValues(std::span<const double> values);
  std::vector<double> ToValues() const;
};

Expected<Clip> GenerateTurn(const Skeleton& skeleton, const TurnParams& params, const GenerateOptions& options);

}  // namespace imhap
