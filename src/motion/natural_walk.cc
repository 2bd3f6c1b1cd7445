// The natural walk (style=natural): human gait as parameterised keyframes over the gait cycle
// and parameterised interpolation between them, after the paper's philosophy, with the events
// of measured walking (Perry's phases; Winter 2009 for the values).
//
// Construction, per frame (all C2 in time):
//  * the gait cycle: thigh-to-vertical and knee curves through keyframes at the events (periodic
//    cubic splines, amplitudes and timings depending on speed through the Froude number), the
//    stance foot's pitch from the rockers (heel rocker to foot flat by 7 % of the canonical cycle,
//    heel rise from 32 %, toe off at the stance fraction), the swing ankle curve;
//  * feet planted exactly on their prints: rolling about the heel print, flat, rolling about the
//    ball with the toes flat;
//  * single support (steady steps): the stance hip built bottom-up from the planted foot, the
//    ankle and knee from the curves, so the pelvis follows the stance leg; double support and
//    gait initiation/termination: quintic bridges of the pelvis between those states (position,
//    velocity and acceleration matched), both legs solved by IK to their planted feet;
//  * the swing leg: forward kinematics of the curves from its hip, plus a quintic correction that
//    starts from the foot's toe-off state and lands the heel exactly on the next print at heel
//    strike (position, velocity, acceleration), raised where needed for toe clearance;
//  * secondary motion: pelvis rotation and list, lateral sway (its amplitude such that the
//    cart-table ZMP, about A (1 + h w^2 / g), sits over the stance foot), thorax counter-rotating,
//    head stabilised, arms counter-swinging with the elbows slightly flexed; all easing in over
//    the first step and out over the last.
#include "natural_walk.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "gait.h"
#include "imhap/core/format.h"
#include "imhap/core/leg_ik.h"
#include "imhap/core/rom.h"

namespace imhap::detail {
namespace {

constexpr double kG = 9.81;
constexpr double kComfortFroudeSpeed = 0.458;  // v / sqrt(g l): 1.36 m/s for l = 0.9 m (Bohannon 1997)
constexpr double kStepPerStature = 0.415;      // step length / stature at comfortable speed
constexpr double kCanonicalToeOff = 0.61;      // toe off in the keyframe tables' cycle (Winter)
constexpr double kFootFlat = 0.07, kHeelOff = 0.32;
constexpr double kShortStep = 0.8;             // first and last step, of the steady step
constexpr std::string_view kFeet[] = {"left", "right"};

double Rad(double deg) { return deg * kPi / 180.0; }
double S5(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}

// C2 periodic cubic spline through (x_i, y_i), x in [0, 1)
class PeriodicSpline {
 public:
  template <std::size_t N>
  void Set(const std::array<std::array<double, 2>, N>& keys) {
    n_ = int(N);
    for (int i = 0; i < n_; ++i) {
      x_[i] = keys[i][0];
      y_[i] = keys[i][1];
    }
    // second derivatives: h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (d_i - d_{i-1})
    double a[16][16] = {};
    double b[16] = {};
    for (int i = 0; i < n_; ++i) {
      const int p = (i + n_ - 1) % n_, q = (i + 1) % n_;
      const double hp = Gap(p), hi = Gap(i);
      a[i][p] += hp;
      a[i][i] += 2.0 * (hp + hi);
      a[i][q] += hi;
      b[i] = 6.0 * ((y_[q] - y_[i]) / hi - (y_[i] - y_[p]) / hp);
    }
    for (int c = 0; c < n_; ++c) {
      for (int r = c + 1; r < n_; ++r) {
        const double f = a[r][c] / a[c][c];
        for (int k = c; k < n_; ++k) a[r][k] -= f * a[c][k];
        b[r] -= f * b[c];
      }
    }
    for (int r = n_ - 1; r >= 0; --r) {
      double s = b[r];
      for (int k = r + 1; k < n_; ++k) s -= a[r][k] * m_[k];
      m_[r] = s / a[r][r];
    }
  }
  double operator()(double x) const {
    x -= std::floor(x);
    int i = n_ - 1;
    for (int k = 0; k + 1 < n_; ++k) {
      if (x >= x_[k] && x < x_[k + 1]) {
        i = k;
        break;
      }
    }
    if (x < x_[0]) x += 1.0;
    const int q = (i + 1) % n_;
    const double h = Gap(i);
    const double t = x - x_[i], s = h - t;
    return (m_[i] * s * s * s + m_[q] * t * t * t) / (6.0 * h) + (y_[i] / h - m_[i] * h / 6.0) * s +
           (y_[q] / h - m_[q] * h / 6.0) * t;
  }

 private:
  double Gap(int i) const { return i + 1 < n_ ? x_[i + 1] - x_[i] : x_[0] + 1.0 - x_[i]; }
  int n_ = 0;
  double x_[16] = {}, y_[16] = {}, m_[16] = {};
};

// quintic Hermite on [0, 1] from (p0, v0, a0) to (p1, v1, a1) (derivatives per unit u)
struct Quintic {
  double c[6] = {};
  static Quintic Of(double p0, double v0, double a0, double p1, double v1, double a1) {
    Quintic q;
    q.c[0] = p0;
    q.c[1] = v0;
    q.c[2] = 0.5 * a0;
    const double d = p1 - p0 - v0 - 0.5 * a0;
    const double e = v1 - v0 - a0;
    const double f = a1 - a0;
    q.c[3] = 10.0 * d - 4.0 * e + 0.5 * f;
    q.c[4] = -15.0 * d + 7.0 * e - f;
    q.c[5] = 6.0 * d - 3.0 * e + 0.5 * f;
    return q;
  }
  double operator()(double u) const {
    return c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * (c[4] + u * c[5]))));
  }
};

// a value and its first two time derivatives, from a function of time (central differences)
template <class F>
std::array<double, 3> Derivs(F f, double t, double h) {
  const double a = f(t - h), b = f(t), c = f(t + h);
  return {b, (c - a) / (2.0 * h), (c - 2.0 * b + a) / (h * h)};
}

