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

}  // namespace
}  // namespace imhap
