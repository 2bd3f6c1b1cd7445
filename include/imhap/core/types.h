// Math types and unit conversions shared by every module.
//
// World frame: right-handed, Y up, a character starts facing +Z, +X is the character's left
// (H-Anim and glTF). Units are SI: metres, kilograms, seconds; angles are radians inside the
// library and degrees at the user interface.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <numbers>

namespace imhap {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

inline constexpr double kPi = std::numbers::pi;

constexpr double DegreesToRadians(double degrees) { return degrees * (kPi / 180.0); }
constexpr double RadiansToDegrees(double radians) { return radians * (180.0 / kPi); }

// rotation by `angle` radians about the lateral (+X) axis: positive turns +Y toward +Z, so a
// segment pointing up leans forward and a segment pointing down swings backward
inline Quat PitchRotation(double angle) { return Quat(Eigen::AngleAxisd(angle, Vec3::UnitX())); }

// rotation by `angle` radians about +Y (heading): positive turns +Z toward +X
inline Quat YawRotation(double angle) { return Quat(Eigen::AngleAxisd(angle, Vec3::UnitY())); }

}  // namespace imhap
