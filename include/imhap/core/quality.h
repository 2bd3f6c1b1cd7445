// Quality checks of a clip: foot skate, floor penetration, bone-length drift, CoM outside the
// support in quasi-static motions, range-of-motion violations and CoM targets at keyframes.
#pragma once

#include <string>
#include <vector>

#include "imhap/core/clip.h"
#include "imhap/core/expected.h"

namespace imhap {

struct QualityThresholds {
  double skate_mm = 1.0;          // planted foot site displacement within one contact
  double penetration_mm = 1.0;    // depth of any joint or site below the floor
  double bone_drift_m = 1e-6;     // change of any joint-to-parent or site distance
  double com_outside_mm = 1.0;    // CoM projection outside the support, quasi-static motions
  double rom_tolerance_deg = 1e-6;
  double com_target_mm = 2.0;     // CoM projection to its keyframe target
  double consistency_m = 1e-6;    // stored positions and CoM against the rotations and masses
};

// Checks that every threshold is a finite non-negative number; the error names it.
Status ValidateThresholds(const QualityThresholds& thresholds);

struct RomViolation {
  std::string joint;
  std::string movement;
  int frame = 0;
  double angle_degrees = 0.0;     // the worst angle of this joint
  double min_degrees = 0.0, max_degrees = 0.0;
};

struct ComTargetResult {
  std::string motion, keyframe, description;
  int frame = 0;
  double distance_mm = 0.0;
};

struct QualityReport {
  int frame_count = 0;
  double max_skate_mm = 0.0;
  int skate_frame = -1;
  std::string skate_site;
  double max_penetration_mm = 0.0;
  int penetration_frame = -1;
  std::string penetration_point;
  double max_bone_drift_m = 0.0;
  std::string bone_drift_joint;
  double max_com_outside_mm = 0.0;  // over quasi-static frames
  int com_outside_frame = -1;
  int quasi_static_frames = 0;     // distinct frames checked for the CoM
  double max_fk_error_m = 0.0;      // stored joint/site position vs forward kinematics of the rotations
  std::string fk_error_point;
  int fk_error_frame = -1;
  double max_com_error_m = 0.0;     // stored CoM vs the CoM of the segment masses
  int com_error_frame = -1;
  std::vector<RomViolation> rom_violations;  // one per violating joint (its worst frame)
  std::vector<ComTargetResult> com_targets;
  std::vector<std::string> failures;  // one sentence per threshold that failed
  bool passed() const { return failures.empty(); }
};

// Signed distance (m) from a ground point (x, z) to the support region of a frame: the convex
// hull of its planted sites' ground projections, foot sites widened by the foot breadth.
// Negative inside. Returns +infinity when nothing is planted.
double SupportDistance(const Skeleton& skeleton, const ClipFrame& frame, const Vec2& ground_point);

// Checks `clip` against `thresholds`.
QualityReport CheckClip(const Clip& clip, const QualityThresholds& thresholds = {});

}  // namespace imhap
