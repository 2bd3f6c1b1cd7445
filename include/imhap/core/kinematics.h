// Poses, forward kinematics, centre of mass, sagittal two-link IK and the paper's 2D -> 3D lift.
#pragma once

#include <array>

#include "imhap/core/fast_math.h"
#include "imhap/core/skeleton.h"

namespace imhap {

// A pose in local terms: the root's world translation and every joint's rotation relative to
// its rest frame (the rest frame is parallel to the parent's).
struct Pose {
  Vec3 root_translation = Vec3::Zero();  // m, world position of humanoid_root
  std::array<Quat, kJointCount> rotations;  // local rotation of each joint (root: world)

  Pose() { rotations.fill(Quat::Identity()); }
  // the rest pose of `skeleton`: identity rotations, root at its rest position
  static Pose Rest(const Skeleton& skeleton);
};

// A pose in world terms, the output of forward kinematics.
struct ModelPose {
  std::array<Vec3, kJointCount> joint_positions;     // m, world
  std::array<Quat, kJointCount> joint_orientations;  // world_from_joint rotation
  std::array<Vec3, kSiteCount> site_positions;       // m, world
};

// Forward kinematics: world_from_joint = world_from_parent * translate(offset) * rotate(local).
void ForwardKinematics(const Skeleton& skeleton, const Pose& pose, ModelPose* model);

// World position of a segment's centre of mass.
inline Vec3 SegmentCom(const Skeleton& skeleton, const ModelPose& model, int joint) {
  return model.joint_positions[joint] + model.joint_orientations[joint] * skeleton.segment_com[joint];
}

// Whole-body centre of mass (m, world) from a model pose: mass-weighted mean of segment CoMs.
Vec3 CenterOfMass(const Skeleton& skeleton, const ModelPose& model);

// Whole-body centre of mass computed independently of CenterOfMass: a reversed pass that
// accumulates each subtree's mass and first mass moment in its parent's frame (composite rigid
// bodies), using only local transforms. Used to cross-check CenterOfMass.
Vec3 CenterOfMassComposite(const Skeleton& skeleton, const Pose& pose);

// --- sagittal design ------------------------------------------------------------------------
// Motions are designed in the sagittal plane (the character's Y-Z plane): the root has two
// translations and one rotation, every other joint one rotation about the lateral X axis.
// A 2D point is (z, y): forward, up.

// A sagittal pose: root position (forward, up), and per joint a pitch in radians (rotation about
// +X; positive turns +Y toward +Z). pitch[0] is the root's.
struct SagittalPose {
  double root_forward = 0.0;  // m
  double root_height = 0.0;   // m
  std::array<double, kJointCount> pitch{};
};

// The paper's 2D -> 3D lift: translations out of the plane are zero (the root keeps `root_x`),
// a pitch theta becomes the rotation (theta, 0, 0) about X; `heading` (radians about +Y) turns
// the whole pose.
void LiftToPose(const SagittalPose& sagittal, double root_x, double heading, Pose* pose);

// LiftToPose followed by ForwardKinematics and CenterOfMass, computed with one half-angle sine
// and cosine per distinct joint angle (rotations about X compose as complex products): the
// fast path of every sagittal generator. Writes `pose` and `model`, returns the CoM (m, world).
Vec3 SagittalForwardKinematics(const Skeleton& skeleton, const SagittalPose& sagittal, double root_x,
                               double heading, Pose* pose, ModelPose* model);

// Pitch of a link whose rest direction points straight down (-Y) so that it points along `d`
// (a (z, y) vector): a down vector pitched by p points to (-sin p, -cos p).
inline double PitchOfDownLink(const Vec2& d) { return Atan2(-d.x(), -d.y()); }

// Solution of a two-link chain in the sagittal plane, as the world pitches of both links
// (rest direction down, as legs and arms).
struct TwoLinkSolution {
  double upper_pitch = 0.0;  // rad, world pitch of the upper link (thigh, upper arm)
  double lower_pitch = 0.0;  // rad, world pitch of the lower link (calf, forearm)
  Vec2 middle = Vec2::Zero();  // (z, y) of the middle joint (knee, elbow)
  bool reached = false;      // false: target out of reach, chain stretched toward it
};

// Analytic two-link IK in the (z, y) plane from `root` to `target` with link lengths `upper`
// and `lower` (m). `middle_forward` puts the middle joint counter-clockwise of the root-to-target
// line in the (z, y) plane, which is ahead of it for a limb pointing down (knees); false puts it
// clockwise, behind a limb pointing down (elbows). Out-of-reach targets give the straightest chain
// pointing at the target.
TwoLinkSolution SolveTwoLink(const Vec2& root, const Vec2& target, double upper, double lower,
                             bool middle_forward);

// Rest-frame offset of `joint` from the root, summed down the chain (m).
Vec3 RestOffsetFromRoot(const Skeleton& skeleton, int joint);

}  // namespace imhap
