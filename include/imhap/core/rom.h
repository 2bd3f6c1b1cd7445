// Joint range-of-motion limits (../shared/reference/BIOMECH.md §6) and anatomical angles.
#pragma once

#include <optional>
#include <span>
#include <string_view>

#include "imhap/core/skeleton.h"

namespace imhap {

// A joint's sagittal range of motion in anatomical terms (degrees, flexion/dorsiflexion
// positive). The anatomical angle is `sign` times the joint's local pitch (rotation about +X).
struct RomLimit {
  Joint joint;
  double sign;               // anatomical angle = sign * local pitch
  double min_degrees;        // most extension (or plantarflexion), negative
  double max_degrees;        // most flexion (or dorsiflexion)
  std::string_view movement; // "flexion", "dorsiflexion", ...
  std::string_view source;
};

// Limits for every joint that has one, both sides listed separately.
std::span<const RomLimit> RomLimits();

// The limit of `joint`, nullopt for joints without one (humanoid_root).
std::optional<RomLimit> FindRomLimit(Joint joint);

// Pitch (rotation about X, radians, in (-pi, pi]) of a local rotation: the X angle of its
// X-Z-Y Euler decomposition R = Rx * Rz * Ry (exact for pure pitch rotations).
double PitchOf(const Quat& local_rotation);

// Anatomical angle of `joint` (degrees) for a local rotation; uses the limit's sign convention.
// The angle is taken, among its values 360 degrees apart, nearest the joint's range (so a
// shoulder flexed 190 degrees reads 190, not -170).
double AnatomicalAngleDegrees(Joint joint, const Quat& local_rotation);

}  // namespace imhap