// the gait cycle's curves for one speed
struct Cycle {
  PeriodicSpline thigh, knee, ankle;  // deg
  double stance = 0.6;                // toe off, fraction of the cycle
  double heel_strike_pitch = 0.0;     // deg, toes up at heel strike
  double toe_off_pitch = 0.0;         // deg, heel up at toe off
  double thigh_scale = 1.0;
  double q = 0.0;                     // speed: -1 slow (0.9 m/s adult), +1 fast (1.8 m/s)

  void Build(double scale) {
    thigh_scale = scale;
    const double m = 4.5;
    auto th = [&](double v) { return m + scale * (v - m); };
    thigh.Set(std::array<std::array<double, 2>, 13>{{{0.00, th(20.5)},
                                                      {0.12, th(18.6)},
                                                      {0.20, th(10.4)},
                                                      {0.30, th(0.0)},
                                                      {0.40, th(-9.9)},
                                                      {0.50, th(-16.6)},
                                                      {0.56, th(-14.8)},
                                                      {0.61, th(-8.5)},
                                                      {0.66, th(1.4)},
                                                      {0.72, th(14.0)},
                                                      {0.78, th(22.1)},
                                                      {0.86, th(25.7)},
                                                      {0.93, th(22.6)}}});
    knee.Set(std::array<std::array<double, 2>, 14>{{{0.00, 1.0},
                                                     {0.07, 8.5 + 1.5 * q},
                                                     {0.14, 14.0 + 2.5 * q},
                                                     {0.24, 10.2 + 1.0 * q},
                                                     {0.40, 5.8},
                                                     {0.50, 14.0},
                                                     {0.56, 27.5 + 1.0 * q},
                                                     {0.61, 41.0 + 1.0 * q},
                                                     {0.66, 54.6 + 5.0 * q},
                                                     {0.715, 59.9 + 8.0 * q},
                                                     {0.76, 55.6 + 7.0 * q},
                                                     {0.84, 35.3 + 2.0 * q},
                                                     {0.90, 14.1},
                                                     {0.96, 0.0}}});
    ankle.Set(std::array<std::array<double, 2>, 9>{{{0.00, 1.5},
                                                    {0.30, 6.0},
                                                    {0.61, -21.0 - 2.0 * q},
                                                    {0.645, -24.0 - 3.0 * q},
                                                    {0.70, -14.0 - 2.0 * q},
                                                    {0.76, -6.0 - 1.0 * q},
                                                    {0.84, -1.0},
                                                    {0.90, 0.9},
                                                    {0.96, 3.0}}});
    heel_strike_pitch = 21.0 + 2.0 * q;
    toe_off_pitch = 67.0 * (1.0 + 0.08 * q);
  }
  // canonical cycle position of phase phi (stance stretched to the canonical toe off)
  double Canonical(double phi) const {
    phi -= std::floor(phi);
    return phi <= stance ? phi * kCanonicalToeOff / stance
                         : kCanonicalToeOff + (phi - stance) * (1.0 - kCanonicalToeOff) / (1.0 - stance);
  }
  // stance foot pitch (rad, the codebase's sign: + heel up) at stance phase phi (0 = heel strike),
  // rocker: with the heel rocker; rise: with the heel rise to toe off; unbounded phi extends the
  // polynomials smoothly
  double StancePitch(double phi, bool rocker, bool rise) const {
    const double c = phi * kCanonicalToeOff / stance;
    if (rocker && c < kFootFlat) {
      const double u = c / kFootFlat;
      const double s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
      return -Rad(heel_strike_pitch) * (1.0 - s);
    }
    if (rise && c > kHeelOff) {
      const double u = (c - kHeelOff) / (kCanonicalToeOff - kHeelOff);
      return Rad(toe_off_pitch) * u * u * u * (2.0 - u);
    }
    return 0.0;
  }
};

struct Stance {
  int side = 0;
  double t0 = 0.0, t1 = 0.0;  // on the floor (t1: toe off, or infinity)
  double t_strike = 0.0;      // its heel strike (phase 0), also for the rise of an initial stance
  double print = 0.0;         // ankle z of the footprint
  bool rocker = false, rise = false;
  double t_toe_off = 0.0;     // the toe off the rise leads to
  double rise_time = 0.0;     // s, heel off to toe off (0: the steady one)
  double rise_scale = 1.0;    // of the steady toe-off pitch
  bool reach = false;         // the heel rises further where the hip moves beyond the leg's reach
  double strike_scale = 1.0;  // of the steady heel-strike pitch (short steps land flatter)
};

struct Swing {
  int side = 0;
  double t0 = 0.0, t1 = 0.0;
  int from = -1, to = -1;  // stance indices
  Quintic corr[3];         // z, y, pitch: the mismatch of positions, spread over the swing
  double ends[3][4] = {};  // and of velocities and accelerations (per unit u), at lift off and landing
  double window = 0.15;    // of the swing, where those fade
  double bump = 0.0;       // m, extra lift sin^4
  double toe_rel0 = 0.0;   // toes' pitch relative to the foot at lift off
  bool fk = true;          // by the curves (steady swings); else the correction is all of it
};

struct ChainPart {
  int stance = -1;
  double t0 = 0.0, t1 = 0.0;
};

struct Bridge {
  double t0 = 0.0, t1 = 0.0;
  Quintic z, y;
};

class Walker {
 public:
  Walker(const Skeleton& sk, const NaturalWalkPlan& plan)
      : sk_(sk), plan_(plan), rig_(sk), foot_(sk) {
    hip_offset_[0] = RestOffsetFromRoot(sk, Index(Joint::kLHip));
    hip_offset_[1] = RestOffsetFromRoot(sk, Index(Joint::kRHip));
    ModelPose rest;
    ForwardKinematics(sk, Pose::Rest(sk), &rest);
    ankle_x_[0] = rest.joint_positions[Index(Joint::kLTalocrural)].x();
    ankle_x_[1] = rest.joint_positions[Index(Joint::kRTalocrural)].x();
    rest_root_ = sk.root_rest_position;
    rest_com_ = CenterOfMass(sk, rest);
    T_ = 120.0 / plan.cadence;
  }

