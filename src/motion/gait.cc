#include "gait.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace imhap::detail {
namespace {
Vec2 ZY(const Vec3& v) { return Vec2(v.z(), v.y()); }
// z-component of the cross product in the (z, y) plane: > 0 when b is counter-clockwise of a
double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
}  // namespace

FootGeometry::FootGeometry(const Skeleton& sk) {
  heel = ZY(sk.site_offsets[Index(Site::kLHeel)]);
  ball = ZY(sk.offsets[Index(Joint::kLMetatarsophalangeal)]);
  toe = sk.site_offsets[Index(Site::kLToeTip)].z();
  ankle_height = (sk.root_rest_position + RestOffsetFromRoot(sk, Index(Joint::kLTalocrural))).y();
}

Vec2 HeelOf(const FootGeometry& foot, const FootPose& pose) { return pose.ankle + RotatePitch(foot.heel, pose.pitch); }
Vec2 BallOf(const FootGeometry& foot, const FootPose& pose) { return pose.ankle + RotatePitch(foot.ball, pose.pitch); }
Vec2 ToeTipOf(const FootGeometry& foot, const FootPose& pose) {
  return BallOf(foot, pose) + RotatePitch(Vec2(foot.toe, 0.0), pose.toe_pitch);
}

FootPose FootFlat(const FootGeometry& foot, double ankle_z) {
  FootPose pose;
  pose.ankle = Vec2(ankle_z, foot.ankle_height);
  pose.contacts = kHeelDown | kToeDown;
  return pose;
}

FootPose FootOnHeel(const FootGeometry& foot, double ankle_z, double pitch) {
  const Vec2 heel = Vec2(ankle_z, foot.ankle_height) + foot.heel;
  FootPose pose;
  pose.pitch = pitch;
  pose.toe_pitch = pitch;
  pose.ankle = heel - RotatePitch(foot.heel, pitch);
  pose.contacts = pitch < 0.0 ? kHeelDown : kHeelDown | kToeDown;
  return pose;
}

FootPose FootOnBall(const FootGeometry& foot, double ankle_z, double pitch) {
  const Vec2 ball = Vec2(ankle_z, foot.ankle_height) + foot.ball;
  FootPose pose;
  pose.pitch = pitch;
  pose.toe_pitch = 0.0;
  pose.ankle = ball - RotatePitch(foot.ball, pitch);
  // a heel up by less than a micrometre is down
  pose.contacts = pitch * 0.2 > 1e-6 ? kToeDown : kHeelDown | kToeDown;
  return pose;
}

bool IntersectCircles(const Vec2& c1, double r1, const Vec2& c2, double r2, bool left, Vec2* point) {
  const Vec2 d = c2 - c1;
  const double dist = d.norm();
  if (dist < 1e-12) {
    *point = c1 + Vec2(0.0, r1);
    return false;
  }
  const Vec2 u = d / dist;
  const double a = (r1 * r1 - r2 * r2 + dist * dist) / (2.0 * dist);
  const double h2 = r1 * r1 - a * a;
  if (h2 < 0.0) {
    *point = c1 + std::clamp(a, -r1, r1) * u;
    return false;
  }
  const Vec2 normal(-u.y(), u.x());
  *point = c1 + a * u + (left ? 1.0 : -1.0) * std::sqrt(h2) * normal;
  return true;
}

LegPitches SolveLeg(const SagittalRig& rig, const Vec2& hip, const FootPose& foot, double pelvis_pitch) {
  return LegFrom(SolveTwoLink(hip, foot.ankle, rig.thigh, rig.shank, true), foot, pelvis_pitch);
}

LegPitches LegFrom(const TwoLinkSolution& ik, const FootPose& foot, double pelvis_pitch) {
  LegPitches leg;
  leg.thigh = ik.upper_pitch;
  leg.shank = ik.lower_pitch;
  leg.reached = ik.reached;
  leg.hip = ik.upper_pitch - pelvis_pitch;
  leg.knee = ik.lower_pitch - ik.upper_pitch;
  leg.ankle = foot.pitch - ik.lower_pitch;
  leg.toe = foot.toe_pitch - foot.pitch;
  return leg;
}

