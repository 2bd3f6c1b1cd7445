#include "imhap/core/kinematics.h"

#include <algorithm>
#include <cmath>

namespace imhap {

Pose Pose::Rest(const Skeleton& skeleton) {
  Pose pose;
  pose.root_translation = skeleton.root_rest_position;
  return pose;
}

void ForwardKinematics(const Skeleton& skeleton, const Pose& pose, ModelPose* model) {
  model->joint_positions[0] = pose.root_translation;
  model->joint_orientations[0] = pose.rotations[0];
  for (int j = 1; j < kJointCount; ++j) {
    const int parent = kJointParents[j];
    const Quat& world_from_parent = model->joint_orientations[parent];
    model->joint_positions[j] = model->joint_positions[parent] + world_from_parent * skeleton.offsets[j];
    model->joint_orientations[j] = world_from_parent * pose.rotations[j];
  }
  for (int s = 0; s < kSiteCount; ++s) {
    const int j = Index(kSiteJoints[s]);
    model->site_positions[s] = model->joint_positions[j] + model->joint_orientations[j] * skeleton.site_offsets[s];
  }
}

Vec3 CenterOfMass(const Skeleton& skeleton, const ModelPose& model) {
  Vec3 moment = Vec3::Zero();
  for (int j = 0; j < kJointCount; ++j) moment += skeleton.segment_mass[j] * SegmentCom(skeleton, model, j);
  return moment / skeleton.total_mass;
}

Vec3 CenterOfMassComposite(const Skeleton& skeleton, const Pose& pose) {
  // subtree mass and first moment about each joint's origin, in that joint's frame
  std::array<double, kJointCount> mass;
  std::array<Vec3, kJointCount> moment;
  for (int j = 0; j < kJointCount; ++j) {
    mass[j] = skeleton.segment_mass[j];
    moment[j] = skeleton.segment_mass[j] * skeleton.segment_com[j];
  }
  for (int j = kJointCount - 1; j > 0; --j) {
    const int parent = kJointParents[j];
    // child frame -> parent frame: p_parent = offset + R_local * p_child
    mass[parent] += mass[j];
    moment[parent] += mass[j] * skeleton.offsets[j] + pose.rotations[j] * moment[j];
  }
  return pose.root_translation + pose.rotations[0] * (moment[0] / mass[0]);
}

void LiftToPose(const SagittalPose& sagittal, double root_x, double heading, Pose* pose) {
  const Quat yaw = YawRotation(heading);
  pose->root_translation = Vec3(root_x, sagittal.root_height, 0.0) + yaw * Vec3(0, 0, sagittal.root_forward);
  pose->rotations[0] = yaw * PitchRotation(sagittal.pitch[0]);
  for (int j = 1; j < kJointCount; ++j) pose->rotations[j] = PitchRotation(sagittal.pitch[j]);
}

TwoLinkSolution SolveTwoLink(const Vec2& root, const Vec2& target, double upper, double lower,
                             bool middle_forward) {
  TwoLinkSolution out;
  const Vec2 d = target - root;
  const double distance = d.norm();
  const double reach_max = upper + lower;
  const double reach_min = std::abs(upper - lower);
  out.reached = distance <= reach_max * (1.0 + 1e-12) && distance >= reach_min;
  const double clamped = std::clamp(distance, std::max(reach_min, 1e-9), reach_max);
  // angle at the root between the root-target line and the upper link (law of cosines)
  const double cos_root = std::clamp(
      (upper * upper + clamped * clamped - lower * lower) / (2.0 * upper * clamped), -1.0, 1.0);
  const double root_angle = std::acos(cos_root);
  const double line_pitch = distance > 1e-12 ? PitchOfDownLink(d) : 0.0;
  // a smaller pitch moves a down-pointing link toward +z
  out.upper_pitch = middle_forward ? line_pitch - root_angle : line_pitch + root_angle;
  out.middle = root + upper * Vec2(-std::sin(out.upper_pitch), -std::cos(out.upper_pitch));
  const Vec2 end = root + (distance > 1e-12 ? d / distance : Vec2(0, -1)) * clamped;
  out.lower_pitch = PitchOfDownLink(end - out.middle);
  return out;
}

Vec3 RestOffsetFromRoot(const Skeleton& skeleton, int joint) {
  Vec3 sum = Vec3::Zero();
  for (int j = joint; j > 0; j = kJointParents[j]) sum += skeleton.offsets[j];
  return sum;
}

}  // namespace imhap
