// Quality checks of a clip: foot skate, floor penetration, bone-length drift, CoM outside the
// support in quasi-static motions, the zero-moment point outside the support (dynamic balance;
// enforced in motions marked `dynamic`, reported for all), range-of-motion violations and CoM
// targets at keyframes.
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
  double zmp_outside_mm = 20.0;   // ZMP outside the support, motions marked dynamic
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

// Dynamic balance of one motion of a clip: its zero-moment point (ComputeZmpRange over the
// motion's own frames, zmp.h) against the support of each frame's planted contacts.
struct ZmpMotionResult {
  std::string motion;
  int first_frame = 0, last_frame = 0;
  bool dynamic = false;           // MotionRecord::dynamic: zmp_outside_mm applies
  double max_outside_mm = 0.0;    // worst distance of the ZMP outside the support (0: inside)
  int frame = -1;                 // its frame (-1: inside in every checked frame)
  int checked_frames = 0;         // frames with a ZMP and something planted
  int over_limit_frames = 0;      // checked frames more than zmp_outside_mm outside
  int unsupported_frames = 0;     // nothing planted (flight): not checked
  int undefined_frames = 0;       // something planted but no ZMP (falling faster than gravity)
  int first_undefined_frame = -1;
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
  std::vector<ZmpMotionResult> zmp;   // one per motion, in the clip's order (one for the whole
                                      // clip when it has no motion records)
  double max_zmp_outside_mm = 0.0;    // over the motions marked dynamic
  int zmp_outside_frame = -1;
  int dynamic_frames = 0;             // distinct frames of motions marked dynamic
  // per frame (ComputeZmp, zmp.h): the ZMP (m, world, y = 0; NaN x, z where undefined) and its
  // signed distance from the support in mm (negative inside, +inf with nothing planted, NaN
  // where undefined)
  std::vector<Vec3> zmp_points;
  std::vector<double> zmp_distance_mm;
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
