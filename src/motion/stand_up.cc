#include "imhap/motion/stand_up.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "imhap/core/format.h"
#include "sagittal_rig.h"

namespace imhap {
namespace {

using detail::SagittalRig;
using detail::SymmetricPose;
using detail::kHipFlexionLimit;
using detail::kLumbarFlexionLimit;
using detail::kPelvisShare;


constexpr ParamSpec kSpecs[] = {
    {"chair_height", ParamKind::kNumber, "m", 0.45, 0.15, 1.2, "height of the seat surface above the floor"},
    {"sitting_depth", ParamKind::kNumber, "m", 0.12, 0.02, 0.5,
     "how far the hip joint centres sit behind the seat's front edge"},
    {"shank_angle", ParamKind::kNumber, "deg", 5.0, -15.0, 20.0,
     "tilt of the shins from vertical when seated; positive puts the ankles behind the knees"},
    {"pelvis_advance", ParamKind::kNumber, "m", 0.05, 0.0, 0.3,
     "how far the pelvis slides forward on the seat from K1 to K2"},
    {"k2_com_target", ParamKind::kNumber, "", 0.0, 0.0, 1.0,
     "where along the foot the CoM projection is at K2: 0 heel (the paper), 1 toe tip"},
    {"k3_com_target", ParamKind::kNumber, "", 0.73, 0.0, 1.0,
     "where along the foot the CoM projection is at K3: 0.73 is the ball of the foot (the paper's toe)"},
    {"arm_raise", ParamKind::kNumber, "deg", 90.0, 0.0, 120.0,
     "how far the arms reach forward at K2 and K3, from hanging (0) through horizontal (90); they leave the thighs after K1"},
    {"duration", ParamKind::kNumber, "s", 2.0, 0.3, 30.0, "time from K1 to K4"},
    {"easing", ParamKind::kChoice, "", 0.0, 0.0, 3.0, "timing within each phase (the paper: linear)",
     kEasingNames},
};

// phase boundaries as fractions of the duration: K1->K2, K2->K3, K3->K4
constexpr std::array<double, 4> kKeyTimes = {0.0, 0.3, 0.6, 1.0};
// steepest thigh slope, from horizontal, that still counts as sitting
constexpr double kMaxThighSlope = DegreesToRadians(45.0);
constexpr double kDorsiflexionLimit = 19.9;
// trunk lean beyond which K2 slides the pelvis further instead of leaning more
constexpr double kComfortableLean = DegreesToRadians(60.0);

struct Solution {
  std::array<SymmetricPose, 4> keys;
  double edge_z = 0.0;
  double k2_target_z = 0.0, k3_target_z = 0.0;
  std::vector<std::string> notes;
};

void SetLean(SymmetricPose* s, double lean) {
  s->pelvis_tilt = kPelvisShare * lean;
  s->lumbar = (1.0 - kPelvisShare) * lean;
}

// largest trunk lean the hip and lumbar limits allow with the thighs as they are at `s`
double MaxLean(const SagittalRig& rig, const SymmetricPose& s) {
  const TwoLinkSolution leg = SolveTwoLink(s.hip, s.ankle, rig.thigh, rig.shank, true);
  const double hip_from_thigh = RadiansToDegrees(-leg.upper_pitch);  // hip flexion with no tilt
  const double by_hip = (kHipFlexionLimit - hip_from_thigh) / kPelvisShare;
  const double by_lumbar = kLumbarFlexionLimit / (1.0 - kPelvisShare);
  return DegreesToRadians(std::clamp(std::min(by_hip, by_lumbar), 0.0, 89.0));
}

// arms raised forward to `elevation` (rad from hanging, in the world), elbows straight
void RaiseArms(SymmetricPose* s, double elevation) {
  s->shoulder = -elevation - s->trunk();
  s->elbow = 0.0;
}

// seated, the pelvis rolls on its sitting bones: as it tilts, the hips drop so that the sitting
// bones stay on the seat (they hang ischial_height below the hip joints in the pelvis' frame)
void SitOn(const SagittalRig& rig, double seat, SymmetricPose* s) {
  s->hip.y() = seat + rig.ischial_height * std::cos(s->pelvis_tilt);
}

// CoM forward coordinate with the trunk leaning `lean` and the arms raised; `seat` >= 0 keeps
// the sitting bones on a seat at that height
double ComZ(const SagittalRig& rig, SymmetricPose s, double lean, double arm_raise, double seat = -1.0) {
  SetLean(&s, lean);
  if (seat >= 0.0) SitOn(rig, seat, &s);
  RaiseArms(&s, arm_raise);
  return detail::ComOf(rig, s).z();
}

Error Infeasible(std::string message) { return MakeError(ErrorCode::kInfeasible, "stand-up: " + std::move(message)); }

Expected<Solution> Solve(const SagittalRig& rig, const StandUpParams& p) {
  Solution out;
  const double arm_raise = DegreesToRadians(p.arm_raise);
  auto com_z = [&](const SymmetricPose& s, double lean) { return ComZ(rig, s, lean, arm_raise); };
  auto seated_com_z = [&](const SymmetricPose& s, double lean) { return ComZ(rig, s, lean, arm_raise, p.chair_height); };
  const Vec2 ankle(0.0, rig.ankle_rest.y());
  const double foot = rig.toe_z - rig.heel_z;
  out.k2_target_z = rig.heel_z + p.k2_com_target * foot;
  out.k3_target_z = rig.heel_z + p.k3_com_target * foot;

  // K1: seated
  const double shank_angle = DegreesToRadians(p.shank_angle);
  const Vec2 knee = ankle + rig.shank * Vec2(std::sin(shank_angle), std::cos(shank_angle));
  const double hip_y = p.chair_height + rig.ischial_height;
  const double rise = knee.y() - hip_y;
  if (std::abs(rise) > rig.thigh * std::sin(kMaxThighSlope)) {
    const double lo = knee.y() - rig.thigh * std::sin(kMaxThighSlope) - rig.ischial_height;
    const double hi = knee.y() + rig.thigh * std::sin(kMaxThighSlope) - rig.ischial_height;
    return Infeasible("chair_height = " + FormatNumber(p.chair_height) + " m is too " +
                      (rise < 0 ? "high" : "low") + " for this body: the seated thighs would slope " +
                      FormatFixed(RadiansToDegrees(std::asin(std::min(1.0, std::abs(rise) / rig.thigh))), 0) +
                      " deg (at most 45); with shank_angle " + FormatNumber(p.shank_angle) +
                      " deg chair_height must be within [" + FormatFixed(lo, 3) + ", " + FormatFixed(hi, 3) + "] m");
  }
  const Vec2 hip1(knee.x() - std::sqrt(rig.thigh * rig.thigh - rise * rise), hip_y);
  out.edge_z = hip1.x() + p.sitting_depth;
  const double max_depth = knee.x() - 0.15 * rig.thigh - hip1.x();
  if (p.sitting_depth > max_depth) {
    return Infeasible("sitting_depth = " + FormatNumber(p.sitting_depth) +
                      " m puts the seat's front edge under the knees (the thighs must reach past it); "
                      "for this body and chair sitting_depth must be within [0.02, " + FormatFixed(max_depth, 3) + "] m");
  }
  if (p.pelvis_advance > p.sitting_depth - 0.01 + 1e-12) {
    return Infeasible("pelvis_advance = " + FormatNumber(p.pelvis_advance) +
                      " m would slide the pelvis off the seat (sitting_depth " + FormatNumber(p.sitting_depth) +
                      " m); pelvis_advance must be within [0, " + FormatFixed(std::max(0.0, p.sitting_depth - 0.01), 3) + "] m");
  }
  SymmetricPose& k1 = out.keys[0];
  k1.hip = hip1;
  k1.ankle = ankle;
  detail::RestHandsOnThighs(rig, &k1);

  // K2: pelvis slides forward, trunk flexes until the CoM is over the K2 target
  SymmetricPose k2 = k1;
  k2.hip = hip1 + Vec2(p.pelvis_advance, 0.0);
  const double lean_max2 = MaxLean(rig, k2);
  const double upright = seated_com_z(k2, 0.0);
  if (upright > out.k2_target_z) {
    return Infeasible("k2_com_target = " + FormatNumber(p.k2_com_target) +
                      ": the centre of mass is already " + FormatFixed(upright - out.k2_target_z, 3) +
                      " m ahead of it with the trunk upright; raise k2_com_target or lower pelvis_advance");
  }
  // the trunk leans up to a comfortable limit; where that is not enough the pelvis slides further
  const std::string target2 =
      p.k2_com_target == 0.0 ? "the heels" : "k2_com_target " + FormatNumber(p.k2_com_target) + " along the foot";
  const double lean_cap2 = std::min(lean_max2, kComfortableLean);
  double lean2 = lean_cap2;
  if (seated_com_z(k2, lean_cap2) >= out.k2_target_z) {
    lean2 = detail::SolveIncreasing([&](double x) { return seated_com_z(k2, x); }, 0.0, lean_cap2, out.k2_target_z);
  } else {
    auto slid = [&](double a) {
      SymmetricPose k = k2;
      k.hip = hip1 + Vec2(a, 0.0);
      return k;
    };
    // slide at most to the seat's edge and until the ankles reach their dorsiflexion limit
    auto dorsiflexion = [&](double a) {
      // the hips as they sit with the pelvis tilted for the comfortable lean
      const Vec2 hip(hip1.x() + a, p.chair_height + rig.ischial_height * std::cos(kPelvisShare * lean_cap2));
      return RadiansToDegrees(SolveTwoLink(hip, ankle, rig.thigh, rig.shank, true).lower_pitch);
    };
    double slide_max = p.sitting_depth - 0.01;
    if (dorsiflexion(slide_max) > kDorsiflexionLimit) {
      slide_max = detail::SolveIncreasing(dorsiflexion, p.pelvis_advance, slide_max, kDorsiflexionLimit);
    }
    if (seated_com_z(slid(slide_max), lean_cap2) >= out.k2_target_z) {
      const double advance = detail::SolveIncreasing([&](double a) { return seated_com_z(slid(a), lean_cap2); },
                                                     p.pelvis_advance, slide_max, out.k2_target_z);
      k2 = slid(advance);
      out.notes.push_back("K2: the trunk leans forward " + FormatFixed(RadiansToDegrees(lean_cap2), 0) +
                          " deg and the pelvis slides " + FormatFixed(advance, 3) + " m along the seat (" +
                          FormatFixed(advance - p.pelvis_advance, 3) + " m more than pelvis_advance) to bring the " +
                          "centre of mass over " + target2);
    } else {
      // last resort: at the seat's edge, lean up to the joints' limits (the pelvis cannot leave
      // the seat before the CoM is over the feet: that would be a fall backwards)
      k2 = slid(slide_max);
      const double lean_max = MaxLean(rig, k2);
      const double leaning = seated_com_z(k2, lean_max);
      if (leaning < out.k2_target_z) {
        return Infeasible("the centre of mass cannot reach the K2 target (k2_com_target = " + FormatNumber(p.k2_com_target) +
                          ") while seated: with the pelvis slid " + FormatFixed(slide_max, 3) + " m and the trunk leaning " +
                          FormatFixed(RadiansToDegrees(lean_max), 1) + " deg (the most the hip and lumbar limits allow, at most 89) it stays " +
                          FormatFixed(out.k2_target_z - leaning, 3) + " m behind, so standing up needs momentum");
      }
      lean2 = detail::SolveIncreasing([&](double x) { return seated_com_z(k2, x); }, lean_cap2, lean_max, out.k2_target_z);
      out.notes.push_back("K2: the pelvis slides " + FormatFixed(slide_max, 3) + " m along the seat and the trunk leans " +
                          "forward " + FormatFixed(RadiansToDegrees(lean2), 1) + " deg to bring the centre of mass over " +
                          target2);
    }
  }
  SetLean(&k2, lean2);
  SitOn(rig, p.chair_height, &k2);
  RaiseArms(&k2, arm_raise);
  out.keys[1] = k2;

  // K3: the pelvis moves forward and up, the thighs turning up about the knees (the shins keep
  // their K2 tilt, so the ankles do not dorsiflex further), until the CoM is over the K3 target
  const Vec2 hip4(ankle.x(), rig.hip_standing_height);
  constexpr double kMaxTravel = 0.95;
  const TwoLinkSolution legs2 = SolveTwoLink(k2.hip, k2.ankle, rig.thigh, rig.shank, true);
  auto at_travel = [&](double s) {
    SymmetricPose k = k2;
    k.hip = detail::HipFromLegAngles(rig, ankle, (1.0 - s) * legs2.upper_pitch, legs2.lower_pitch);
    return k;
  };
  if (out.k3_target_z <= out.k2_target_z) {
    return Infeasible("k3_com_target = " + FormatNumber(p.k3_com_target) + " must lie ahead of k2_com_target = " +
                      FormatNumber(p.k2_com_target) + ": the CoM moves forward from K2 to K3");
  }
  SymmetricPose k3;
  if (com_z(at_travel(kMaxTravel), lean2) >= out.k3_target_z) {
    const double s = detail::SolveIncreasing(
        [&](double x) { return com_z(at_travel(x), lean2); }, 0.0, kMaxTravel, out.k3_target_z);
    k3 = at_travel(s);
    SetLean(&k3, lean2);
  } else {
    k3 = at_travel(kMaxTravel);
    const double lean_max3 = MaxLean(rig, k3);
    const double leaning3 = com_z(k3, lean_max3);
    if (leaning3 < out.k3_target_z) {
      // the ball-to-toe fraction this body can reach, for the message
      const double reachable = (leaning3 - rig.heel_z) / foot;
      return Infeasible("the centre of mass cannot reach the K3 target (k3_com_target = " + FormatNumber(p.k3_com_target) +
                        "): even with the pelvis nearly up and the trunk leaning " +
                        FormatFixed(RadiansToDegrees(lean_max3), 1) + " deg it stays " +
                        FormatFixed(out.k3_target_z - leaning3, 3) + " m behind; k3_com_target must be within (" +
                        FormatFixed(p.k2_com_target, 2) + ", " + FormatFixed(std::max(0.0, reachable - 0.005), 2) + "] for this body");
    }
    const double lean3 = detail::SolveIncreasing([&](double x) { return com_z(k3, x); }, lean2, lean_max3, out.k3_target_z);
    SetLean(&k3, lean3);
    out.notes.push_back("K3: the trunk leans further forward, to " + FormatFixed(RadiansToDegrees(lean3), 1) +
                        " deg, to bring the centre of mass over k3_com_target " + FormatNumber(p.k3_com_target) +
                        " along the foot as the pelvis rises");
  }
  RaiseArms(&k3, arm_raise);
  out.keys[2] = k3;

  // K4: standing, arms down
  SymmetricPose k4;
  k4.hip = hip4;
  k4.ankle = ankle;
  out.keys[3] = k4;

  // every keyframe must respect the joints' ranges of motion
  const char* names[] = {"K1", "K2", "K3", "K4"};
  for (int k = 0; k < 4; ++k) {
    Pose pose;
    detail::BuildPose(rig, out.keys[k], &pose);
    if (auto violation = detail::RomViolationOf(pose)) {
      return Infeasible(std::string(names[k]) + " needs " + *violation +
                        "; change shank_angle, chair_height or pelvis_advance");
    }
  }
  return out;
}

// the chair heights that work with the other parameters unchanged, for messages
std::string ChairRange(const SagittalRig& rig, StandUpParams p) {
  double lo = -1.0, hi = -1.0;
  for (int cm = 15; cm <= 120; ++cm) {
    p.chair_height = cm / 100.0;
    if (Solve(rig, p)) {
      if (lo < 0) lo = p.chair_height;
      hi = p.chair_height;
    }
  }
  if (lo < 0) return "no chair_height in [0.15, 1.2] m works for this body with the other parameters as given";
  return "with the other parameters as given, chair_height within [" + FormatFixed(lo, 2) + ", " + FormatFixed(hi, 2) +
         "] m works for this body";
}

}  // namespace

std::span<const ParamSpec> StandUpParams::Specs() { return kSpecs; }

std::string AdaptStandUpDefaults(std::span<double> values, std::span<const bool> given) {
  // pelvis_advance left at its default slides at most to 0.01 m short of the seat's edge
  constexpr std::size_t kDepth = 1, kAdvance = 3;
  if (values.size() <= kAdvance || given.size() <= kAdvance || given[kAdvance]) return {};
  const double most = std::max(0.0, values[kDepth] - 0.01);
  if (!(values[kAdvance] > most)) return {};
  const std::string note = "pelvis_advance is " + FormatNumber(most) + " m, not its default " +
                           FormatNumber(values[kAdvance]) + " m, which would slide the pelvis off the seat with " +
                           "sitting_depth " + FormatNumber(values[kDepth]) + " m";
  values[kAdvance] = most;
  return note;
}

StandUpParams StandUpParams::FromValues(std::span<const double> v) {
  StandUpParams p;
  p.chair_height = v[0];
  p.sitting_depth = v[1];
  p.shank_angle = v[2];
  p.pelvis_advance = v[3];
  p.k2_com_target = v[4];
  p.k3_com_target = v[5];
  p.arm_raise = v[6];
  p.duration = v[7];
  p.easing = static_cast<Easing>(int(v[8]));
  return p;
}

std::vector<double> StandUpParams::ToValues() const {
  return {chair_height, sitting_depth, shank_angle, pelvis_advance, k2_com_target,
          k3_com_target, arm_raise, duration, double(int(easing))};
}

namespace {

// stand-up, or its frames in reverse order (sit-down) without a second pass over the frames
Expected<Clip> Generate(const Skeleton& skeleton, const StandUpParams& params, const GenerateOptions& options,
                        bool reverse) {
  // static ranges first, so that a typed API call gets the command line's messages
  const std::vector<double> values = params.ToValues();
  if (Status ranges = CheckRanges("stand-up", kSpecs, values); !ranges) return ranges.error();
  if (Status limbs = detail::CheckSymmetricLimbs(skeleton, "stand-up"); !limbs) return limbs.error();
  const SagittalRig rig(skeleton);
  auto solved = Solve(rig, params);
  if (!solved) {
    Error e = solved.error();
    if (e.message.find("the centre of mass cannot reach") != std::string::npos && options.suggest_ranges) {
      e.message += "; " + ChairRange(rig, params);
    }
    return e;
  }
  const Solution& solution = *solved;

  Clip clip;
  clip.fps = options.fps;
  clip.skeleton = skeleton;
  const int n = FrameIntervals(params.duration, options.fps);
  if (n < 3) {
    return MakeError(ErrorCode::kOutOfRange, "stand-up: duration = " + FormatNumber(params.duration) + " s at " +
                                                 FormatNumber(options.fps) + " fps gives " + std::to_string(n) +
                                                 " frame intervals; its three phases need at least 3 (duration >= " +
                                                 FormatNumber(3.0 / options.fps) + " s)");
  }
  std::array<int, 4> key_frames{};
  for (int k = 0; k < 4; ++k) key_frames[k] = int(std::lround(kKeyTimes[k] * n));
  if (Status budget = CheckFrameBudget(reverse ? "sit-down" : "stand-up", n + 1, options, "a shorter duration"); !budget) {
    return budget.error();
  }
  clip.frames.reserve(n + 1);

  MotionRecord record;
  record.motion = "stand-up";
  record.parameters = RecordParameters(kSpecs, values);
  record.phases = {"K1-K2", "K2-K3", "K3-K4"};
  record.first_frame = 0;
  record.last_frame = n;
  record.quasi_static = true;
  record.notes = solution.notes;
  const double foot_x = 0.0;  // both feet are symmetric about x = 0
  record.com_targets.push_back({"K2", key_frames[1], Vec3(foot_x, 0.0, solution.k2_target_z),
                                "k2_com_target " + FormatNumber(params.k2_com_target) + " along the foot"});
  record.com_targets.push_back({"K3", key_frames[2], Vec3(foot_x, 0.0, solution.k3_target_z),
                                "k3_com_target " + FormatNumber(params.k3_com_target) + " along the foot"});
  clip.motions.push_back(record);
  for (int k = 0; k < 4; ++k) clip.keyframes.push_back({key_frames[k], "K" + std::to_string(k + 1), 0});
  Chair chair;
  chair.seat_front = Vec3(0.0, params.chair_height, solution.edge_z);
  chair.depth = std::max(0.40, params.sitting_depth + 0.15);
  chair.width = 0.45;
  clip.chairs.push_back(chair);

  // leg angles of each keyframe, interpolated off the seat
  std::array<TwoLinkSolution, 4> legs;
  for (int k = 0; k < 4; ++k) {
    legs[k] = SolveTwoLink(solution.keys[k].hip, solution.keys[k].ankle, rig.thigh, rig.shank, true);
  }
  const std::uint32_t feet = detail::FeetFlatContacts();
  const std::uint32_t seated = feet | ContactBit(Site::kLIschialTuberosity) | ContactBit(Site::kRIschialTuberosity);
  for (int step = 0; step <= n; ++step) {
    const int i = reverse ? n - step : step;
    int phase = 0;
    while (phase < 2 && i >= key_frames[phase + 1]) ++phase;
    const SymmetricPose& a = solution.keys[phase];
    const SymmetricPose& b = solution.keys[phase + 1];
    const double t = Ease(params.easing, double(i - key_frames[phase]) / (key_frames[phase + 1] - key_frames[phase]));
    SymmetricPose s = a;
    if (phase == 0) {
      // on the seat: the hips slide along it
      s.hip = a.hip + t * (b.hip - a.hip);
      s.pelvis_tilt = Lerp(a.pelvis_tilt, b.pelvis_tilt, t);
      SitOn(rig, params.chair_height, &s);
    } else {
      // off the seat: leg angles interpolate, so knee flexion and dorsiflexion stay between
      // their keyframe values
      const TwoLinkSolution& la = legs[phase];
      const TwoLinkSolution& lb = legs[phase + 1];
      s.legs_given = true;
      s.thigh_pitch = Lerp(la.upper_pitch, lb.upper_pitch, t);
      s.shank_pitch = Lerp(la.lower_pitch, lb.lower_pitch, t);
      s.hip = detail::HipFromLegAngles(rig, a.ankle, s.thigh_pitch, s.shank_pitch);
    }
    s.pelvis_tilt = Lerp(a.pelvis_tilt, b.pelvis_tilt, t);
    s.lumbar = Lerp(a.lumbar, b.lumbar, t);
    if (phase == 1) {
      RaiseArms(&s, DegreesToRadians(params.arm_raise));  // arms held forward, K2 to K3
    } else {
      s.shoulder = Lerp(a.shoulder, b.shoulder, t);  // off the thighs, K1 to K2; down, K3 to K4
      s.elbow = Lerp(a.elbow, b.elbow, t);
    }
    // the sitting bones stay on the seat from K1 to K2, while the hips slide along it
    const bool on_seat = i <= key_frames[1];
    detail::AppendFrame(&clip, rig, s, step / options.fps, on_seat ? seated : feet, 0, i == n ? 2 : phase);
  }
  if (reverse) {
    // the labels follow their frames (see ReverseClip)
    for (Keyframe& k : clip.keyframes) k.frame = n - k.frame;
    std::reverse(clip.keyframes.begin(), clip.keyframes.end());
    MotionRecord& m = clip.motions.front();
    m.motion = "sit-down";
    for (ComTarget& t : m.com_targets) t.frame = n - t.frame;
    std::reverse(m.com_targets.begin(), m.com_targets.end());
  }
  return clip;
}

}  // namespace

Expected<Clip> GenerateStandUp(const Skeleton& skeleton, const StandUpParams& params,
                               const GenerateOptions& options) {
  return Generate(skeleton, params, options, false);
}

Expected<Clip> GenerateSitDown(const Skeleton& skeleton, const StandUpParams& params,
                               const GenerateOptions& options) {
  auto down = Generate(skeleton, params, options, true);
  if (!down) {
    Error e = down.error();
    if (e.message.rfind("stand-up:", 0) == 0) e.message = "sit-down:" + e.message.substr(9);
    return e;
  }
  return down;
}

}  // namespace imhap
