// The gait laboratory's view of a generated clip: markers from joint and site positions (hip,
// knee, ankle joint centres; heel site; ball = metatarsophalangeal joint), in the sagittal plane
// of a walk along +Z, events from the contacts, the steady middle stride.
#pragma once

#include <string>

#include "gait_analysis.h"
#include "imhap/core/clip.h"
#include "imhap/core/kinematics.h"

namespace imhap::gaitlab {

inline LegMarkers MarkersOf(const ModelPose& m, int side) {
  auto p = [](const Vec3& v) { return P2{v.z(), v.y()}; };
  const int h = Index(side == 0 ? Joint::kLHip : Joint::kRHip);
  return {p(m.joint_positions[h]), p(m.joint_positions[h + 1]), p(m.joint_positions[h + 2]),
          p(m.site_positions[Index(side == 0 ? Site::kLHeel : Site::kRHeel)]), p(m.joint_positions[h + 3])};
}

struct StrideAnalysis {
  bool ok = false;
  std::string why;
  Curves curves;
  double hs1 = 0.0, hs2 = 0.0, to = 0.0;  // frames (fractional)
  double stride_time = 0.0, stride_length = 0.0, speed = 0.0;
  double stance = 0.0, double_support = 0.0;  // % of the cycle
  double foot_flat = 0.0, heel_off = 0.0;     // % of the cycle
  int side = 0;
};

// heel strikes of `side`: frames where its heel contact begins
inline std::vector<int> HeelStrikes(const Clip& clip, int side) {
  std::vector<int> out;
  const Site heel = side == 0 ? Site::kLHeel : Site::kRHeel;
  const Site toe = side == 0 ? Site::kLToeTip : Site::kRToeTip;
  for (std::size_t f = 1; f < clip.frames.size(); ++f) {
    const bool down = HasContact(clip.frames[f], heel) || HasContact(clip.frames[f], toe);
    const bool was = HasContact(clip.frames[f - 1], heel) || HasContact(clip.frames[f - 1], toe);
    if (down && !was && HasContact(clip.frames[f], heel)) out.push_back(int(f));
  }
  return out;
}

// the stride of `side` from its heel strike number `index` (0-based among its strikes) to the next
inline StrideAnalysis AnalyseStride(const Clip& clip, int side, int index, bool filter = true) {
  StrideAnalysis a;
  a.side = side;
  const std::vector<int> hs = HeelStrikes(clip, side);
  if (int(hs.size()) < index + 2) {
    a.why = "fewer than " + std::to_string(index + 2) + " heel strikes";
    return a;
  }
  Trial t;
  t.fs = clip.fps;
  for (const ClipFrame& f : clip.frames) t.frames.push_back(MarkersOf(f.model, side));
  Trial rest;
  rest.fs = clip.fps;
  ModelPose standing;
  ForwardKinematics(clip.skeleton, Pose::Rest(clip.skeleton), &standing);
  const double ankle_reference = AnkleAngle(MarkersOf(standing, side));
  if (filter) t = Filtered(t);
  a.hs1 = hs[index];
  a.hs2 = hs[index + 1];
  const Site heel = side == 0 ? Site::kLHeel : Site::kRHeel;
  const Site toe = side == 0 ? Site::kLToeTip : Site::kRToeTip;
  const Site oheel = side == 0 ? Site::kRHeel : Site::kLHeel;
  const Site otoe = side == 0 ? Site::kRToeTip : Site::kLToeTip;
  int to = -1, ff = -1, ho = -1, other_to = -1, other_hs = -1;
  for (int f = hs[index]; f < hs[index + 1]; ++f) {
    const ClipFrame& fr = clip.frames[f];
    const bool h = HasContact(fr, heel), tt = HasContact(fr, toe);
    if (ff < 0 && h && tt) ff = f;
    if (ff >= 0 && ho < 0 && !h && tt) ho = f;
    if (to < 0 && f > hs[index] && !h && !tt) to = f;
    const bool od = HasContact(fr, oheel) || HasContact(fr, otoe);
    if (other_to < 0 && !od) other_to = f;
    if (other_to >= 0 && other_hs < 0 && od) other_hs = f;
  }
  a.to = to;
  const double span = a.hs2 - a.hs1;
  a.curves = CurvesOf(t, a.hs1, a.hs2, a.to, ankle_reference);
  a.stance = 100.0 * (to - a.hs1) / span;
  a.double_support = 100.0 * ((other_to - a.hs1) + (to - other_hs)) / span;
  a.foot_flat = 100.0 * (ff - a.hs1) / span;
  a.heel_off = 100.0 * (ho - a.hs1) / span;
  a.stride_time = span / clip.fps;
  const auto& m1 = clip.frames[hs[index]].model.site_positions[Index(heel)];
  const auto& m2 = clip.frames[hs[index + 1]].model.site_positions[Index(heel)];
  a.stride_length = m2.z() - m1.z();
  a.speed = a.stride_length / a.stride_time;
  a.ok = to > 0 && ff > 0 && ho > 0 && other_to > 0 && other_hs > 0;
  if (!a.ok) a.why = "events not found";
  return a;
}

}  // namespace imhap::gaitlab