FootPose PlantOnPrint(const SagittalRig& rig, const FootGeometry& foot, double ankle_z, const Vec2& hip,
                      double max_dorsiflexion, TwoLinkSolution* leg) {
  const FootPose flat = FootFlat(foot, ankle_z);
  const Vec2 ball = flat.ankle + foot.ball;
  *leg = SolveTwoLink(hip, flat.ankle, rig.thigh, rig.shank, true);
  if (leg->reached && leg->lower_pitch <= max_dorsiflexion) return flat;
  // heel off, the ankle held at the limit: ball, ankle and knee turn as one piece about the
  // ball; the knee lies on the circle of the thigh's length about the hip. Of the two places
  // there, the one that turns the foot least continues the flat foot.
  const Vec2 knee_rest = -foot.ball + rig.shank * Vec2(std::sin(max_dorsiflexion), std::cos(max_dorsiflexion));
  Vec2 knees[2];
  if (IntersectCircles(ball, knee_rest.norm(), hip, rig.thigh, false, &knees[0]) &&
      IntersectCircles(ball, knee_rest.norm(), hip, rig.thigh, true, &knees[1])) {
    double pitch = 1e9;
    Vec2 knee = knees[0];
    for (const Vec2& k : knees) {
      double candidate = PitchAngleOf(k - ball) - PitchAngleOf(knee_rest);
      candidate = std::remainder(candidate, 2.0 * kPi);
      // the knee must bend forward (flexion >= 0: counter-clockwise of the hip-ankle line), not back
      const Vec2 ankle = ball - RotatePitch(foot.ball, candidate);
      if (Cross(ankle - hip, k - hip) < -1e-12) continue;
      if (candidate >= -1e-12 && candidate < pitch) {
        pitch = candidate;
        knee = k;
      }
    }
    if (pitch > 1e8) return flat;
    pitch = std::max(pitch, 0.0);
    const FootPose rolled = FootOnBall(foot, ankle_z, pitch);
    leg->middle = knee;
    leg->upper_pitch = PitchOfDownLink(knee - hip);
    leg->lower_pitch = PitchOfDownLink(rolled.ankle - knee);
    leg->reached = true;
    return rolled;
  }
  // the hip is farther than that piece reaches: the knee on the line from the ball to the hip,
  // the ankle's dorsiflexion giving way until the leg is straight (continuous with the above,
  // which ends with the knee on that line)
  const Vec2 d = hip - ball;
  const double dist = d.norm();
  const double r = std::min(dist - rig.thigh, foot.ball.norm() + rig.shank);
  const Vec2 knee = ball + r * d / dist;
  Vec2 ankle;
  IntersectCircles(ball, foot.ball.norm(), knee, rig.shank, true, &ankle);
  const double pitch = std::max(0.0, PitchAngleOf(ankle - ball) - PitchAngleOf(-foot.ball));
  const FootPose rolled = FootOnBall(foot, ankle_z, pitch);
  *leg = SolveTwoLink(hip, rolled.ankle, rig.thigh, rig.shank, true);
  return rolled;
}

bool HoldAnkle(const SagittalRig& rig, const Vec2& pivot, const Vec2& pivot_offset, const Vec2& hip,
               double dorsiflexion, FootPose* pose, TwoLinkSolution* leg) {
  // the knee relative to the pivot with the foot flat and the ankle at the angle
  const Vec2 knee_rest = -pivot_offset + rig.shank * Vec2(std::sin(dorsiflexion), std::cos(dorsiflexion));
  // of the two places for the knee, the one nearer the foot's planned pitch
  Vec2 knees[2];
  if (!IntersectCircles(pivot, knee_rest.norm(), hip, rig.thigh, false, &knees[0])) return false;
  IntersectCircles(pivot, knee_rest.norm(), hip, rig.thigh, true, &knees[1]);
  double pitch = 0.0, best = 1e300;
  Vec2 knee = knees[0];

  for (const Vec2& k : knees) {
    const double candidate = pose->pitch + std::remainder(PitchAngleOf(k - pivot) - PitchAngleOf(knee_rest) - pose->pitch, 2.0 * kPi);
    const Vec2 ankle = pivot - RotatePitch(pivot_offset, candidate);
    if (Cross(ankle - hip, k - hip) < -1e-12) continue;  // a knee bent back
    if (std::abs(candidate - pose->pitch) < best) {
      best = std::abs(candidate - pose->pitch);
      pitch = candidate;
      knee = k;
    }
  }
  if (best > 1e299) return false;
  const double toe_relative = pose->toe_pitch - pose->pitch;
  pose->pitch = pitch;
  pose->toe_pitch = pitch + toe_relative;
  pose->ankle = pivot - RotatePitch(pivot_offset, pitch);
  leg->middle = knee;
  leg->upper_pitch = PitchOfDownLink(knee - hip);
  leg->lower_pitch = PitchOfDownLink(pose->ankle - knee);
  leg->reached = true;
  return true;
}

