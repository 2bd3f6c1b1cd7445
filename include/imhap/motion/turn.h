// Turn on the spot (beyond the paper): from standing to standing, by `angle` about the vertical
// through the point between the feet, stepping.
//
// The turn is split into ceil(|angle| / max_step_angle) equal parts; in each, the lead foot lifts,
// turns about that point to the new heading and sets down, then the other foot follows. A foot
// step lifts the foot by step_height (a half sine) while its heading and place ease in and out;
// the pelvis faces the mean of the two feet's headings, and dips by `dip` during the turn (easing
// in before the first step and out after the last) so that both legs reach feet that are turned
// against it. Legs are solved in 3D (the hips rotate against the planted feet).
//
// Crouch turn (beyond the paper): the same stepping turn done from the bottom of a squat, from
// the squat's bottom posture to the same posture turned by `angle`. The whole squat posture
// (trunk lean, head, arms, and the hips' place behind the feet) is turned by the pelvis yaw about
// the vertical through the ground origin, so the hips circle the point between the feet at
// hip_height; the legs are solved in 3D from the turned hips to the feet. There is no dip, and
// the first foot lifts at the first frame (the crouch is already bent). A foot turned against the
// pelvis brings its hip nearer (the hips are behind the feet), which would bend its ankle up
// beyond the squat's ankle_dorsiflexion: the foot then rolls onto its ball (the heel rises, about
// 1.5 cm at most for the presets; ball and toes stay planted, and only the toe tip is in contact),
// and a lifted foot bends its ankle no further either. hip_height,
// ankle_dorsiflexion and arm_flexion are the squat's: in a sequence they carry over from the
// squat or crouch walk before, so the crouch turn starts exactly where that ended.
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

// Fails (naming "turn:" and the parameter) on a value outside its range, a step_duration that
// leaves a foot's step fewer than two frame intervals, a leg that cannot reach its turned foot,
// or a frame outside the range-of-motion table.
Expected<Clip> GenerateTurn(const Skeleton& skeleton, const TurnParams& params, const GenerateOptions& options);

struct CrouchTurnParams {
  double angle = 90.0;             // deg, + turns left (toward +X), - right
  double max_step_angle = 30.0;    // deg, the most the feet turn in one pair of steps
  double step_height = 0.03;       // m, how high a stepping foot's ball lifts
  double step_duration = 0.6;      // s, one foot's step
  double hip_height = 0.55;        // m, hip joint centres above the floor (the squat's)
  double ankle_dorsiflexion = 20;  // deg (the squat's)
  double arm_flexion = 90;         // deg (the squat's)
  int lead = 0;                    // 0 auto (the foot on the side of the turn), 1 left, 2 right

  static std::span<const ParamSpec> Specs();
  static CrouchTurnParams FromValues(std::span<const double> values);
  std::vector<double> ToValues() const;
};

// The first frame is exactly the squat's last (detail::SquatBottom for hip_height,
// ankle_dorsiflexion, arm_flexion) and the last frame that pose turned by `angle` about +Y
// through the ground origin; MotionRecord::end_heading = angle, end_position = 0. Takes
// 2 * ceil(|angle| / max_step_angle) * step_duration seconds (one frame for angle = 0).
// Fails (naming "crouch-turn:" and the parameter) on a value outside its range, a squat bottom
// that is infeasible for those values (the squat's message with its working hip_height range),
// a step_duration too short for the frame rate, a leg that cannot reach its turned foot, or a
// frame outside the range-of-motion table. The last two end with the hip heights that work with
// the other parameters as given, and a squat bottom's error with the squat's working range, when
// options.suggest_ranges is set (the scan generates the turn at every centimetre of depth).
Expected<Clip> GenerateCrouchTurn(const Skeleton& skeleton, const CrouchTurnParams& params,
                                  const GenerateOptions& options);

}  // namespace imhap