  Status Build();
  Expected<Clip> Frames(const GenerateOptions& options, std::vector<RecordedParameter> recorded);

 private:
  // foot of the stance at time t
  FootPose StanceFoot(const Stance& s, double t) const {
    double pitch = 0.0;
    if (s.rocker && t - s.t_strike < 0.2 * T_) pitch = s.strike_scale * cycle_.StancePitch((t - s.t_strike) / T_, true, false);
    if (s.rise && s.rise_time > 0.0) {
      const double u = 1.0 - (s.t_toe_off - t) / s.rise_time;
      if (u > 0.0) pitch = s.rise_scale * Rad(cycle_.toe_off_pitch) * u * u * u * (2.0 - u);
    } else if (s.rise && s.t_toe_off - t < 0.45 * T_) {
      pitch = cycle_.StancePitch(cycle_.stance - (s.t_toe_off - t) / T_, false, true);
    }
    if (s.reach) {
      // the least heel rise that lets the leg (knee at least ~7 deg) reach the hip, blended in
      // smoothly (a soft maximum)
      const Vec3 hip = Root(t) + Pelvis(t) * hip_offset_[s.side];
      const double limit = 0.998 * (rig_.thigh + rig_.shank);
      auto far = [&](double p) {
        const FootPose f = FootOnBall(foot_, s.print, p);
        const double out = (hip - Vec3(ankle_x_[s.side], f.ankle.y(), f.ankle.x())).norm() - limit;
        // and the ankle within 17 deg of dorsiflexion
        const TwoLinkSolution leg = SolveTwoLink(Vec2(hip.z(), hip.y()), f.ankle, rig_.thigh, rig_.shank, true);
        return std::max(out, 0.05 * (leg.lower_pitch - p - Rad(17.0)));
      };
      double lo = -1.0, hi = 1.4;
      for (int i = 0; i < 30; ++i) {
        const double mid = 0.5 * (lo + hi);
        (far(mid) > 0.0 ? lo : hi) = mid;
      }
      const double eps = Rad(2.0);
      const double r = (hi - std::max(0.0, pitch)) / eps;
      // (eased in from standing, where the straight leg reaches by itself: the walk starts from
      // the standing pose exactly)
      const double ease = S5(t / (0.3 * T_));
      if (r > -30.0) pitch = std::max(0.0, pitch) + ease * eps * (r > 30.0 ? r : std::log1p(std::exp(r)));
    }
    if (pitch < 0.0) return FootOnHeel(foot_, s.print, pitch);
    if (pitch > 0.0) return FootOnBall(foot_, s.print, pitch);
    return FootFlat(foot_, s.print);
  }
  // the stance hip joint centre (z, y) built up from the planted foot by the curves
  Vec2 ChainHip(const Stance& s, double t) const {
    const FootPose f = StanceFoot(s, t);
    const double c = cycle_.Canonical((t - s.t_strike) / T_);
    const double th = Rad(cycle_.thigh(c)), sh = th - Rad(cycle_.knee(c));
    const Vec2 knee = f.ankle - rig_.shank * Vec2(std::sin(sh), -std::cos(sh));
    return knee - rig_.thigh * Vec2(std::sin(th), -std::cos(th));
  }
  double Envelope(double t) const {
    if (t <= ramp_in_) return S5(t / ramp_in_);
    if (t >= ramp_out_) return 1.0 - S5((t - ramp_out_) / (end_ - ramp_out_));
    return 1.0;
  }
  // phase of the left foot's cycle (0 at its heel strike)
  double LeftPhase(double t) const { return (t - left_strike_) / T_; }
  Quat Pelvis(double t) const {
    const double w = Envelope(t), phi = LeftPhase(t);
    // the left hip forward at the left heel strike; the swing side dropping in single support
    const double yaw = -w * Rad(plan_.pelvic_rotation) * std::cos(2.0 * kPi * phi);
    const double roll = w * Rad(plan_.pelvic_list) * std::sin(2.0 * kPi * (phi + 0.05));
    return YawRotation(yaw) * Quat(Eigen::AngleAxisd(roll, Vec3::UnitZ()));
  }
  double Sway(double t) const {
    return Envelope(t) * plan_.lateral_sway * std::sin(2.0 * kPi * (LeftPhase(t) - 0.05));
  }
  // the root (z, y) of the bottom-up chain of stance s
  Vec2 ChainRoot(const Stance& s, double t) const {
    const Vec3 off = Pelvis(t) * hip_offset_[s.side];
    return ChainHip(s, t) - Vec2(off.z(), off.y());
  }
  Vec2 RootZY(double t) const {
    for (const ChainPart& c : chains_) {
      if (t >= c.t0 && t <= c.t1) return ChainRoot(stances_[c.stance], t);
    }
    for (const Bridge& b : bridges_) {
      if (t >= b.t0 && t <= b.t1) {
        const double u = (t - b.t0) / (b.t1 - b.t0);
        return Vec2(b.z(u), b.y(u));
      }
    }
    return Vec2(rest_root_.z(), rest_root_.y());
  }
  Vec3 Root(double t) const {
    const Vec2 zy = RootZY(t);
    Vec3 root(rest_root_.x() + Sway(t), zy.y(), zy.x());
    // only in the bridges from and to standing
    double fade = 1.0;
    if (!chains_.empty()) {
      const double a = chains_.front().t0, b = chains_.back().t1;
      if (t >= a && t <= b) return root;
      fade = t < a ? S5((a - t) / (0.15 * T_)) : S5((t - b) / (0.15 * T_));
    }
    fade *= S5(t / (0.15 * T_)) * S5((end_ - t) / (0.15 * T_));
    if (fade <= 0.0 || stances_.empty()) return root;
    // in the bridges the pelvis stays low enough for the planted legs to reach (a soft minimum
    // with the height each planted foot allows), faded out at both ends (standing)
    const Quat pelvis = Pelvis(t);
    const double limit = 0.999 * (rig_.thigh + rig_.shank), eps = 0.004;
    double lows[3] = {root.y(), 1e9, 1e9};
    int count = 1;
    for (const Stance& s : stances_) {
      if (!(t >= s.t0 && t <= s.t1)) continue;
      Stance plain = s;
      plain.reach = false;
      const FootPose f = StanceFoot(plain, t);
      const Vec3 off = pelvis * hip_offset_[s.side];
      const double dx = root.x() + off.x() - ankle_x_[s.side], dz = root.z() + off.z() - f.ankle.x();
      const double flat = dx * dx + dz * dz;
      if (flat < limit * limit && count < 3) lows[count++] = f.ankle.y() - off.y() + std::sqrt(limit * limit - flat);
    }
    const double m = std::min({lows[0], lows[1], lows[2]});
    double sum = 0.0;
    for (int i = 0; i < count; ++i) sum += std::exp(-(lows[i] - m) / eps);
    const double soft = m - eps * std::log(sum);
    root.y() -= fade * (root.y() - soft);
    return root;
  }
  Vec2 HipZY(int side, double t) const {
    const Vec3 h = Root(t) + Pelvis(t) * hip_offset_[side];
    return Vec2(h.z(), h.y());
  }
  // the swing foot by the curves from its hip (no correction)
  FootPose SwingFk(const Swing& w, double t) const {
    if (!w.fk) return FootPose();
    const double u = (t - w.t0) / (w.t1 - w.t0);
    const double c = kCanonicalToeOff + (1.0 - kCanonicalToeOff) * u;
    const double th = Rad(cycle_.thigh(c)), sh = th - Rad(cycle_.knee(c));
    const Vec2 hip = HipZY(w.side, t);
    FootPose f;
    f.ankle = hip + rig_.thigh * Vec2(std::sin(th), -std::cos(th)) + rig_.shank * Vec2(std::sin(sh), -std::cos(sh));
    // foot toes-up angle = ankle + shank angle; the codebase's pitch is its negative
    f.pitch = -(Rad(cycle_.ankle(c)) + sh);
    return f;
  }
  FootPose SwingFoot(const Swing& w, double t) const {
    FootPose f = SwingFk(w, t);
    const double u = std::clamp((t - w.t0) / (w.t1 - w.t0), 0.0, 1.0);
    const double lift = w.bump * 64.0 * u * u * u * (1.0 - u) * (1.0 - u) * (1.0 - u);
    double c[3];
    for (int k = 0; k < 3; ++k) {
      const double* e = w.ends[k];
      const double v = 1.0 - u;
      c[k] = w.corr[k](u) + (e[0] * u + 0.5 * e[1] * u * u) * (1.0 - S5(u / w.window)) +
             (-e[2] * v + 0.5 * e[3] * v * v) * (1.0 - S5(v / w.window));
    }
    f.ankle += Vec2(c[0], c[1] + lift);
    f.pitch += c[2];
    // the swinging ankle stays within a dorsiflexion the foot allows (a soft bound, smooth):
    // pitch >= shank lean - 14 deg, the lean from the sagittal two-link leg
    {
      const Vec2 hip = HipZY(w.side, t);
      const Vec2 d = f.ankle - hip;
      const double len = std::min(d.norm(), 0.9999 * (rig_.thigh + rig_.shank));
      const double cos_a = std::clamp((rig_.shank * rig_.shank + len * len - rig_.thigh * rig_.thigh) / (2.0 * rig_.shank * len), -1.0, 1.0);
      // the direction ankle -> hip, turned so that the knee lies forward (+z)
      const double up = std::atan2(-d.x(), -d.y());  // lean of the ankle-hip line (+: hip ahead)
      const double lean = up + std::acos(cos_a);     // the shank leans further forward by the knee's bend
      const double need = lean - Rad(14.0), width = Rad(2.5);
      const double x = (need - f.pitch) / width;
      f.pitch += width * (x > 30.0 ? x : std::log1p(std::exp(x)));
    }
    // the toes come back in line with the foot after toe off and lift (extend) in mid-swing
    const double bell = 64.0 * u * u * u * (1.0 - u) * (1.0 - u) * (1.0 - u);
    const double r = -f.pitch * (1.0 - S5(u / 0.5)) - Rad(60.0) * bell;  // the toes level after toe off, then lifting
    f.toe_pitch = f.pitch + r;
    f.contacts = 0;
    // nothing under the floor: the foot rises by what would go under (a soft maximum, sharp
    // toward the landing so that the landing pose is the planted one)
    const double low = std::min({ToeTipOf(foot_, f).y(), HeelOf(foot_, f).y(), BallOf(foot_, f).y()});
    const double eps = 0.002 * (1.0 - u) + 1e-6;
    const double x = -low / eps;
    f.ankle.y() += eps * (x > 30.0 ? x : std::log1p(std::exp(x)));
    return f;
  }
  FootPose FootAt(int side, double t, int* stance_index) const;

