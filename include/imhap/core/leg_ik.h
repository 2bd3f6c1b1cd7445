// Analytic 3D inverse kinematics of one leg (hip - knee - ankle) with a hinged knee, for motions
// whose pelvis yaws, lists or sways while the feet are planted at arbitrary headings.
//
// The leg is a rigid plane: the plane through the hip joint centre, the ankle target and the
// foot's forward direction (foot_world * +Z). The knee bends in that plane, ahead of the
// hip-ankle line toward the foot's forward direction (like a human knee); the thigh's twist
// about its own axis is chosen so that the knee's flexion axis (thigh-local +X) is the plane's
// normal, which makes the knee a pure pitch about +X with flexion >= 0 (the codebase's sign:
// positive pitch = flexion, see rom.cc). The ankle then absorbs whatever rotation remains, so the
// foot's world orientation is exactly foot_world.
//
// Closed form, no iterations and no trigonometric calls (square roots and one matrix-to-
// quaternion conversion): well under a microsecond per call.
#pragma once

#include "imhap/core/skeleton.h"

namespace imhap {

enum class Side { kLeft, kRight };

// The joints of one leg.
constexpr Joint HipJoint(Side side) { return side == Side::kLeft ? Joint::kLHip : Joint::kRHip; }
constexpr Joint KneeJoint(Side side) { return side == Side::kLeft ? Joint::kLKnee : Joint::kRKnee; }
constexpr Joint AnkleJoint(Side side) { return side == Side::kLeft ? Joint::kLTalocrural : Joint::kRTalocrural; }

struct LegIkResult {
  Quat hip = Quat::Identity();    // local rotation of l_hip/r_hip (relative to the sacroiliac/pelvis frame)
  Quat knee = Quat::Identity();   // local rotation of the knee: a pure pitch about +X, angle in [0, pi] (flexion)
  Quat ankle = Quat::Identity();  // local rotation of the talocrural joint so the foot's world orientation is foot_world
  bool reached = true;            // false when the ankle target is out of reach (see SolveLegIk)
};

// Solves one leg.
//   pelvis_world: world orientation of the sacroiliac (pelvis) joint frame, the hip's parent;
//   hip_world:    world position of that side's hip joint centre (as forward kinematics puts it);
//   ankle_target: world position wanted for the ankle (talocrural) joint centre;
//   foot_world:   world orientation wanted for the talocrural joint frame (the foot), unit.
// Putting hip/knee/ankle into a Pose and running ForwardKinematics puts the ankle joint on the
// target and gives the foot the orientation foot_world (both to rounding).
//
// Thigh and shank lengths are the norms of skeleton.offsets of the knee and the ankle, which must
// point straight down (-Y) in the rest frame, as BuildSkeleton makes them; any proportions work.
//
// Out of reach (reached = false): a target farther than thigh + shank gives the straight leg
// pointing at it; a target nearer than |thigh - shank| (only possible with unequal segments) gives
// the fully folded leg pointing at it. The foot orientation is still exactly foot_world.
//
// Near full extension the angles are as sensitive as the geometry itself (a target 1e-16 m short of
// full extension really bends the knee by ~1e-8 rad); the knee's height off the hip-ankle line is
// computed from Heron's product, so the ankle still lands on the target to rounding.
//
// Degenerate cases, deterministic and finite: a straight leg has zero flexion and any foot
// direction not along the leg fixes the plane. When the foot's forward direction is parallel to
// the hip-ankle line (within 1e-9 rad) the plane is fixed by the foot's up axis (foot_world * +Y)
// instead, signed so that it points forward for a pitched foot (toes down: up; toes up: -up).
// When the target coincides with the hip the line is taken along the pelvis' down axis.
LegIkResult SolveLegIk(const Skeleton& skeleton, Side side, const Quat& pelvis_world, const Vec3& hip_world,
                       const Vec3& ankle_target, const Quat& foot_world);

}  // namespace imhap
