#include "imhap/core/curves.h"

#include <algorithm>
#include <cmath>

namespace imhap {

double Ease(Easing easing, double t) {
  t = std::clamp(t, 0.0, 1.0);
  switch (easing) {
    case Easing::kLinear:
      return t;
    case Easing::kEaseIn:
      return t * t;
    case Easing::kEaseOut:
      return 1.0 - (1.0 - t) * (1.0 - t);
    case Easing::kEaseInOut:
      return t * t * (3.0 - 2.0 * t);
  }
  return t;
}

CubicBezier::CubicBezier(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3)
    : points_{p0, p1, p2, p3} {
  // cumulative arc length at kTableSize + 1 parameter values
  arc_length_[0] = 0.0;
  for (int i = 1; i <= kTableSize; ++i) {
    // integrate |B'(u)| over the interval with 3-point Gauss-Legendre
    const double a = double(i - 1) / kTableSize, b = double(i) / kTableSize;
    const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
    const double x = std::sqrt(0.6);
    const double segment = half * (5.0 / 9.0 * Derivative(mid - half * x).norm() +
                                   8.0 / 9.0 * Derivative(mid).norm() +
                                   5.0 / 9.0 * Derivative(mid + half * x).norm());
    arc_length_[i] = arc_length_[i - 1] + segment;
  }
}

Vec3 CubicBezier::Evaluate(double u) const {
  const double v = 1.0 - u;
  return v * v * v * points_[0] + 3.0 * v * v * u * points_[1] + 3.0 * v * u * u * points_[2] +
         u * u * u * points_[3];
}

Vec3 CubicBezier::Derivative(double u) const {
  const double v = 1.0 - u;
  return 3.0 * v * v * (points_[1] - points_[0]) + 6.0 * v * u * (points_[2] - points_[1]) +
         3.0 * u * u * (points_[3] - points_[2]);
}

double CubicBezier::ParameterAtFraction(double fraction) const {
  const double total = arc_length_.back();
  if (total <= 0.0) return std::clamp(fraction, 0.0, 1.0);
  const double target = std::clamp(fraction, 0.0, 1.0) * total;
  // table interval, then Newton steps on the exact arc length inside it
  const auto it = std::upper_bound(arc_length_.begin(), arc_length_.end(), target);
  const int i = std::clamp(int(it - arc_length_.begin()) - 1, 0, kTableSize - 1);
  const double a = double(i) / kTableSize;
  const double span = arc_length_[i + 1] - arc_length_[i];
  double u = a + (span > 0.0 ? (target - arc_length_[i]) / span : 0.0) / kTableSize;
  for (int iteration = 0; iteration < 3; ++iteration) {
    // arc length from the table point a to u by 3-point Gauss-Legendre
    const double mid = 0.5 * (a + u), half = 0.5 * (u - a);
    const double x = std::sqrt(0.6);
    const double length = arc_length_[i] + half * (5.0 / 9.0 * Derivative(mid - half * x).norm() +
                                                   8.0 / 9.0 * Derivative(mid).norm() +
                                                   5.0 / 9.0 * Derivative(mid + half * x).norm());
    if (std::abs(length - target) <= 1e-13 * total) break;
    const double speed = Derivative(u).norm();
    if (speed < 1e-12) break;
    u = std::clamp(u - (length - target) / speed, 0.0, 1.0);
  }
  return u;
}

CircularArc::CircularArc(const Vec3& center, const Vec3& start, const Vec3& axis, double angle)
    : center_(center), start_offset_(start - center), axis_(axis.normalized()), angle_(angle),
      // distance from the axis: the part of start - center along the axis does not turn
      radius_((start_offset_ - start_offset_.dot(axis_) * axis_).norm()) {}

Vec3 CircularArc::Evaluate(double s) const {
  return center_ + Eigen::AngleAxisd(angle_ * s, axis_) * start_offset_;
}

}  // namespace imhap
