// Normative curves for the curves view (`imhap render --view curves --norms FILE`,
// docs/render.md "Normative bands"): a small JSON format holding mean ± SD per percent of a
// cycle, the sagittal angles it can hold measured from a clip's positions, and the clip's gait
// cycles (heel strike to heel strike, from its contacts).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "imhap/core/clip.h"
#include "imhap/core/expected.h"

namespace imhap {

// Sagittal angles measured from positions (not rotations), as gait laboratories measure them
// from markers (Winter 2009), in degrees, in the plane of the character's own forward direction
// (from its hips) and the vertical:
// - knee_flexion: the thigh line (hip -> knee) against the shank line (knee -> ankle);
// - ankle_dorsiflexion: the foot line (heel site -> ball, the metatarsophalangeal joint) against
//   the perpendicular to the shank: 0 with the shank vertical and the foot line horizontal;
// - thigh_flexion: the thigh line against the vertical, knee forward positive;
// - hip_flexion: the thigh line against the trunk line (vl5 -> skullbase), flexion positive;
// - trunk_lean: the trunk line against the vertical, forward positive.
enum class GaitQuantity { kKneeFlexion, kAnkleDorsiflexion, kThighFlexion, kHipFlexion, kTrunkLean };
inline constexpr std::string_view kGaitQuantityNames[] = {"knee_flexion", "ankle_dorsiflexion", "thigh_flexion",
                                                          "hip_flexion", "trunk_lean"};

// How a norm's 0-100 % axis maps onto a clip: each gait cycle of the curve's side (heel strike
// to the next heel strike of that foot, from the clip's contacts; the whole clip when it has
// fewer than two heel strikes), or each motion's frame range.
enum class NormCycle { kGait, kMotion };

struct NormCurve {
  GaitQuantity quantity = GaitQuantity::kKneeFlexion;
  std::string label;            // e.g. "knee flexion"
  int side = 1;                 // 0 left, 1 right; ignored by trunk_lean
  std::vector<double> mean;     // deg, one per Norms::percent
  std::vector<double> sd;       // deg, the band's half-width, one per Norms::percent
};

struct Norms {
  std::string name;             // "Winter 2009 sample walking trial"
  std::string citation;         // drawn in the legend
  std::string band;             // what the band means ("mean ± 1 SD of 20 adults", ...)
  NormCycle cycle = NormCycle::kGait;
  std::vector<double> percent;  // increasing, within [0, 100]
  std::vector<NormCurve> curves;
  double toe_off_percent = -1;  // the norm's toe off, drawn when >= 0
};

// Reads the imhap-norms JSON format; the error names the source, the field and the value.
Expected<Norms> NormsFromJson(std::string_view text, const std::string& source);
// Reads a norms file (at most 4 MB).
Expected<Norms> LoadNormsFile(const std::string& path);

// The angle `quantity` of `side` (0 left, 1 right) in one frame, degrees.
double GaitAngleDegrees(const ClipFrame& frame, GaitQuantity quantity, int side);

// A stretch of frames that one 0-100 % axis spans.
struct GaitCycle {
  int first_frame = 0;  // the heel strike (or the stretch's first frame)
  int last_frame = 0;   // the next heel strike of the same foot (or the stretch's last frame)
  int toe_off_frame = -1;  // the first frame of the cycle with neither heel nor toe of the foot planted
};

// Heel strikes of `side` are the frames whose heel site is planted when it was not in the frame
// before; a cycle runs from one to the next. Empty when the foot strikes fewer than twice.
std::vector<GaitCycle> GaitCycles(const Clip& clip, int side);

// The stretches `norms` are drawn over: the gait cycles of `side` (or the whole clip when there
// are none) for NormCycle::kGait, every motion's frame range for kMotion.
std::vector<GaitCycle> NormStretches(const Clip& clip, NormCycle cycle, int side);

// The clip's angle over one stretch at the given percents of it (linear in time between frames).
std::vector<double> CycleCurve(const Clip& clip, const GaitCycle& cycle, GaitQuantity quantity, int side,
                               const std::vector<double>& percent);

// Root mean square of a - b (same lengths, not empty).
double RmsDifference(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace imhap