  const Skeleton& sk_;
  NaturalWalkPlan plan_;
  SagittalRig rig_;
  FootGeometry foot_;
  Cycle cycle_;
  Vec3 hip_offset_[2];
  double ankle_x_[2] = {0.0, 0.0};
  Vec3 rest_root_ = Vec3::Zero(), rest_com_ = Vec3::Zero();
  double T_ = 1.0;
  double ramp_in_ = 1.0, ramp_out_ = 2.0, end_ = 3.0, left_strike_ = 0.0;
  std::vector<double> strikes_;  // heel strike times, steps 1..n
  std::vector<double> prints_;   // ankle z of steps 0..n
  std::vector<Stance> stances_;
  std::vector<Swing> swings_;
  std::vector<ChainPart> chains_;
  std::vector<Bridge> bridges_;
  std::vector<std::pair<double, std::string>> events_;
 public:
  std::vector<std::string> notes;
};

FootPose Walker::FootAt(int side, double t, int* stance_index) const {
  *stance_index = -1;
  for (std::size_t i = 0; i < stances_.size(); ++i) {
    const Stance& s = stances_[i];
    if (s.side == side && t >= s.t0 - 1e-12 && t <= s.t1 + 1e-12) {
      *stance_index = int(i);
      return StanceFoot(s, t);
    }
  }
  for (const Swing& w : swings_) {
    if (w.side == side && t > w.t0 && t < w.t1) return SwingFoot(w, t);
  }
  return FootFlat(foot_, prints_.front());
}

