// Gait analysis from positions, as a gait laboratory does it from markers: a zero-lag 6 Hz
// Butterworth low-pass (Winter's), events, sagittal angles and curves over the normalised cycle.
// Used by the normative-data test (Winter 2009, Table A.1) and the walk's tests.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace imhap::gaitlab {

constexpr double kPi = 3.14159265358979323846;
inline double Deg(double r) { return r * 180.0 / kPi; }

struct P2 {
  double x = 0.0, y = 0.0;  // x forward, y up
};

// second-order low-pass Butterworth (bilinear, prewarped), run forward and backward (zero lag),
// with odd reflection of 9 samples at both ends (as scipy's filtfilt pads)
inline std::vector<double> FiltFilt(const std::vector<double>& x, double cutoff, double fs) {
  const double w = std::tan(kPi * cutoff / fs);
  const double k = 1.0 + std::sqrt(2.0) * w + w * w;
  const double b0 = w * w / k, b1 = 2.0 * b0, b2 = b0;
  const double a1 = 2.0 * (w * w - 1.0) / k, a2 = (1.0 - std::sqrt(2.0) * w + w * w) / k;
  const int n = int(x.size());
  const int pad = std::min(9, n - 1);
  std::vector<double> ext;
  for (int i = pad; i >= 1; --i) ext.push_back(2.0 * x[0] - x[i]);
  ext.insert(ext.end(), x.begin(), x.end());
  for (int i = n - 2; i >= n - 1 - pad; --i) ext.push_back(2.0 * x[n - 1] - x[i]);
  auto run = [&](std::vector<double>& v) {
    // steady-state initial conditions for a step of the first value
    const double x0 = v[0];
    double y1 = x0, y2 = x0, x1 = x0, x2 = x0;
    for (double& s : v) {
      const double y = b0 * s + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
      x2 = x1;
      x1 = s;
      y2 = y1;
      y1 = y;
      s = y;
    }
  };
  run(ext);
  std::reverse(ext.begin(), ext.end());
  run(ext);
  std::reverse(ext.begin(), ext.end());
  return std::vector<double>(ext.begin() + pad, ext.begin() + pad + n);
}

// the sagittal markers of one leg at one instant
struct LegMarkers {
  P2 hip, knee, ankle, heel, ball;
};

// thigh to the vertical (deg, + flexed: knee ahead of the hip)
inline double ThighAngle(const LegMarkers& m) {
  return Deg(std::atan2(m.knee.x - m.hip.x, m.hip.y - m.knee.y));
}
// shank to the vertical (deg, + with the ankle ahead of the knee)
inline double ShankAngle(const LegMarkers& m) {
  return Deg(std::atan2(m.ankle.x - m.knee.x, m.knee.y - m.ankle.y));
}
// knee flexion (deg): the hip-knee line against the knee-ankle line
inline double KneeAngle(const LegMarkers& m) { return ThighAngle(m) - ShankAngle(m); }
// foot line heel -> ball (deg, + toes up)
inline double FootAngle(const LegMarkers& m) {
  return Deg(std::atan2(m.ball.y - m.heel.y, m.ball.x - m.heel.x));
}
// ankle (deg, dorsiflexion +): the foot line against the shank, 0 with the shank vertical and
// the foot line horizontal (subtract the standing value to reference it to standing)
inline double AnkleAngle(const LegMarkers& m) { return FootAngle(m) - ShankAngle(m); }

// a trial: markers per sample, at `fs` Hz
struct Trial {
  double fs = 0.0;
  std::vector<LegMarkers> frames;
};

// each marker coordinate low-passed (zero lag)
inline Trial Filtered(const Trial& t, double cutoff = 6.0) {
  Trial out = t;
  auto pass = [&](auto get) {
    std::vector<double> v;
    for (const LegMarkers& m : t.frames) v.push_back(get(const_cast<LegMarkers&>(m)));
    v = FiltFilt(v, cutoff, t.fs);
    for (std::size_t i = 0; i < v.size(); ++i) get(out.frames[i]) = v[i];
  };
  pass([](LegMarkers& m) -> double& { return m.hip.x; });
  pass([](LegMarkers& m) -> double& { return m.hip.y; });
  pass([](LegMarkers& m) -> double& { return m.knee.x; });
  pass([](LegMarkers& m) -> double& { return m.knee.y; });
  pass([](LegMarkers& m) -> double& { return m.ankle.x; });
  pass([](LegMarkers& m) -> double& { return m.ankle.y; });
  pass([](LegMarkers& m) -> double& { return m.heel.x; });
  pass([](LegMarkers& m) -> double& { return m.heel.y; });
  pass([](LegMarkers& m) -> double& { return m.ball.x; });
  pass([](LegMarkers& m) -> double& { return m.ball.y; });
  return out;
}

