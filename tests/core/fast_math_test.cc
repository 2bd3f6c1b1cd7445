#include "imhap/core/fast_math.h"

#include <gtest/gtest.h>

#include <cmath>

namespace imhap {
namespace {

TEST(SinCos, MatchesTheStandardLibrary) {
  double worst = 0.0;
  for (int i = -200000; i <= 200000; ++i) {
    const double x = i * 1.7e-4;  // about +-34 rad
    double s, c;
    SinCos(x, &s, &c);
    worst = std::max({worst, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
  }
  EXPECT_LT(worst, 1e-15);
  double s, c;
  SinCos(0.0, &s, &c);
  EXPECT_EQ(s, 0.0);
  EXPECT_EQ(c, 1.0);
}

TEST(Atan2, MatchesTheStandardLibrary) {
  double worst = 0.0;
  // every direction, at lengths from 1e-6 to 1e6, and the axes
  for (int i = 0; i < 200000; ++i) {
    const double a = -3.2 + 6.4 * i / 200000.0;
    for (double r : {1e-6, 0.37, 1.0, 2.5e3, 1e6}) {
      const double y = r * std::sin(a), x = r * std::cos(a);
      worst = std::max(worst, std::abs(Atan2(y, x) - std::atan2(y, x)));
    }
  }
  EXPECT_LT(worst, 4.5e-16);
  for (double x : {-2.0, -0.0, 0.0, 3.0}) {
    for (double y : {-1.0, -0.0, 0.0, 1.0}) EXPECT_EQ(Atan2(y, x), std::atan2(y, x)) << y << " " << x;
  }
  EXPECT_EQ(Atan2(1.0, 1.0), std::atan2(1.0, 1.0));
  EXPECT_TRUE(std::isnan(Atan2(std::nan(""), 1.0)));
}

}  // namespace
}  // namespace imhap
