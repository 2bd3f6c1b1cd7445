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

}  // namespace imhap