// Winter's Table A.1 (cm, 70 Hz): hip = greater trochanter, knee, ankle = lateral malleolus,
// heel, ball = fifth metatarsal head; `toe` gets the toe marker's forward coordinate
inline bool LoadWinter(const std::string& path, Trial* trial, std::vector<double>* toe_x) {
  std::ifstream in(path);
  if (!in) return false;
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  trial->fs = 70.0;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    double v[18];
    int n = 0;
    while (n < 18 && (s >> v[n])) ++n;
    if (n < 18) continue;
    auto p = [&](int marker) { return P2{v[2 + 2 * marker] / 100.0, v[3 + 2 * marker] / 100.0}; };
    trial->frames.push_back({p(1), p(2), p(4), p(5), p(6)});
    toe_x->push_back(v[17 - 1] / 100.0);
  }
  return !trial->frames.empty();
}

// the sample index (fractional) where a forward coordinate's velocity first crosses `threshold`
// (m/s) going down (falling = true: a marker that stops) or up, searching [from, to)
inline double VelocityCrossing(const std::vector<double>& x, double fs, int from, int to, double threshold, bool falling) {
  for (int i = std::max(from, 1); i + 1 < to && i + 1 < int(x.size()); ++i) {
    const double v0 = 0.5 * (x[i + 1] - x[i - 1]) * fs;
    const double v1 = i + 2 < int(x.size()) ? 0.5 * (x[i + 2] - x[i]) * fs : v0;
    if ((falling && v0 >= threshold && v1 < threshold) || (!falling && v0 <= threshold && v1 > threshold)) {
      return i + (threshold - v0) / (v1 - v0);
    }
  }
  return -1.0;
}

// a quantity over the cycle, 101 values at 0, 1, ..., 100 %
using Curve = std::array<double, 101>;

// samples f(i) (one per frame) over [hs1, hs2] (fractional sample indices), linearly interpolated
template <class F>
Curve OverCycle(double hs1, double hs2, int count, F f) {
  Curve c{};
  for (int p = 0; p <= 100; ++p) {
    const double s = std::clamp(hs1 + (hs2 - hs1) * p / 100.0, 0.0, double(count - 1));
    const int i = std::min(int(s), count - 2);
    const double u = s - i;
    c[p] = (1.0 - u) * f(i) + u * f(i + 1);
  }
  return c;
}

struct Curves {
  Curve thigh, knee, ankle, foot;
  double toe_off = 0.0;  // % of the cycle
};

inline Curves CurvesOf(const Trial& t, double hs1, double hs2, double to, double ankle_reference) {
  const int n = int(t.frames.size());
  Curves c;
  c.thigh = OverCycle(hs1, hs2, n, [&](int i) { return ThighAngle(t.frames[i]); });
  c.knee = OverCycle(hs1, hs2, n, [&](int i) { return KneeAngle(t.frames[i]); });
  c.ankle = OverCycle(hs1, hs2, n, [&](int i) { return AnkleAngle(t.frames[i]) - ankle_reference; });
  c.foot = OverCycle(hs1, hs2, n, [&](int i) { return FootAngle(t.frames[i]); });
  c.toe_off = 100.0 * (to - hs1) / (hs2 - hs1);
  return c;
}

// RMS difference of two curves over the cycle (the 101 samples, 0 and 100 % weighted half)
inline double Rms(const Curve& a, const Curve& b, double offset_b = 0.0) {
  double s = 0.0;
  for (int p = 0; p <= 100; ++p) {
    const double d = a[p] - b[p] - offset_b;
    s += (p == 0 || p == 100 ? 0.5 : 1.0) * d * d;
  }
  return std::sqrt(s / 100.0);
}

inline int ArgMax(const Curve& c, int from, int to) {
  int best = from;
  for (int p = from; p <= to; ++p) if (c[p] > c[best]) best = p;
  return best;
}
inline int ArgMin(const Curve& c, int from, int to) {
  int best = from;
  for (int p = from; p <= to; ++p) if (c[p] < c[best]) best = p;
  return best;
}

}  // namespace imhap::gaitlab
