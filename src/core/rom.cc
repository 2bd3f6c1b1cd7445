#include "imhap/core/rom.h"

#include "imhap/core/fast_math.h"

#include <algorithm>
#include <cmath>

namespace imhap {
namespace {

// the sign turns a pitch (positive turns +Y toward +Z) into the anatomical convention: a thigh
// swinging forward has a negative pitch, a trunk leaning forward a positive one
#define IMHAP_BOTH(L, R, sign, lo, hi, movement, source) \
  {Joint::L, sign, lo, hi, movement, source}, {Joint::R, sign, lo, hi, movement, source}
constexpr RomLimit kLimits[] = {
    {Joint::kSacroiliac, 1.0, -5.0, 5.0, "pelvis on sacrum (kept at 0 by every motion)", "assumed"},
    IMHAP_BOTH(kLHip, kRHip, -1.0, -30.0, 125.0, "flexion", "VA 38 CFR 4.71a (extension 30) / Merck (flexion 125)"),
    IMHAP_BOTH(kLKnee, kRKnee, 1.0, 0.0, 140.0, "flexion", "VA 38 CFR 4.71a"),
    IMHAP_BOTH(kLTalocrural, kRTalocrural, -1.0, -50.0, 20.0, "dorsiflexion", "Merck / AAOS (plantarflexion 50, dorsiflexion 20)"),
    IMHAP_BOTH(kLMetatarsophalangeal, kRMetatarsophalangeal, -1.0, -45.0, 90.0, "toe extension", "assumed (not in BIOMECH.md)"),
    {Joint::kVl5, 1.0, -30.0, 80.0, "lumbar flexion", "AAOS thoracolumbar"},
    {Joint::kSkullbase, 1.0, -45.0, 45.0, "cervical flexion", "AAOS"},
    IMHAP_BOTH(kLShoulder, kRShoulder, -1.0, -50.0, 180.0, "flexion", "Merck (extension 50) / VA (flexion 180)"),
    IMHAP_BOTH(kLElbow, kRElbow, -1.0, 0.0, 145.0, "flexion", "VA 38 CFR 4.71a"),
    IMHAP_BOTH(kLRadiocarpal, kRRadiocarpal, -1.0, -70.0, 80.0, "wrist flexion", "VA 38 CFR 4.71a"),
};
#undef IMHAP_BOTH

}  // namespace

std::span<const RomLimit> RomLimits() { return kLimits; }

std::optional<RomLimit> FindRomLimit(Joint joint) {
  for (const RomLimit& limit : kLimits) {
    if (limit.joint == joint) return limit;
  }
  return std::nullopt;
}

double PitchOf(const Quat& q) {
  // R = Rx(a) Rz(b) Ry(c) has R(2,1) = sin a cos b and R(1,1) = cos a cos b, cos b >= 0, so the
  // pitch a covers the full circle (flexion beyond 90 degrees included)
  const Eigen::Matrix3d r = q.toRotationMatrix();
  return Atan2(r(2, 1), r(1, 1));
}

double AnatomicalAngleDegrees(Joint joint, const Quat& local_rotation) {
  const auto limit = FindRomLimit(joint);
  const double sign = limit ? limit->sign : 1.0;
  const double angle = RadiansToDegrees(sign * PitchOf(local_rotation));
  if (!limit) return angle;
  double best = angle, best_excess = 1e300;
  for (double candidate : {angle - 360.0, angle, angle + 360.0}) {
    const double excess = std::max({limit->min_degrees - candidate, candidate - limit->max_degrees, 0.0});
    if (excess < best_excess) {
      best_excess = excess;
      best = candidate;
    }
  }
  return best;
}

}  // namespace imhap