Status Walker::Build() {
  const int n = plan_.steps;
  const double beta = plan_.stance;
  cycle_.stance = beta;
  cycle_.q = std::clamp((plan_.speed / std::sqrt(kG * rig_.hip_standing_height) - kComfortFroudeSpeed) / 0.15, -1.5, 1.5);
  const double S = plan_.steady_step;

  // the thigh's range so that the legs meet at heel strike: the trailing leg's chain at phase
  // 0.5 and the leading one's at 0 give the same hip one step apart
  {
    auto gap = [&](double scale) {
      cycle_.Build(scale);
      Stance s;
      s.rocker = s.rise = true;
      s.t_strike = 0.0;
      s.t_toe_off = beta * T_;
      const Vec2 trailing = ChainHip(s, 0.5 * T_), leading = ChainHip(s, 0.0);
      return trailing.x() - leading.x() - S;
    };
    double lo = 0.2, hi = 2.5;
    if (gap(lo) > 0.0 || gap(hi) < 0.0) {
      return MakeError(ErrorCode::kInfeasible, "walk: a steady step of " + FormatFixed(S, 3) +
                                                   " m is outside what the legs of this body walk (thigh range scale " +
                                                   FormatFixed(lo, 1) + " to " + FormatFixed(hi, 1) + ")");
    }
    for (int i = 0; i < 50; ++i) {
      const double mid = 0.5 * (lo + hi);
      (gap(mid) < 0.0 ? lo : hi) = mid;
    }
    cycle_.Build(0.5 * (lo + hi));
  }

  // footprints: the first and the last step short, the others steady, steps * step_length in all
  const double z0 = rig_.ankle_rest.x();
  prints_.assign(1, z0);
  std::vector<double> lengths(n, S);
  if (n >= 3) {
    lengths.front() = lengths.back() = kShortStep * S;
  } else {
    lengths.assign(n, plan_.step_length);
  }
  for (int k = 0; k < n; ++k) prints_.push_back(prints_.back() + lengths[k]);

  // timeline: a weight shift, the lead foot's swing, then a heel strike every half cycle
  const int lead = plan_.lead, trail = 1 - lead;
  auto foot_of = [&](int k) { return k % 2 == 1 ? lead : trail; };
  const double shift = 0.5 * T_;
  for (int k = 1; k <= n; ++k) strikes_.push_back(shift + (1.0 - beta) * T_ + (k - 1) * 0.5 * T_);
  const double strike_n = strikes_.back();
  const double close = strike_n + 0.5 * T_;
  end_ = close + 0.4 * T_;
  ramp_in_ = n >= 2 ? strikes_[1] : strikes_[0];
  ramp_out_ = n >= 3 ? strikes_[n - 2] : ramp_in_;
  if (ramp_out_ >= end_) ramp_out_ = 0.5 * (ramp_in_ + end_);
  left_strike_ = lead == 0 ? strikes_[0] : strikes_[0] + 0.5 * T_;
  const double ds = (beta - 0.5) * T_;  // double support after each heel strike

  // stances and swings
  // the lead foot's heel rises in the weight shift, to half a steady push-off
  Stance lead0{lead, 0.0, shift, 0.0, z0, false, true, shift, 0.35 * T_, 0.5, false};
  Stance trail0{trail, 0.0, strikes_[0] + ds, 0.0, z0, false, true, strikes_[0] + ds, 0.5 * T_, 1.0, true};
  trail0.t_strike = trail0.t_toe_off - beta * T_;
  stances_.push_back(lead0);
  stances_.push_back(trail0);
  int last_of[2] = {0, 1};
  last_of[trail] = 1;
  last_of[lead] = 0;
  events_.push_back({0.0, "stand"});
  events_.push_back({shift, "lift"});
  events_.push_back({trail0.t1, "TO"});
  for (int k = 1; k <= n; ++k) {
    const int side = foot_of(k);
    Stance s;
    s.side = side;
    s.t_strike = strikes_[k - 1];
    s.t0 = s.t_strike;
    s.print = prints_[k];
    s.rocker = true;
    if (n >= 3 && (k == 1 || k == n)) s.strike_scale = 0.6;  // the short first and last steps
    const bool swings_again = k <= n - 1;  // steps k + 2 or the closing step
    s.rise = swings_again;
    s.t_toe_off = s.t_strike + beta * T_;
    s.t1 = swings_again ? s.t_toe_off : std::numeric_limits<double>::infinity();
    if (k == n - 1) {
      // before the closing step the heel rises to half a push-off, as in the weight shift
      s.rise_time = 0.35 * T_;
      s.rise_scale = 0.5;
    }
    Swing w;
    w.side = side;
    w.from = last_of[side];
    w.fk = k >= 2;
    w.t0 = stances_[w.from].t1;
    w.t1 = s.t0;
    stances_.push_back(s);
    w.to = int(stances_.size()) - 1;
    swings_.push_back(w);
    last_of[side] = w.to;
    events_.push_back({s.t0, "HS"});
    if (swings_again) {
      events_.push_back({s.t_toe_off - (kCanonicalToeOff - kHeelOff) * beta / kCanonicalToeOff * T_, "HO"});
      events_.push_back({s.t_toe_off, "TO"});
    }
  }
  {
    // the closing step: the other foot beside the last print, flat
    const int side = n >= 2 ? foot_of(n - 1) : trail;
    Stance s;
    s.side = side;
    s.t0 = s.t_strike = close;
    s.t1 = std::numeric_limits<double>::infinity();
    s.print = prints_[n];
    Swing w;
    w.side = side;
    w.from = last_of[side];
    w.fk = false;
    w.t0 = stances_[w.from].t1;
    w.t1 = close;
    stances_.push_back(s);
    w.to = int(stances_.size()) - 1;
    swings_.push_back(w);
    events_.push_back({close, "close"});
    events_.push_back({end_, "stand"});
  }
  if (n >= 2) {
    const double heel_off_initial = trail0.t1 - (kCanonicalToeOff - kHeelOff) * beta / kCanonicalToeOff * T_;
    if (heel_off_initial > shift) events_.push_back({heel_off_initial, "HO"});
  }
  std::sort(events_.begin(), events_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });

  // the pelvis: the stance chain in steady single support (stances of steps 2 .. n - 2), bridges
  // between (double support), from standing and to standing
  for (int k = 1; k <= n - 1; ++k) {
    const int si = 1 + k;  // stance index of step k (0, 1 initial)
    chains_.push_back({si, strikes_[k - 1] + ds, strikes_[k]});
  }
  const double h = 1e-4 * T_;
  auto root_state = [&](int chain, double t) {
    const Stance& s = stances_[chains_[chain].stance];
    const auto z = Derivs([&](double x) { return ChainRoot(s, x).x(); }, t, h);
    const auto y = Derivs([&](double x) { return ChainRoot(s, x).y(); }, t, h);
    return std::array<std::array<double, 3>, 2>{z, y};
  };
  const std::array<std::array<double, 3>, 2> rest{{{rest_root_.z(), 0.0, 0.0}, {rest_root_.y(), 0.0, 0.0}}};
  std::array<std::array<double, 3>, 2> last_end{{{prints_[n] - z0 + rest_root_.z(), 0.0, 0.0}, {rest_root_.y(), 0.0, 0.0}}};
  auto bridge = [&](double t0, const std::array<std::array<double, 3>, 2>& a, double t1,
                    const std::array<std::array<double, 3>, 2>& b) {
    const double d = t1 - t0;
    Bridge br;
    br.t0 = t0;
    br.t1 = t1;
    br.z = Quintic::Of(a[0][0], a[0][1] * d, a[0][2] * d * d, b[0][0], b[0][1] * d, b[0][2] * d * d);
    br.y = Quintic::Of(a[1][0], a[1][1] * d, a[1][2] * d * d, b[1][0], b[1][1] * d, b[1][2] * d * d);
    bridges_.push_back(br);
  };
  if (chains_.empty()) {
    bridge(0.0, rest, end_, last_end);
  } else {
    bridge(0.0, rest, chains_.front().t0, root_state(0, chains_.front().t0));
    for (std::size_t c = 0; c + 1 < chains_.size(); ++c) {
      bridge(chains_[c].t1, root_state(int(c), chains_[c].t1), chains_[c + 1].t0, root_state(int(c + 1), chains_[c + 1].t0));
    }
    // coming to rest: the pelvis decelerates within the distance left (a quintic that does not
    // overshoot needs distance >= 0.4 x speed x duration), then stands
    const double t1 = chains_.back().t1;
    const auto a = root_state(int(chains_.size()) - 1, t1);
    const double left = last_end[0][0] - a[0][0];
    double stop = end_;
    if (a[0][1] > 1e-6 && left > 0.0) stop = std::min(end_, t1 + std::max(0.3 * T_, left / (0.42 * a[0][1])));
    // held 2 cm low until the closing foot has landed (a straight leg would have to reach it),
    // then rising to standing
    auto low = last_end;
    low[1][0] -= 0.02 * rig_.hip_standing_height / 0.9;
    stop = std::min(stop, close);
    bridge(t1, a, stop, low);
    if (stop < close) bridge(stop, low, close, low);
    bridge(close, low, end_, last_end);
  }

  // swings: corrections from the lift-off state to the landing state, then toe clearance
  for (Swing& w : swings_) {
    const Stance& from = stances_[w.from];
    const Stance& to = stances_[w.to];
    const double d = w.t1 - w.t0;
    auto fk = [&](double t, int k) {
      const FootPose f = SwingFk(w, t);
      return k == 0 ? f.ankle.x() : k == 1 ? f.ankle.y() : f.pitch;
    };
    auto planted = [&](const Stance& s, double t, int k) {
      const FootPose f = StanceFoot(s, t);
      return k == 0 ? f.ankle.x() : k == 1 ? f.ankle.y() : f.pitch;
    };
    for (int k = 0; k < 3; ++k) {
      const auto a = Derivs([&](double t) { return planted(from, t, k) - fk(t, k); }, w.t0, h);
      const auto b = Derivs([&](double t) { return planted(to, t, k) - fk(t, k); }, w.t1, h);
      if (w.fk) {
        w.corr[k] = Quintic::Of(a[0], 0.0, 0.0, b[0], 0.0, 0.0);
        w.ends[k][0] = a[1] * d;
        w.ends[k][1] = a[2] * d * d;
        w.ends[k][2] = b[1] * d;
        w.ends[k][3] = b[2] * d * d;
      } else {
        w.corr[k] = Quintic::Of(a[0], a[1] * d, a[2] * d * d, b[0], b[1] * d, b[2] * d * d);
      }
    }
    w.toe_rel0 = -StanceFoot(from, w.t0).pitch;
    // clearance: the lowest point of the foot in mid-swing at least step_height above the floor
    for (int iteration = 0; iteration < 4; ++iteration) {
      double worst = 1e9, at = 0.5;
      for (int i = 1; i < 40; ++i) {
        const double u = i / 40.0;
        const FootPose f = SwingFoot(w, w.t0 + u * d);
        const double low = std::min({ToeTipOf(foot_, f).y(), HeelOf(foot_, f).y(), BallOf(foot_, f).y()});
        const double need = (u > 0.45 && u < 0.75) ? plan_.step_height : 0.0;
        if (!(u > 0.2 && u < 0.8) && w.fk) continue;
        if (low - need < worst) {
          worst = low - need;
          at = u;
        }
      }
      if (worst >= -1e-5) break;
      w.bump += -worst / std::max(0.3, 64.0 * std::pow(at * (1.0 - at), 3));
    }
  }
  return Status::Ok();
}

