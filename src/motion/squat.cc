#include "imhap/motion/squat.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <utility>

#include "imhap/core/format.h"
#include "sagittal_rig.h"

namespace imhap {
namespace {

using detail::SagittalRig;
using detail::SymmetricPose;
using detail::kHipFlexionLimit;
using detail::kKneeFlexionLimit;
using detail::kLumbarFlexionLimit;
using detail::kPelvisShare;


constexpr ParamSpec kSpecs[] = {
    {"hip_height", ParamKind::kNumber, "m", 0.45, 0.10, 1.5,
     "height of the hip joint centres above the floor at the bottom of the squat"},
    {"ankle_dorsiflexion", ParamKind::kNumber, "deg", 20.0, 0.0, 20.0,
     "how far the knees go forward at the bottom, as ankle dorsiflexion (heels down; limit 20)"},
    {"arm_flexion", ParamKind::kNumber, "deg", 90.0, 0.0, 180.0,
     "arms raised forward at the bottom, from hanging (0) through horizontal (90); they swing forward to keep the balance"},
    {"duration", ParamKind::kNumber, "s", 1.5, 0.2, 30.0, "time from K1 to K2"},
    {"easing", ParamKind::kChoice, "", 0.0, 0.0, 3.0, "timing from K1 to K2 (the paper: linear)", kEasingNames},
};


Error Infeasible(std::string message) { return MakeError(ErrorCode::kInfeasible, "squat: " + std::move(message)); }

// leg angles and trunk lean of a squat frame; the arms are solved from them
struct SquatKey {
  double thigh = 0.0;  // rad, world pitch of the thighs
  double shank = 0.0;  // rad, world pitch of the shanks
  double lean = 0.0;   // rad, trunk flexion (pelvis tilt + lumbar)
};

// the pelvis tilts by its share of the lean until the hip flexion limit; the lumbar spine takes
// the rest
void SplitLean(double lean, double thigh, SymmetricPose* s) {
  const double tilt_max = std::max(0.0, DegreesToRadians(kHipFlexionLimit) + thigh);
  s->pelvis_tilt = std::min(kPelvisShare * lean, tilt_max);
  s->lumbar = lean - s->pelvis_tilt;
}

SymmetricPose PoseOf(const SagittalRig& rig, const SquatKey& k, double shoulder) {
  SymmetricPose s;
  s.ankle = rig.ankle_rest;
  s.hip = detail::HipFromLegAngles(rig, s.ankle, k.thigh, k.shank);
  s.legs_given = true;
  s.thigh_pitch = k.thigh;
  s.shank_pitch = k.shank;
  SplitLean(k.lean, k.thigh, &s);
  s.shoulder = shoulder;
  return s;
}

// local shoulder pitch for arms raised forward to `elevation` (rad from hanging, in the world)
// on a trunk leaning by `lean`
double ShoulderFor(double elevation, double lean) { return -elevation - lean; }

// the arms' lowest elevation that keeps the fingertips 2 cm above the floor
double MinArmElevation(const SagittalRig& rig, const SymmetricPose& s) {
  const Skeleton& sk = *rig.skeleton;
  const double arm = sk.segment_length[Index(Joint::kLShoulder)] + sk.segment_length[Index(Joint::kLElbow)] +
                     sk.segment_length[Index(Joint::kLRadiocarpal)];
  const double height = detail::ShoulderPosition(rig, s.hip, s.pelvis_tilt, s.lumbar).y();
  const double ratio = (height - 0.02) / arm;
  return ratio < 1.0 ? std::acos(std::max(-1.0, ratio)) : 0.0;
}

double ComZ(const SagittalRig& rig, const SquatKey& k, double shoulder) {
  return detail::ComOf(rig, PoseOf(rig, k, shoulder)).z();
}

// legs standing on the rest ankles with the shins tilted forward by `shank` (rad) and the hips
// at `hip_height`, behind the knees; nullopt when the thighs cannot reach that height
std::optional<SquatKey> LegsAt(const SagittalRig& rig, double hip_height, double shank) {
  SquatKey k;
  k.shank = shank;
  const Vec2 knee = rig.ankle_rest + rig.shank * Vec2(std::sin(shank), std::cos(shank));
  const double drop = hip_height - knee.y();
  if (std::abs(drop) > rig.thigh) return std::nullopt;
  k.thigh = std::atan2(-std::sqrt(rig.thigh * rig.thigh - drop * drop), drop);
  return k;
}

struct Solution {
  SquatKey bottom;
  double arm_elevation = 0.0;  // rad, the arms' elevation at the bottom
  double standing_z = 0.0;  // CoM forward coordinate when standing
  double target_z = 0.0;    // CoM forward coordinate at the bottom
};

// where along the foot (heel 0, toe tip 1) the CoM ends at the bottom: ahead of its standing
// place (about 0.17), so that the support keeps a margin on both sides
constexpr double kBottomComTarget = 0.35;

Expected<Solution> Solve(const SagittalRig& rig, const SquatParams& p) {
  Solution out;
  const double standing = rig.hip_standing_height;
  if (p.hip_height > standing - 0.01) {
    return Infeasible("hip_height = " + FormatNumber(p.hip_height) + " m is not below the standing hip height of " +
                      FormatFixed(standing, 3) + " m");
  }
  out.standing_z = ComZ(rig, SquatKey{}, 0.0);
  out.target_z = rig.heel_z + kBottomComTarget * (rig.toe_z - rig.heel_z);
  // the knees go forward as far as balance needs, up to ankle_dorsiflexion (and no further than
  // the thighs reach down to the hip height)
  const double reach = std::clamp((p.hip_height - rig.thigh - rig.ankle_rest.y()) / rig.shank, -1.0, 1.0);
  const double shank_max = std::min(DegreesToRadians(p.ankle_dorsiflexion), std::acos(reach));
  auto legs_max = LegsAt(rig, p.hip_height, shank_max);
  if (!legs_max) return Infeasible("hip_height = " + FormatNumber(p.hip_height) + " m cannot be reached by the legs");
  // arm_flexion is the arms' elevation in the world: the local shoulder pitch subtracts the lean
  const double arm_elevation = DegreesToRadians(p.arm_flexion);
  auto shoulder_for = [&](double lean) { return ShoulderFor(arm_elevation, lean); };
  auto com_with_shank = [&](double shank) {
    auto k = LegsAt(rig, p.hip_height, shank);
    return k ? ComZ(rig, *k, shoulder_for(0.0)) : -1e9;
  };
  SquatKey k;
  const double shank_min = 0.0;  // knees over the ankles
  if (com_with_shank(shank_min) >= out.target_z) {
    // shallow: knees over the ankles, no lean; the arms rise only as far as the CoM needs
    k = *LegsAt(rig, p.hip_height, shank_min);
    out.arm_elevation = detail::SolveIncreasing(
        [&](double e) { return ComZ(rig, k, ShoulderFor(e, 0.0)); }, 0.0, std::min(arm_elevation, kPi / 2), out.target_z);
  } else if (com_with_shank(shank_max) >= out.target_z) {
    const double shank = detail::SolveIncreasing(com_with_shank, shank_min, shank_max, out.target_z);
    k = *LegsAt(rig, p.hip_height, shank);
    out.arm_elevation = arm_elevation;
  } else {
    // deep: knees as far forward as allowed, and the trunk leans
    k = *legs_max;
    const double tilt_max = std::max(0.0, DegreesToRadians(kHipFlexionLimit) + k.thigh);
    const double lean_max = std::min(DegreesToRadians(80.0), tilt_max + DegreesToRadians(kLumbarFlexionLimit));
    SquatKey most = k;
    most.lean = lean_max;
    const double reachable = ComZ(rig, most, shoulder_for(lean_max));
    if (reachable < out.target_z) {
      // a deep squat keeps the CoM where it stands, nearer the heels
      out.target_z = out.standing_z;
    }
    if (reachable < out.target_z) {
      return Infeasible("hip_height = " + FormatNumber(p.hip_height) +
                        " m cannot be balanced with the heels down: with the knees forward by ankle_dorsiflexion " +
                        FormatNumber(p.ankle_dorsiflexion) + " deg, the arms at " + FormatNumber(p.arm_flexion) +
                        " deg and the trunk leaning " + FormatFixed(RadiansToDegrees(lean_max), 1) +
                        " deg (the most the hip and lumbar limits allow, at most 80) the centre of mass stays behind "
                        "its standing place; a deeper squat needs the heels lifted, which is not implemented");
    }
    k.lean = detail::SolveIncreasing([&](double x) {
      SquatKey t = k;
      t.lean = x;
      return ComZ(rig, t, shoulder_for(x));
    }, 0.0, lean_max, out.target_z);
    out.arm_elevation = arm_elevation;
  }
  const double knee_flexion = RadiansToDegrees(k.shank - k.thigh);
  if (knee_flexion > kKneeFlexionLimit) {
    return Infeasible("hip_height = " + FormatNumber(p.hip_height) + " m needs knee flexion " + FormatFixed(knee_flexion, 1) +
                      " deg, beyond the 140 deg of the range-of-motion table; a deeper squat needs the heels lifted, "
                      "which is not implemented");
  }
  out.bottom = k;
  Pose pose;
  detail::BuildPose(rig, PoseOf(rig, k, ShoulderFor(out.arm_elevation, k.lean)), &pose);
  if (auto violation = detail::RomViolationOf(pose)) {
    return Infeasible("K2 at hip_height " + FormatNumber(p.hip_height) + " m needs " + *violation);
  }
  return out;
}

// the hip heights Solve accepts with the other parameters as given, for messages: scanned in
// 5 mm steps, so that a range with gaps is reported as such
std::string HipHeightRange(const SagittalRig& rig, SquatParams p) {
  auto works = [&](double h) {
    p.hip_height = h;
    return bool(Solve(rig, p));
  };
  double lo = -1.0, hi = -1.0;
  bool gaps = false;
  const double top = rig.hip_standing_height - 0.01;
  const int steps = int(std::ceil((top - 0.05) / 0.005));
  for (int i = 0; i <= steps; ++i) {
    const double h = std::min(0.05 + 0.005 * i, top);
    if (!works(h)) continue;
    if (lo < 0.0) {
      // refine the lower end between the last height that failed and this one
      double fail = h - 0.005;
      lo = h;
      for (int k = 0; k < 12 && i > 0; ++k) {
        const double mid = 0.5 * (fail + lo);
        (works(mid) ? lo : fail) = mid;
      }
    }
    gaps |= hi >= 0.0 && h - hi > 0.0051;
    hi = h;
  }
  if (lo < 0.0) {
    return "no hip_height works for this body with ankle_dorsiflexion " + FormatNumber(p.ankle_dorsiflexion) +
           " deg and arm_flexion " + FormatNumber(p.arm_flexion) + " deg";
  }
  return std::string("for this body hip_height ") + (gaps ? "works at some heights between [" : "must be within [") +
         FormatFixed(lo, 3) + ", " + FormatFixed(hi, 3) + "] m (with the other parameters as given)";
}

}  // namespace

std::span<const ParamSpec> SquatParams::Specs() { return kSpecs; }

SquatParams SquatParams::FromValues(std::span<const double> v) {
  SquatParams p;
  p.hip_height = v[0];
  p.ankle_dorsiflexion = v[1];
  p.arm_flexion = v[2];
  p.duration = v[3];
  p.easing = static_cast<Easing>(int(v[4]));
  return p;
}

std::vector<double> SquatParams::ToValues() const {
  return {hip_height, ankle_dorsiflexion, arm_flexion, duration, double(int(easing))};
}

namespace {

// the pose at progress u (0 standing, 1 at the bottom) with a trunk lean
SymmetricPose PoseAt(const SagittalRig& rig, const Solution& solution, double u, double lean) {
  SquatKey k;
  k.thigh = u * solution.bottom.thigh;
  k.shank = u * solution.bottom.shank;
  k.lean = lean;
  SymmetricPose s = PoseOf(rig, k, 0.0);
  const double elevation = std::max(u * solution.arm_elevation, MinArmElevation(rig, s));
  s.shoulder = ShoulderFor(elevation, lean);
  return s;
}

// squat, or its frames stored in reverse order (rise) without a second pass over the frames
Expected<Clip> Generate(const Skeleton& skeleton, const SquatParams& params, const GenerateOptions& options,
                        bool reverse) {
  // static ranges first, so that a typed API call gets the command line's messages
  const std::vector<double> values = params.ToValues();
  if (Status ranges = CheckRanges("squat", kSpecs, values); !ranges) return ranges.error();
  if (Status limbs = detail::CheckSymmetricLimbs(skeleton, "squat"); !limbs) return limbs.error();
  const SagittalRig rig(skeleton);
  auto solved = Solve(rig, params);
  if (!solved) {
    Error e = solved.error();
    // a joint limit at the bottom names its joint; other failures are about the depth
    if (e.message.find("K2 at hip_height") == std::string::npos && options.suggest_ranges) {
      e.message += "; " + HipHeightRange(rig, params);
    }
    return e;
  }
  const Solution& solution = *solved;

  Clip clip;
  clip.fps = options.fps;
  clip.skeleton = skeleton;
  const int n = FrameIntervals(params.duration, options.fps);
  if (Status budget = CheckFrameBudget(reverse ? "rise" : "squat", n + 1, options, "a shorter duration"); !budget) {
    return budget.error();
  }
  clip.frames.resize(n + 1);
  MotionRecord record;
  record.motion = "squat";
  record.parameters = RecordParameters(kSpecs, values);
  record.phases = {"K1-K2"};
  record.first_frame = 0;
  record.last_frame = n;
  record.quasi_static = true;
  record.notes.push_back("heels down (heel lift is not implemented)");
  clip.motions.push_back(record);
  clip.keyframes.push_back({0, "K1", 0});
  clip.keyframes.push_back({n, "K2", 0});

  // along the squat's progress u (0 standing, 1 at the bottom) the leg angles and the arms'
  // elevation grow in proportion, the CoM's target moves from its standing place to its place at
  // the bottom, and the trunk lean that puts the CoM there is solved at kLeanSamples + 1 points
  // and interpolated between them (Catmull-Rom), so that every joint moves smoothly
  constexpr int kLeanSamples = 8;
  auto pose_at = [&](double u, double lean) { return PoseAt(rig, solution, u, lean); };
  std::array<double, kLeanSamples + 1> leans{};
  for (int i = 1; i <= kLeanSamples; ++i) {
    const double u = double(i) / kLeanSamples;
    const double target = Lerp(solution.standing_z, solution.target_z, u);
    const double thigh = u * solution.bottom.thigh;
    const double limit = std::min(DegreesToRadians(80.0), std::max(0.0, DegreesToRadians(kHipFlexionLimit) + thigh) +
                                                              DegreesToRadians(kLumbarFlexionLimit));
    leans[i] = i == kLeanSamples ? solution.bottom.lean
                                 : detail::SolveIncreasing([&](double lean) { return detail::ComOf(rig, pose_at(u, lean)).z(); },
                                                           0.0, limit, target);
  }
  const std::uint32_t feet = detail::FeetFlatContacts();
  for (int i = 0; i <= n; ++i) {
    const double u = Ease(params.easing, double(i) / n);
    // Catmull-Rom through the samples: the lean and its rate change smoothly
    const double x = u * kLeanSamples;
    const int j = std::min(int(x), kLeanSamples - 1);
    const double f = x - j;
    const double p0 = leans[std::max(j - 1, 0)], p1 = leans[j], p2 = leans[j + 1];
    const double p3 = leans[std::min(j + 2, kLeanSamples)];
    const double lean = std::max(0.0, p1 + 0.5 * f * (p2 - p0 + f * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3 +
                                                                 f * (3.0 * (p1 - p2) + p3 - p0))));
    const int slot = reverse ? n - i : i;
    ClipFrame& frame = clip.frames[slot];
    SagittalPose sagittal;
    detail::BuildSagittal(rig, pose_at(u, lean), &sagittal);
    frame.com = SagittalForwardKinematics(skeleton, sagittal, 0.0, 0.0, &frame.pose, &frame.model);
    frame.time = slot / options.fps;
    frame.contacts = feet;
  }
  if (reverse) {
    // the labels follow their frames (see ReverseClip)
    for (Keyframe& k : clip.keyframes) k.frame = n - k.frame;
    std::reverse(clip.keyframes.begin(), clip.keyframes.end());
    clip.motions.front().motion = "rise";
  }
  return clip;
}

}  // namespace

namespace detail {

Expected<SymmetricPose> SquatBottom(const SagittalRig& rig, const SquatParams& params, bool suggest_range) {
  auto solved = Solve(rig, params);
  if (!solved) {
    Error e = solved.error();
    if (e.message.find("K2 at hip_height") == std::string::npos && suggest_range) e.message += "; " + HipHeightRange(rig, params);
    return e;
  }
  // the squat's last frame: its lean interpolation ends on the bottom's lean
  return PoseAt(rig, *solved, 1.0, std::max(0.0, solved->bottom.lean));
}

}  // namespace detail

Expected<Clip> GenerateSquat(const Skeleton& skeleton, const SquatParams& params, const GenerateOptions& options) {
  return Generate(skeleton, params, options, false);
}

Expected<Clip> GenerateRise(const Skeleton& skeleton, const SquatParams& params, const GenerateOptions& options) {
  auto up = Generate(skeleton, params, options, true);
  if (!up) {
    Error e = up.error();
    if (e.message.rfind("squat:", 0) == 0) e.message = "rise:" + e.message.substr(6);
    return e;
  }
  return up;
}

}  // namespace imhap
