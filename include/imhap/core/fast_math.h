// Sine and cosine together, for the kinematic hot paths. Range reduction to [-pi/4, pi/4] by
// quarter turns (pi/2 split in three parts, Cody-Waite) and the minimax polynomials of the Cephes
// library; within 2e-16 of std::sin and std::cos for |x| < 1e4.
#pragma once

#include <cmath>

namespace imhap {

namespace detail {
// the polynomials on [-pi/4, pi/4]
inline void SinCosReduced(double r, double* sine, double* cosine) {
  const double r2 = r * r;
  *sine = r + r * r2 * (-1.66666666666666307295e-1 + r2 * (8.33333333332211858878e-3 + r2 * (-1.98412698295895385996e-4 +
          r2 * (2.75573136213857245213e-6 + r2 * (-2.50507477628578072866e-8 + r2 * 1.58962301576546568060e-10)))));
  *cosine = 1.0 - 0.5 * r2 + r2 * r2 * (4.16666666666665929218e-2 + r2 * (-1.38888888888730564116e-3 + r2 * (2.48015872888517045348e-5 +
            r2 * (-2.75573141792967388112e-7 + r2 * (2.08757008419747316778e-9 + r2 * -1.13585365213876817300e-11)))));
}
}  // namespace detail

inline void SinCos(double x, double* sine, double* cosine) {
  // joint half angles are mostly within a quarter turn: no reduction needed
  if (std::abs(x) <= 0.78539816339744830962) {
    detail::SinCosReduced(x, sine, cosine);
    return;
  }
  constexpr double kTwoOverPi = 0.63661977236758134308;
  constexpr double kPiOver2A = 1.57079632673412561417e+00;  // pi/2 = A + B + C
  constexpr double kPiOver2B = 6.07710050650619224932e-11;
  constexpr double kPiOver2C = 2.02226624879595063154e-21;
  const double quarter_turns = std::nearbyint(x * kTwoOverPi);
  const double r = ((x - quarter_turns * kPiOver2A) - quarter_turns * kPiOver2B) - quarter_turns * kPiOver2C;
  double s, c;
  detail::SinCosReduced(r, &s, &c);
  switch (static_cast<long>(quarter_turns) & 3) {
    case 0: *sine = s; *cosine = c; break;
    case 1: *sine = c; *cosine = -s; break;
    case 2: *sine = -s; *cosine = -c; break;
    default: *sine = -c; *cosine = s; break;
  }
}

// atan2(y, x) for the kinematic hot paths: the arctangent of Cephes (three argument ranges and a
// rational polynomial); within 4e-16 of std::atan2 (a test checks it), about a third of its cost.
inline double Atan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  if (ax == 0.0 && ay == 0.0) return std::atan2(y, x);  // the signed zeros as the standard says
  if (!(ax < 1e300 && ay < 1e300)) return std::atan2(y, x);
  constexpr double kMoreBits = 6.123233995736765886130e-17;  // pi/2 - its double
  double t = ay / ax;  // >= 0, +inf for x == 0
  double base = 0.0, extra = 0.0;
  if (t > 2.41421356237309504880) {  // tan(3 pi / 8)
    base = 1.57079632679489661923;
    extra = kMoreBits;
    t = -1.0 / t;
  } else if (t > 0.66) {
    base = 0.78539816339744830962;
    extra = 0.5 * kMoreBits;
    t = (t - 1.0) / (t + 1.0);
  }
  const double z = t * t;
  const double p = (((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z - 7.500855792314704667340e1) * z -
                    1.228866684490136173410e2) * z - 6.485021904942025371773e1;
  const double q = ((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z + 4.328810604912902668951e2) * z +
                    4.853903996359136964868e2) * z + 1.945506571482613964425e2;
  double angle = base + (t + t * (z * p / q) + extra);
  if (x < 0.0) angle = 3.14159265358979323846 - angle;
  return std::signbit(y) ? -angle : angle;
}

}  // namespace imhap
