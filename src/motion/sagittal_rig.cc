#include "sagittal_rig.h"

#include <algorithm>
#include <utility>

#include "imhap/core/format.h"
#include "imhap/core/rom.h"

namespace imhap::detail {
namespace {
Vec2 ZY(const Vec3& v) { return Vec2(v.z(), v.y()); }

// an angle beyond a limit, with enough decimals that it does not read as the limit itself
std::string AngleText(double angle, const RomLimit& limit) {
  const bool close = std::abs(angle - limit.min_degrees) < 0.05 || std::abs(angle - limit.max_degrees) < 0.05;
  return FormatFixed(angle, close ? 3 : 1);
}
}  // namespace

SagittalRig::SagittalRig(const Skeleton& sk) : skeleton(&sk) {
  thigh = sk.segment_length[Index(Joint::kLHip)];
  shank = sk.segment_length[Index(Joint::kLKnee)];
  upper_arm = sk.segment_length[Index(Joint::kLShoulder)];
  forearm = sk.segment_length[Index(Joint::kLElbow)];
  root_to_hip = ZY(RestOffsetFromRoot(sk, Index(Joint::kLHip)));
  root_to_vl5 = ZY(sk.offsets[Index(Joint::kVl5)]);
  vl5_to_shoulder = ZY(sk.offsets[Index(Joint::kLShoulder)]);
  ankle_rest = ZY(sk.root_rest_position + RestOffsetFromRoot(sk, Index(Joint::kLTalocrural)));
  heel_z = sk.site_offsets[Index(Site::kLHeel)].z();
  ball_z = sk.offsets[Index(Joint::kLMetatarsophalangeal)].z();
  toe_z = ball_z + sk.site_offsets[Index(Site::kLToeTip)].z();
  hip_standing_height = sk.root_rest_position.y() + root_to_hip.y();
  ischial_height = -sk.site_offsets[Index(Site::kLIschialTuberosity)].y();
}

Status CheckSymmetricLimbs(const Skeleton& sk, std::string_view motion) {
  // (left segment, offset to the right one)
  const std::pair<Joint, int> limbs[] = {{Joint::kLHip, 4}, {Joint::kLKnee, 4}, {Joint::kLTalocrural, 4},
                                         {Joint::kLMetatarsophalangeal, 4}, {Joint::kLShoulder, 3},
                                         {Joint::kLElbow, 3}, {Joint::kLRadiocarpal, 3}};
  for (const auto& [left_joint, offset] : limbs) {
    const int j = Index(left_joint);
    const double left = sk.segment_length[j], right = sk.segment_length[j + offset];
    if (std::abs(left - right) > 1e-9) {
      const std::string name(kSegmentNames[j].substr(2));
      const char* limbs_name = offset == 4 ? "legs" : "arms";
      return MakeError(ErrorCode::kInfeasible,
                       std::string(motion) + ": the " + limbs_name + " differ (l_" + name + " " + FormatNumber(left) +
                           " m, r_" + name + " " + FormatNumber(right) + " m); this motion moves both " + limbs_name +
                           " alike and needs them equal (set body." + name + ".length to change both)");
    }
  }
  return Status::Ok();
}

bool BuildSagittal(const SagittalRig& rig, const SymmetricPose& s, SagittalPose* out) {
  SagittalPose& sagittal = *out;
  const Vec2 root = s.hip - RotatePitch(rig.root_to_hip, s.pelvis_tilt);
  sagittal.root_forward = root.x();
  sagittal.root_height = root.y();
  TwoLinkSolution leg;
  if (s.legs_given) {
    leg.upper_pitch = s.thigh_pitch;
    leg.lower_pitch = s.shank_pitch;
    leg.reached = true;
  } else {
    leg = SolveTwoLink(s.hip, s.ankle, rig.thigh, rig.shank, true);
  }
  auto& p = sagittal.pitch;
  p[Index(Joint::kHumanoidRoot)] = s.pelvis_tilt;
  for (Joint hip : {Joint::kLHip, Joint::kRHip}) {
    const int h = Index(hip);
    p[h] = leg.upper_pitch - s.pelvis_tilt;
    p[h + 1] = leg.lower_pitch - leg.upper_pitch;  // knee
    p[h + 2] = -leg.lower_pitch;                   // ankle: the foot stays flat
    p[h + 3] = 0.0;
  }
  p[Index(Joint::kVl5)] = s.lumbar;
  // the head turns back up by half the trunk's lean (at most 40 deg), so the gaze stays ahead
  p[Index(Joint::kSkullbase)] = -std::clamp(0.5 * s.trunk(), -DegreesToRadians(40.0), DegreesToRadians(40.0));
  for (Joint shoulder : {Joint::kLShoulder, Joint::kRShoulder}) {
    p[Index(shoulder)] = s.shoulder;
    p[Index(shoulder) + 1] = s.elbow;
  }
  return leg.reached;
}

bool BuildPose(const SagittalRig& rig, const SymmetricPose& s, Pose* pose) {
  SagittalPose sagittal;
  const bool reached = BuildSagittal(rig, s, &sagittal);
  LiftToPose(sagittal, 0.0, 0.0, pose);
  return reached;
}

Vec2 ShoulderPosition(const SagittalRig& rig, const Vec2& hip, double pelvis_tilt, double lumbar) {
  const Vec2 root = hip - RotatePitch(rig.root_to_hip, pelvis_tilt);
  return root + RotatePitch(rig.root_to_vl5, pelvis_tilt) +
         RotatePitch(rig.vl5_to_shoulder, pelvis_tilt + lumbar);
}

void RestHandsOnThighs(const SagittalRig& rig, SymmetricPose* s) {
  const TwoLinkSolution leg = SolveTwoLink(s->hip, s->ankle, rig.thigh, rig.shank, true);
  const Vec2 along = (leg.middle - s->hip) / rig.thigh;
  const Vec2 up(-along.y(), along.x());
  const double thigh_radius = 0.035 * rig.skeleton->stature;
  const Vec2 wrist = s->hip + 0.55 * rig.thigh * along + thigh_radius * up;
  const Vec2 shoulder = ShoulderPosition(rig, s->hip, s->pelvis_tilt, s->lumbar);
  const TwoLinkSolution arm = SolveTwoLink(shoulder, wrist, rig.upper_arm, rig.forearm, false);
  s->shoulder = arm.upper_pitch - s->trunk();
  s->elbow = arm.lower_pitch - arm.upper_pitch;
}

Vec3 ComOf(const SagittalRig& rig, const SymmetricPose& s) {
  SagittalPose sagittal;
  BuildSagittal(rig, s, &sagittal);
  Pose pose;
  ModelPose model;
  return SagittalForwardKinematics(*rig.skeleton, sagittal, 0.0, 0.0, &pose, &model);
}

void AppendFrame(Clip* clip, const SagittalRig& rig, const SymmetricPose& s, double time,
                 std::uint32_t contacts, int motion, int phase) {
  SagittalPose sagittal;
  BuildSagittal(rig, s, &sagittal);
  ClipFrame& frame = clip->frames.emplace_back();
  frame.time = time;
  frame.com = SagittalForwardKinematics(*rig.skeleton, sagittal, 0.0, 0.0, &frame.pose, &frame.model);
  frame.contacts = contacts;
  frame.motion = motion;
  frame.phase = phase;
}

std::optional<std::string> RomViolationOf(const Pose& pose) {
  for (const RomLimit& limit : RomLimits()) {
    const double angle = AnatomicalAngleDegrees(limit.joint, pose.rotations[Index(limit.joint)]);
    if (angle < limit.min_degrees - 1e-9 || angle > limit.max_degrees + 1e-9) {
      return std::string(kJointNames[Index(limit.joint)]) + " " + std::string(limit.movement) + " " +
             AngleText(angle, limit) + " deg (allowed [" + FormatNumber(limit.min_degrees) + ", " +
             FormatNumber(limit.max_degrees) + "])";
    }
  }
  return std::nullopt;
}

std::optional<std::string> RomViolationOf(const SagittalPose& pose) {
  for (const RomLimit& limit : RomLimits()) {
    // the same unwrapping as AnatomicalAngleDegrees: the turn nearest the allowed range
    const double raw = RadiansToDegrees(limit.sign * pose.pitch[Index(limit.joint)]);
    if (raw >= limit.min_degrees && raw <= limit.max_degrees) continue;
    double angle = raw, least = 1e300;
    for (double candidate : {raw - 360.0, raw, raw + 360.0}) {
      const double excess = std::max({limit.min_degrees - candidate, candidate - limit.max_degrees, 0.0});
      if (excess < least) {
        least = excess;
        angle = candidate;
      }
    }
    if (angle < limit.min_degrees - 1e-9 || angle > limit.max_degrees + 1e-9) {
      return std::string(kJointNames[Index(limit.joint)]) + " " + std::string(limit.movement) + " " +
             AngleText(angle, limit) + " deg (allowed [" + FormatNumber(limit.min_degrees) + ", " +
             FormatNumber(limit.max_degrees) + "])";
    }
  }
  return std::nullopt;
}

std::uint32_t FeetFlatContacts() {
  return ContactBit(Site::kLHeel) | ContactBit(Site::kLToeTip) | ContactBit(Site::kRHeel) |
         ContactBit(Site::kRToeTip);
}

}  // namespace imhap::detail