std::uint32_t SiteContacts(int side, const FootPose& foot) {
  const Site heel = side == 0 ? Site::kLHeel : Site::kRHeel;
  const Site toe = side == 0 ? Site::kLToeTip : Site::kRToeTip;
  std::uint32_t bits = 0;
  if (foot.contacts & kHeelDown) bits |= ContactBit(heel);
  if (foot.contacts & kToeDown) bits |= ContactBit(toe);
  return bits;
}

namespace {

// index of the other side's joint or site, itself when unsided
template <std::size_t N>
std::array<int, N> MirrorMap(const std::array<std::string_view, N>& names) {
  std::array<int, N> map{};
  for (std::size_t i = 0; i < N; ++i) {
    map[i] = int(i);
    const std::string_view n = names[i];
    if (n.size() < 2 || (n.substr(0, 2) != "l_" && n.substr(0, 2) != "r_")) continue;
    const std::string other = std::string(n[0] == 'l' ? "r_" : "l_") + std::string(n.substr(2));
    for (std::size_t k = 0; k < N; ++k) {
      if (names[k] == other) map[i] = int(k);
    }
  }
  return map;
}

const std::array<int, kJointCount>& JointMirror() {
  static const std::array<int, kJointCount> map = MirrorMap(kJointNames);
  return map;
}
const std::array<int, kSiteCount>& SiteMirror() {
  static const std::array<int, kSiteCount> map = MirrorMap(kSiteNames);
  return map;
}

Vec3 Mirrored(const Vec3& v) { return Vec3(-v.x(), v.y(), v.z()); }
Quat Mirrored(const Quat& q) { return Quat(q.w(), q.x(), -q.y(), -q.z()); }

}  // namespace

bool IsMirrorSymmetric(const Skeleton& sk) {
  const auto& joints = JointMirror();
  for (int j = 0; j < kJointCount; ++j) {
    const int m = joints[j];
    if (sk.offsets[m] != Mirrored(sk.offsets[j]) || sk.segment_mass[m] != sk.segment_mass[j] ||
        sk.segment_com[m] != Mirrored(sk.segment_com[j]) || sk.segment_length[m] != sk.segment_length[j]) {
      return false;
    }
  }
  const auto& sites = SiteMirror();
  for (int i = 0; i < kSiteCount; ++i) {
    if (sk.site_offsets[sites[i]] != Mirrored(sk.site_offsets[i])) return false;
  }
  return sk.root_rest_position.x() == 0.0;
}

void MirrorFrame(const ClipFrame& in, double shift, double dt, ClipFrame* out) {
  const auto& joints = JointMirror();
  const auto& sites = SiteMirror();
  const Vec3 forward(0.0, 0.0, shift);
  out->time = in.time + dt;
  out->pose.root_translation = Mirrored(in.pose.root_translation) + forward;
  for (int j = 0; j < kJointCount; ++j) {
    const int m = joints[j];
    out->pose.rotations[m] = Mirrored(in.pose.rotations[j]);
    out->model.joint_positions[m] = Mirrored(in.model.joint_positions[j]) + forward;
    out->model.joint_orientations[m] = Mirrored(in.model.joint_orientations[j]);
  }
  std::uint32_t contacts = 0;
  for (int i = 0; i < kSiteCount; ++i) {
    const int m = sites[i];
    out->model.site_positions[m] = Mirrored(in.model.site_positions[i]) + forward;
    if ((in.contacts >> i) & 1u) contacts |= 1u << m;
  }
  out->contacts = contacts;
  out->com = Mirrored(in.com) + forward;
  out->motion = in.motion;
  out->phase = in.phase;
}

}  // namespace imhap::detail
