// Interpolation curves shared by every generator: timing (easing) functions, cubic Bezier
// curves with arc-length (constant-speed) timing, and circular arcs.
#pragma once

#include <array>
#include <string_view>

#include "imhap/core/types.h"

namespace imhap {

// Timing functions map normalised time t in [0, 1] to progress in [0, 1]; inputs outside
// [0, 1] are clamped.
enum class Easing { kLinear, kEaseIn, kEaseOut, kEaseInOut };

// ease-in: starts at rest and accelerates (t^2); ease-out: decelerates to rest (1 - (1-t)^2);
// ease-in-out: both (3t^2 - 2t^3)
double Ease(Easing easing, double t);

// Names as used in parameters and files, indexed by Easing.
inline constexpr std::string_view kEasingNames[] = {"linear", "ease-in", "ease-out", "ease-in-out"};
inline std::string_view EasingName(Easing easing) { return kEasingNames[static_cast<int>(easing)]; }

inline double Lerp(double a, double b, double t) { return a + (b - a) * t; }
inline Vec3 Lerp(const Vec3& a, const Vec3& b, double t) { return a + (b - a) * t; }

// A cubic Bezier curve with a precomputed arc-length table, so that it can be traversed at
// constant speed. Works on 3D points; 2D users set one coordinate to zero.
class CubicBezier {
 public:
  static constexpr int kTableSize = 64;  // arc-length samples

  CubicBezier(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3);

  // point at curve parameter u in [0, 1]
  Vec3 Evaluate(double u) const;
  // derivative d/du at u
  Vec3 Derivative(double u) const;
  // total arc length (m)
  double Length() const { return arc_length_.back(); }
  // curve parameter u at which the arc length from the start is `fraction` of the total, so
  // that Evaluate(ParameterAtFraction(s)) moves at constant speed as s goes uniformly 0 -> 1
  double ParameterAtFraction(double fraction) const;
  // point at arc-length fraction s in [0, 1]: constant-speed traversal
  Vec3 EvaluateAtFraction(double fraction) const { return Evaluate(ParameterAtFraction(fraction)); }

  const std::array<Vec3, 4>& control_points() const { return points_; }

 private:
  std::array<Vec3, 4> points_;
  std::array<double, kTableSize + 1> arc_length_{};  // cumulative length at u = i / kTableSize
};

// A circular arc: points center + R(axis, angle * s) * (start - center) for s in [0, 1]. The
// speed along it is constant in s.
class CircularArc {
 public:
  // `axis` is the unit rotation axis; `angle` the swept angle in radians (sign gives direction)
  CircularArc(const Vec3& center, const Vec3& start, const Vec3& axis, double angle);

  Vec3 Evaluate(double s) const;
  double Length() const { return radius_ * std::abs(angle_); }
  double radius() const { return radius_; }
  const Vec3& center() const { return center_; }

 private:
  Vec3 center_;
  Vec3 start_offset_;
  Vec3 axis_;
  double angle_;
  double radius_;
};

}  // namespace imhap