Expected<Clip> Walker::Frames(const GenerateOptions& options, std::vector<RecordedParameter> recorded) {
  const double fps = options.fps;
  const int total = FrameIntervals(end_, fps);
  if (options.max_frames > 0 && total + 1 > options.max_frames) {
    return MakeError(ErrorCode::kLimit, "walk: " + std::to_string(total + 1) + " frames are over the budget of " +
                                            std::to_string(options.max_frames));
  }
  Clip clip;
  clip.fps = fps;
  clip.skeleton = sk_;
  clip.frames.reserve(total + 1);
  MotionRecord record;
  record.motion = "walk";
  record.dynamic = true;  // a walk is dynamically balanced: imhap check holds its ZMP to the support
  record.parameters = std::move(recorded);
  record.phases = {"start", "LR", "MSt", "TSt", "stop"};
  record.first_frame = 0;
  record.last_frame = total;
  record.end_position = Vec3(0.0, 0.0, prints_.back() - prints_.front());
  record.next_lead = std::string(kFeet[plan_.steps % 2 == 1 ? 1 - plan_.lead : plan_.lead]);
  record.notes.push_back("natural gait: " + FormatFixed(plan_.speed, 2) + " m/s, cadence " + FormatFixed(plan_.cadence, 1) +
                         " steps/min, steady step " + FormatFixed(plan_.steady_step, 3) + " m, stance " +
                         FormatFixed(100.0 * plan_.stance, 1) + " % of the cycle");
  record.notes.insert(record.notes.end(), notes.begin(), notes.end());
  const double reach = rig_.thigh + rig_.shank;
  std::string failure, rom_note;
  const double yaw_scale = 0.6;  // thorax counter-rotation against the pelvis (world yaw share)
  for (int i = 0; i <= total; ++i) {
    const double t = std::min(end_, i / fps);
    ClipFrame& frame = clip.frames.emplace_back();
    frame.time = i / fps;
    const Quat pelvis = Pelvis(t);
    Vec3 root = Root(t);
    FootPose feet[2];
    int stance_of[2];
    for (int side = 0; side < 2; ++side) feet[side] = FootAt(side, t, &stance_of[side]);
    Vec3 ankles[2];
    double drop = 0.0, swing_drop = 0.0;
    for (int side = 0; side < 2; ++side) {
      ankles[side] = Vec3(ankle_x_[side], feet[side].ankle.y(), feet[side].ankle.x());
      const Vec3 d = root + pelvis * hip_offset_[side] - ankles[side];
      const double flat = d.x() * d.x() + d.z() * d.z();
      if (flat >= reach * reach) continue;
      const double need = d.y() - std::sqrt(reach * reach - flat) + 1e-9;
      // a swinging leg about to land is reached too (else it snaps straight at the strike)
      (stance_of[side] < 0 ? swing_drop : drop) = std::max(stance_of[side] < 0 ? swing_drop : drop, need);
    }
    if (drop > 0.02 && failure.empty()) {
      failure = "walk: the pelvis would have to drop " + FormatFixed(1000.0 * drop, 1) + " mm at " + FormatFixed(t, 3) +
                " s for the legs to reach their planted feet";
    }
    root.y() -= std::max(drop, std::min(swing_drop, 0.01));
    Pose& pose = frame.pose;
    pose = Pose();
    pose.root_translation = root;
    pose.rotations[Index(Joint::kHumanoidRoot)] = pelvis;
    for (int side = 0; side < 2; ++side) {
      const Side leg_side = side == 0 ? Side::kLeft : Side::kRight;
      const Vec3 hip_world = root + pelvis * hip_offset_[side];
      const LegIkResult leg = SolveLegIk(sk_, leg_side, pelvis, hip_world, ankles[side], PitchRotation(feet[side].pitch));
      const int hj = Index(HipJoint(leg_side));
      pose.rotations[hj] = leg.hip;
      pose.rotations[hj + 1] = leg.knee;
      pose.rotations[hj + 2] = leg.ankle;
      pose.rotations[hj + 3] = PitchRotation(feet[side].toe_pitch - feet[side].pitch);
      frame.contacts |= SiteContacts(side, feet[side]);
    }
    // trunk: the thorax turns against the pelvis, upright; the head faces ahead
    const double w = Envelope(t), phi = LeftPhase(t);
    const double pelvis_yaw = -w * Rad(plan_.pelvic_rotation) * std::cos(2.0 * kPi * phi);
    const Quat thorax = YawRotation(-yaw_scale * pelvis_yaw);
    pose.rotations[Index(Joint::kVl5)] = pelvis.conjugate() * thorax;
    pose.rotations[Index(Joint::kSkullbase)] = YawRotation(0.8 * yaw_scale * pelvis_yaw);
    // arms: each swings against its own side's leg, forward most just after the other heel
    // strikes; the elbow flexes more as the arm comes forward
    for (int side = 0; side < 2; ++side) {
      const double arm_phase = side == 0 ? phi - 0.5 : phi;
      const double swing = w * Rad(plan_.arm_swing) * std::cos(2.0 * kPi * (arm_phase - 0.03));
      const double flexion = Rad(2.0) * w + swing;
      const double elbow = w * (Rad(14.0) + 0.5 * std::max(0.0, swing) + 0.15 * swing) + (1.0 - w) * Rad(0.0);
      const int a = Index(side == 0 ? Joint::kLShoulder : Joint::kRShoulder);
      pose.rotations[a] = PitchRotation(-flexion);
      pose.rotations[a + 1] = PitchRotation(-std::max(0.0, elbow));
    }
    ForwardKinematics(sk_, pose, &frame.model);
    frame.com = CenterOfMass(sk_, frame.model);
    // phase: the state of the foot that struck last
    int phase = 0;
    const auto last = std::upper_bound(strikes_.begin(), strikes_.end(), t + 1e-12);
    if (last != strikes_.begin()) {
      const double since = (t - *(last - 1)) / T_;
      phase = t > strikes_.back() + 0.5 * T_ ? 4 : since < plan_.stance - 0.5 ? 1 : since < 0.31 * plan_.stance / kCanonicalToeOff ? 2 : 3;
    }
    frame.phase = phase;
    if (failure.empty()) {
      // none expected (the swinging ankle is bounded, short steps land flatter); reported, not refused
      if (auto v = RomViolationOf(pose); v && rom_note.empty()) rom_note = "frame " + std::to_string(i) + " needs " + *v;
    }
  }
  if (!failure.empty()) return MakeError(ErrorCode::kInfeasible, failure);
  if (!rom_note.empty()) record.notes.push_back("range of motion exceeded: " + rom_note);
  for (const auto& [time, name] : events_) {
    clip.keyframes.push_back({std::min(total, int(std::lround(time * fps))), name, 0});
  }
  clip.motions.push_back(std::move(record));
  return clip;
}

}  // namespace

