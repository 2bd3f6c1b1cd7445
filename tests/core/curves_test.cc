#include "imhap/core/curves.h"

#include <gtest/gtest.h>

#include "fixture.h"

namespace imhap {
namespace {

TEST(Ease, EndpointsAndShapes) {
  for (Easing e : {Easing::kLinear, Easing::kEaseIn, Easing::kEaseOut, Easing::kEaseInOut}) {
    EXPECT_EQ(Ease(e, 0.0), 0.0) << EasingName(e);
    EXPECT_EQ(Ease(e, 1.0), 1.0) << EasingName(e);
    EXPECT_EQ(Ease(e, -1.0), 0.0);
    EXPECT_EQ(Ease(e, 2.0), 1.0);
    double previous = 0.0;
    for (int i = 1; i <= 100; ++i) {
      const double v = Ease(e, i / 100.0);
      EXPECT_GE(v, previous);
      previous = v;
    }
  }
  EXPECT_DOUBLE_EQ(Ease(Easing::kLinear, 0.3), 0.3);
  EXPECT_DOUBLE_EQ(Ease(Easing::kEaseIn, 0.5), 0.25);          // accelerates: slow start
  EXPECT_DOUBLE_EQ(Ease(Easing::kEaseOut, 0.5), 0.75);         // decelerates: slow end
  EXPECT_DOUBLE_EQ(Ease(Easing::kEaseInOut, 0.5), 0.5);
  EXPECT_LT(Ease(Easing::kEaseInOut, 0.1), 0.1);
  EXPECT_GT(Ease(Easing::kEaseInOut, 0.9), 0.9);
  // start and end slopes: ease-in starts at rest, ease-out ends at rest
  const double h = 1e-6;
  EXPECT_NEAR(Ease(Easing::kEaseIn, h) / h, 0.0, 1e-5);
  EXPECT_NEAR((1.0 - Ease(Easing::kEaseOut, 1.0 - h)) / h, 0.0, 1e-5);
  EXPECT_EQ(EasingName(Easing::kEaseInOut), "ease-in-out");
}

TEST(CubicBezier, EndpointsAndStraightLineLength) {
  const Vec3 a(0, 0, 0), d(3, 4, 0);
  const CubicBezier line(a, a + (d - a) / 3.0, a + 2.0 * (d - a) / 3.0, d);
  IMHAP_EXPECT_VEC_NEAR(line.Evaluate(0.0), a, 1e-15);
  IMHAP_EXPECT_VEC_NEAR(line.Evaluate(1.0), d, 1e-15);
  EXPECT_NEAR(line.Length(), 5.0, 1e-12);
}

TEST(CubicBezier, ArcLengthTimingHasConstantSpeed) {
  // a strongly non-uniform curve: control points bunched at one end
  const CubicBezier curve(Vec3(0, 0, 0), Vec3(0.01, 0.4, 0), Vec3(0.2, 0.5, 0), Vec3(1, 0, 0));
  // the length by a fine polyline
  double polyline = 0.0;
  for (int i = 1; i <= 100000; ++i) polyline += (curve.Evaluate(i / 1e5) - curve.Evaluate((i - 1) / 1e5)).norm();
  EXPECT_NEAR(curve.Length(), polyline, 1e-6);
  // equal steps in fraction give equal arc lengths (measured on a fine polyline of each step)
  const int steps = 50;
  for (int i = 0; i < steps; ++i) {
    const double u0 = curve.ParameterAtFraction(double(i) / steps), u1 = curve.ParameterAtFraction(double(i + 1) / steps);
    double length = 0.0;
    for (int k = 1; k <= 200; ++k) {
      length += (curve.Evaluate(u0 + (u1 - u0) * k / 200.0) - curve.Evaluate(u0 + (u1 - u0) * (k - 1) / 200.0)).norm();
    }
    EXPECT_NEAR(length, curve.Length() / steps, 1e-4 * curve.Length() / steps) << i;
  }
  EXPECT_NEAR(curve.ParameterAtFraction(0.0), 0.0, 1e-12);
  EXPECT_NEAR(curve.ParameterAtFraction(1.0), 1.0, 1e-12);
}

TEST(CubicBezier, DerivativeMatchesFiniteDifferences) {
  const CubicBezier curve(Vec3(0, 0, 0), Vec3(1, 2, 0), Vec3(2, -1, 1), Vec3(3, 0, 0));
  for (double u : {0.1, 0.5, 0.9}) {
    const double h = 1e-6;
    const Vec3 numeric = (curve.Evaluate(u + h) - curve.Evaluate(u - h)) / (2 * h);
    IMHAP_EXPECT_VEC_NEAR(curve.Derivative(u), numeric, 1e-7);
  }
}

TEST(CircularArc, KeepsItsRadiusAndSweepsItsAngle) {
  const CircularArc arc(Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3::UnitX(), kPi / 2);
  EXPECT_NEAR(arc.radius(), 1.0, 1e-15);
  EXPECT_NEAR(arc.Length(), kPi / 2, 1e-15);
  for (int i = 0; i <= 10; ++i) EXPECT_NEAR(arc.Evaluate(i / 10.0).norm(), 1.0, 1e-15);
  // rotation about +X by 90 deg takes +Y to +Z
  IMHAP_EXPECT_VEC_NEAR(arc.Evaluate(1.0), Vec3(0, 0, 1), 1e-15);
  // constant speed: equal chords
  const double chord = (arc.Evaluate(0.1) - arc.Evaluate(0.0)).norm();
  for (int i = 1; i < 10; ++i) EXPECT_NEAR((arc.Evaluate((i + 1) / 10.0) - arc.Evaluate(i / 10.0)).norm(), chord, 1e-14);
}

}  // namespace
}  // namespace imhap
