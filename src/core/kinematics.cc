#include "imhap/core/kinematics.h"

#include <algorithm>
#include <cmath>

#include "imhap/core/fast_math.h"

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

Vec3 SagittalForwardKinematics(const Skeleton& skeleton, const SagittalPose& sagittal, double root_x,
                               double heading, Pose* pose, ModelPose* model) {
  // Rotations about X leave x alone and turn (y, z) in the plane, so the chain is 2D: per joint
  // the half-angle cosine and sine of its local pitch (left and right joints often share an
  // angle; zero angles need no trigonometry), of its world pitch (a complex product with the
  // parent's), and the full-angle cosine and sine of its world pitch (double-angle formulas).
  std::array<double, kJointCount> half_c, half_s;  // local pitch, half angle
  std::array<double, kJointCount> world_hc, world_hs;  // world pitch, half angle
  std::array<double, kJointCount> world_c, world_s;  // world pitch, full angle
  std::array<double, kJointCount> x, y, z;  // joint positions relative to the root, heading frame
  const auto& pitch = sagittal.pitch;
  for (int j = 0; j < kJointCount; ++j) {
    const double angle = pitch[j];
    if (angle == 0.0) {
      half_c[j] = 1.0;
      half_s[j] = 0.0;
    } else if (j >= 6 && j <= 9 && angle == pitch[j - 4]) {  // right leg mirrors left
      half_c[j] = half_c[j - 4];
      half_s[j] = half_s[j - 4];
    } else if (j >= 15 && angle == pitch[j - 3]) {  // right arm mirrors left
      half_c[j] = half_c[j - 3];
      half_s[j] = half_s[j - 3];
    } else {
      SinCos(0.5 * angle, &half_s[j], &half_c[j]);
    }
  }
  world_hc[0] = half_c[0];
  world_hs[0] = half_s[0];
  x[0] = y[0] = z[0] = 0.0;
  for (int j = 1; j < kJointCount; ++j) {
    const int p = kJointParents[j];
    world_hc[j] = world_hc[p] * half_c[j] - world_hs[p] * half_s[j];
    world_hs[j] = world_hs[p] * half_c[j] + world_hc[p] * half_s[j];
  }
  for (int j = 0; j < kJointCount; ++j) {
    world_c[j] = world_hc[j] * world_hc[j] - world_hs[j] * world_hs[j];
    world_s[j] = 2.0 * world_hc[j] * world_hs[j];
  }
  for (int j = 1; j < kJointCount; ++j) {
    const int p = kJointParents[j];
    const Vec3& o = skeleton.offsets[j];
    x[j] = x[p] + o.x();
    y[j] = y[p] + world_c[p] * o.y() - world_s[p] * o.z();
    z[j] = z[p] + world_s[p] * o.y() + world_c[p] * o.z();
  }
  double mx = 0.0, my = 0.0, mz = 0.0;
  for (int j = 0; j < kJointCount; ++j) {
    const double m = skeleton.segment_mass[j];
    const Vec3& c = skeleton.segment_com[j];
    mx += m * (x[j] + c.x());
    my += m * (y[j] + world_c[j] * c.y() - world_s[j] * c.z());
    mz += m * (z[j] + world_s[j] * c.y() + world_c[j] * c.z());
  }

  // local rotations; the root also carries the heading
  double yaw_c = 1.0, yaw_s = 0.0;
  if (heading != 0.0) SinCos(0.5 * heading, &yaw_s, &yaw_c);
  for (int j = 0; j < kJointCount; ++j) pose->rotations[j] = Quat(half_c[j], half_s[j], 0.0, 0.0);
  // yaw (about Y) times pitch (about X): (yc, 0, ys, 0) * (hc, hs, 0, 0)
  pose->rotations[0] = Quat(yaw_c * half_c[0], yaw_c * half_s[0], yaw_s * half_c[0], -yaw_s * half_s[0]);
  // world: position = root + yaw * relative
  const double cy = yaw_c * yaw_c - yaw_s * yaw_s, sy = 2.0 * yaw_c * yaw_s;  // full yaw angle
  const Vec3 root(root_x + sy * sagittal.root_forward, sagittal.root_height, cy * sagittal.root_forward);
  pose->root_translation = root;
  auto world = [&](double rx, double ry, double rz) { return Vec3(root.x() + cy * rx + sy * rz, root.y() + ry, root.z() - sy * rx + cy * rz); };
  for (int j = 0; j < kJointCount; ++j) {
    model->joint_positions[j] = world(x[j], y[j], z[j]);
    model->joint_orientations[j] =
        Quat(yaw_c * world_hc[j], yaw_c * world_hs[j], yaw_s * world_hc[j], -yaw_s * world_hs[j]);
  }
  for (int i = 0; i < kSiteCount; ++i) {
    const int j = Index(kSiteJoints[i]);
    const Vec3& o = skeleton.site_offsets[i];
    model->site_positions[i] = world(x[j] + o.x(), y[j] + world_c[j] * o.y() - world_s[j] * o.z(),
                                     z[j] + world_s[j] * o.y() + world_c[j] * o.z());
  }
  const double inverse_mass = 1.0 / skeleton.total_mass;
  return world(mx * inverse_mass, my * inverse_mass, mz * inverse_mass);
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
  // angle at the root between the root-target line and the upper link (law of cosines), as its
  // cosine and sine: the upper link is the line's direction turned by it
  const double cos_root = std::clamp(
      (upper * upper + clamped * clamped - lower * lower) / (2.0 * upper * clamped), -1.0, 1.0);
  const double sin_root = std::sqrt(std::max(0.0, 1.0 - cos_root * cos_root));
  const Vec2 line = distance > 1e-12 ? Vec2(d / distance) : Vec2(0, -1);
  // counter-clockwise in the (z, y) plane when middle_forward: ahead of a limb pointing down
  const double s = middle_forward ? sin_root : -sin_root;
  const Vec2 along(line.x() * cos_root - line.y() * s, line.x() * s + line.y() * cos_root);
  out.upper_pitch = PitchOfDownLink(along);
  out.middle = root + upper * along;
  const Vec2 end = root + line * clamped;
  out.lower_pitch = PitchOfDownLink(end - out.middle);
  return out;
}

Vec3 RestOffsetFromRoot(const Skeleton& skeleton, int joint) {
  Vec3 sum = Vec3::Zero();
  for (int j = joint; j > 0; j = kJointParents[j]) sum += skeleton.offsets[j];
  return sum;
}

}  // namespace imhap