Expected<NaturalWalkPlan> PlanNaturalWalk(const Skeleton& skeleton, const NaturalWalkInput& in) {
  const SagittalRig rig(skeleton);
  const double leg = rig.hip_standing_height;
  const double stature = skeleton.stature;
  const double comfort = kComfortFroudeSpeed * std::sqrt(kG * leg);
  const double k = kStepPerStature * stature / std::sqrt(comfort);  // step = k sqrt(speed)
  NaturalWalkPlan p;
  p.steps = in.steps;
  p.lead = in.lead;
  const int n = in.steps;
  // the steady step of a walk whose mean step is `mean` (the first and last are short)
  const double steady_per_mean = n >= 3 ? double(n) / (n - 2.0 * (1.0 - kShortStep)) : 1.0;
  const bool has_speed = !std::isnan(in.speed), has_cadence = !std::isnan(in.cadence), has_step = !std::isnan(in.step_length);
  if (has_speed && has_cadence && has_step) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "walk: speed, cadence and step_length were all given; give speed, or cadence and step_length "
                     "(speed = cadence x step length), or speed with one of them");
  }
  double v = 0.0, steady = 0.0;
  if (has_speed) {
    v = in.speed;
    steady = has_cadence ? 60.0 * v / in.cadence : has_step ? in.step_length * steady_per_mean : k * std::sqrt(v);
  } else if (has_step && has_cadence) {
    steady = in.step_length * steady_per_mean;
    v = steady * in.cadence / 60.0;
  } else if (has_step) {
    // speed grows with the square of the step (step = k sqrt(speed)), but people taking short
    // steps keep most of their cadence: at least 0.85 of the comfortable one
    steady = in.step_length * steady_per_mean;
    const double comfortable_cadence = 60.0 * std::sqrt(comfort) / k;
    v = std::max((steady / k) * (steady / k), steady * 0.85 * comfortable_cadence / 60.0);
  } else if (has_cadence) {
    steady = k * k * in.cadence / 60.0;
    v = steady * in.cadence / 60.0;
  } else {
    v = comfort;
    steady = k * std::sqrt(v);
  }
  p.speed = v;
  p.steady_step = steady;
  p.step_length = steady / steady_per_mean;
  p.cadence = 60.0 * v / steady;
  const double froude_speed = v / std::sqrt(kG * leg);
  if (froude_speed > 0.8 || froude_speed < 0.1) {
    return MakeError(ErrorCode::kOutOfRange,
                     "walk: speed " + FormatFixed(v, 2) + " m/s is outside what this body walks (legs of " + FormatFixed(leg, 2) +
                         " m walk between " + FormatFixed(0.1 * std::sqrt(kG * leg), 2) + " and " +
                         FormatFixed(0.8 * std::sqrt(kG * leg), 2) + " m/s: beyond, people run)");
  }
  if (steady > 0.62 * stature || steady < 0.1 * stature) {
    return MakeError(ErrorCode::kOutOfRange,
                     "walk: a steady step of " + FormatFixed(steady, 3) + " m is outside what a body of stature " +
                         FormatFixed(stature, 2) + " m walks naturally ([" + FormatFixed(0.1 * stature, 2) + ", " +
                         FormatFixed(0.62 * stature, 2) + "] m; step_length " + FormatFixed(p.step_length, 3) + " m)");
  }
  if (p.cadence < 50.0 || p.cadence > 180.0) {
    return MakeError(ErrorCode::kOutOfRange, "walk: cadence " + FormatFixed(p.cadence, 1) +
                                                 " steps/min (from the speed and step length given) is outside [50, 180]");
  }
  p.stance = std::clamp(0.60 - 0.13 * (froude_speed - kComfortFroudeSpeed), 0.56, 0.66);
  const double q = std::clamp((froude_speed - kComfortFroudeSpeed) / 0.15, -1.5, 1.5);
  p.step_height = std::isnan(in.step_height) ? 0.016 * leg / 0.9 : in.step_height;
  p.arm_swing = std::isnan(in.arm_swing) ? std::max(6.0, 15.0 * (1.0 + 0.25 * q)) : in.arm_swing;
  p.pelvic_rotation = std::isnan(in.pelvic_rotation) ? std::max(2.0, 4.5 * (1.0 + 0.2 * q)) : in.pelvic_rotation;
  p.pelvic_list = std::isnan(in.pelvic_list) ? 3.5 : in.pelvic_list;
  if (std::isnan(in.lateral_sway)) {
    // the sway that puts the cart-table ZMP, A (1 + h w^2 / g), over the stance foot
    ModelPose rest;
    ForwardKinematics(skeleton, Pose::Rest(skeleton), &rest);
    const double foot_x = std::abs(rest.joint_positions[Index(Joint::kLTalocrural)].x() -
                                   rest.joint_positions[Index(Joint::kRTalocrural)].x()) / 2.0;
    const double h = CenterOfMass(skeleton, rest).y();
    const double w = 2.0 * kPi * p.cadence / 120.0;
    p.lateral_sway = std::clamp(foot_x / (1.0 + h * w * w / kG), 0.01, 0.025);
  } else {
    p.lateral_sway = in.lateral_sway;
  }
  return p;
}

Expected<Clip> GenerateNaturalWalk(const Skeleton& skeleton, const NaturalWalkPlan& plan,
                                   std::vector<RecordedParameter> recorded, const GenerateOptions& options) {
  Walker walker(skeleton, plan);
  if (Status s = walker.Build(); !s) return s.error();
  return walker.Frames(options, std::move(recorded));
}

}  // namespace imhap::detail
