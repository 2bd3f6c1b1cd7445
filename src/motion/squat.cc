#include "imhap/motion/squat.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "imhap/core/format.h"
#include "sagittal_rig.h"

namespace imhap {
namespace {

using detail::SagittalRig;
using detail::SymmetricPose;

constexpr std::string_view kEasingChoices[] = {"linear", "ease-in", "ease-out", "ease-in-out"};

constexpr ParamSpec kSpecs[] = {
    {"hip_height", ParamKind::kNumber, "m", 0.45, 0.10, 1.5,
     "height of the hip joint centres above the floor at the bottom of the squat"},
    {"ankle_dorsiflexion", ParamKind::kNumber, "deg", 20.0, 0.0, 20.0,
     "how far the knees go forward at the bottom, as ankle dorsiflexion (heels down; limit 20)"},
    {"arm_flexion", ParamKind::kNumber, "deg", 90.0, 0.0, 180.0,
     "arms raised forward at the bottom, from hanging (0) through horizontal (90); they swing forward to keep the balance"},
    {"duration", ParamKind::kNumber, "s", 1.5, 0.2, 30.0, "time from K1 to K2"},
    {"easing", ParamKind::kChoice, "", 0.0, 0.0, 3.0, "timing from K1 to K2 (the paper: linear)", kEasingChoices},
};

constexpr double kPelvisShare = 0.4;
constexpr double kHipFlexionLimit = 124.0, kLumbarFlexionLimit = 79.0, kKneeFlexionLimit = 139.5;
constexpr double kShoulderMin = DegreesToRadians(-50.0), kShoulderMax = DegreesToRadians(180.0);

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

// A squat frame whose arms swing to hold the CoM's forward coordinate at `target_z`: forward
// kinematics with the arms hanging, then the arms (both sides, elbows straight) turned about
// the shoulders by the pitch that puts the CoM there, nearest `previous`. Where no angle within
// the shoulder's range reaches the target the nearest limit is used. Returns the pitch.
double ArmsForCom(const SagittalRig& rig, const SquatKey& k, double target_z, double previous,
                  const double* fixed, Pose* pose, ModelPose* model, Vec3* com) {
  const Skeleton& sk = *rig.skeleton;
  SagittalPose sagittal;
  detail::BuildSagittal(rig, PoseOf(rig, k, 0.0), &sagittal);
  *com = SagittalForwardKinematics(sk, sagittal, 0.0, 0.0, pose, model);
  double arm_mass = 0.0;
  Vec3 arm_moment = Vec3::Zero();
  for (Joint first : {Joint::kLShoulder, Joint::kRShoulder}) {
    for (int j = Index(first); j < Index(first) + 3; ++j) {
      arm_mass += sk.segment_mass[j];
      arm_moment += sk.segment_mass[j] * SegmentCom(sk, *model, j);
    }
  }
  // both shoulders share y and z, so the arms turn about one lateral axis
  const Vec3 shoulder = model->joint_positions[Index(Joint::kLShoulder)];
  Vec3 c = Vec3::Zero();  // arm CoM from the shoulder (y, z)
  double best = 0.0;
  if (arm_mass > 0.0) {
    c = arm_moment / arm_mass - shoulder;
    c.x() = 0.0;
  }
  // the arms never swing behind hanging, and stay high enough for the fingertips to clear the
  // floor: a lower bound on their elevation, an upper bound on the local pitch
  const double arm_length = sk.segment_length[Index(Joint::kLShoulder)] + sk.segment_length[Index(Joint::kLElbow)] +
                            sk.segment_length[Index(Joint::kLRadiocarpal)];
  const double clearance = std::clamp((shoulder.y() - 0.02) / arm_length, -1.0, 1.0);
  const double min_elevation = clearance < 1.0 ? std::acos(clearance) : 0.0;
  const double max_pitch = std::min(-kShoulderMin, -k.lean - min_elevation);
  if (fixed) {
    best = *fixed;
  } else if (arm_mass > 0.0) {
    // turning the arms by d about X moves their CoM's z to shoulder.z + c.y sin d + c.z cos d
    const double needed = (target_z * sk.total_mass - (com->z() * sk.total_mass - arm_moment.z())) / arm_mass - shoulder.z();
    const double radius = std::hypot(c.y(), c.z());
    const double phase = std::atan2(c.z(), c.y());
    const double a = std::asin(std::clamp(needed / radius, -1.0, 1.0));
    double best_cost = 1e9;
    for (double candidate : {a - phase, kPi - a - phase}) {
      const double d = std::remainder(candidate, 2.0 * kPi);
      const double clamped = std::clamp(d, -kShoulderMax, max_pitch);
      const double cost = std::abs(clamped - previous) + 10.0 * std::abs(clamped - d);
      if (cost < best_cost) {
        best_cost = cost;
        best = clamped;
      }
    }
  }
  if (best == 0.0) return best;
  // turn the arm joints and hand sites about the shoulders; pitches commute, so world
  // orientations gain the same rotation on the right
  const Quat turn = PitchRotation(best);
  const double cd = std::cos(best), sd = std::sin(best);
  auto rotate = [&](Vec3* p) {
    const double y = p->y() - shoulder.y(), z = p->z() - shoulder.z();
    p->y() = shoulder.y() + cd * y - sd * z;
    p->z() = shoulder.z() + sd * y + cd * z;
  };
  for (Joint first : {Joint::kLShoulder, Joint::kRShoulder}) {
    pose->rotations[Index(first)] = turn;
    for (int j = Index(first); j < Index(first) + 3; ++j) {
      if (j > Index(first)) rotate(&model->joint_positions[j]);
      model->joint_orientations[j] = model->joint_orientations[j] * turn;
    }
  }
  rotate(&model->site_positions[Index(Site::kLHandTip)]);
  rotate(&model->site_positions[Index(Site::kRHandTip)]);
  const Vec3 turned(0.0, cd * c.y() - sd * c.z(), sd * c.y() + cd * c.z());
  *com += (arm_mass / sk.total_mass) * (turned - c);
  return best;
}

// shoulder pitch that holds the CoM at `target_z` (see ArmsForCom)
double SolveArms(const SagittalRig& rig, const SquatKey& k, double target_z, double previous) {
  Pose pose;
  ModelPose model;
  Vec3 com;
  return ArmsForCom(rig, k, target_z, previous, nullptr, &pose, &model, &com);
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
  double shoulder_bottom = 0.0;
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
  auto shoulder_for = [&](double lean) { return -DegreesToRadians(p.arm_flexion) - lean; };
  auto com_with_shank = [&](double shank) {
    auto k = LegsAt(rig, p.hip_height, shank);
    return k ? ComZ(rig, *k, shoulder_for(0.0)) : -1e9;
  };
  SquatKey k;
  const double shank_min = std::max(0.0, -std::acos(reach));  // 0 unless the legs cannot reach
  if (com_with_shank(shank_min) >= out.target_z) {
    // shallow: knees over the ankles, no lean; the arms alone place the CoM
    k = *LegsAt(rig, p.hip_height, shank_min);
    out.shoulder_bottom = SolveArms(rig, k, out.target_z, shoulder_for(0.0));
  } else if (com_with_shank(shank_max) >= out.target_z) {
    const double shank = detail::SolveIncreasing(com_with_shank, shank_min, shank_max, out.target_z);
    k = *LegsAt(rig, p.hip_height, shank);
    out.shoulder_bottom = shoulder_for(0.0);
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
    out.shoulder_bottom = shoulder_for(k.lean);
  }
  const double knee_flexion = RadiansToDegrees(k.shank - k.thigh);
  if (knee_flexion > kKneeFlexionLimit) {
    return Infeasible("hip_height = " + FormatNumber(p.hip_height) + " m needs knee flexion " + FormatFixed(knee_flexion, 1) +
                      " deg, beyond the 140 deg of the range-of-motion table; a deeper squat needs the heels lifted, "
                      "which is not implemented");
  }
  out.bottom = k;
  Pose pose;
  detail::BuildPose(rig, PoseOf(rig, k, out.shoulder_bottom), &pose);
  if (auto violation = detail::RomViolationOf(pose)) {
    return Infeasible("K2 at hip_height " + FormatNumber(p.hip_height) + " m needs " + *violation);
  }
  return out;
}

// lowest hip height that Solve accepts, by bisection (for messages)
double LowestHipHeight(const SagittalRig& rig, SquatParams p) {
  double lo = 0.05, hi = rig.hip_standing_height - 0.01;
  p.hip_height = hi;
  if (!Solve(rig, p)) return hi;
  for (int i = 0; i < 30; ++i) {
    p.hip_height = 0.5 * (lo + hi);
    (Solve(rig, p) ? hi : lo) = p.hip_height;
  }
  return hi;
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

// squat, or its frames stored in reverse order (rise) without a second pass over the frames
Expected<Clip> Generate(const Skeleton& skeleton, const SquatParams& params, const GenerateOptions& options,
                        bool reverse) {
  const std::vector<double> values = params.ToValues();
  for (std::size_t i = 0; i < values.size(); ++i) {
    const ParamSpec& spec = kSpecs[i];
    if (!(values[i] >= spec.min_value && values[i] <= spec.max_value)) {
      return MakeError(ErrorCode::kOutOfRange, "squat: " + std::string(spec.name) + " = " +
                                                   FormatParamValue(spec, values[i]) + " is outside " + DescribeRange(spec));
    }
  }
  const SagittalRig rig(skeleton);
  auto solved = Solve(rig, params);
  if (!solved) {
    Error e = solved.error();
    const double lowest = LowestHipHeight(rig, params);
    e.message += "; for this body hip_height must be within [" + FormatFixed(lowest, 3) + ", " +
                 FormatFixed(rig.hip_standing_height - 0.01, 3) + "] m";
    return e;
  }
  const Solution& solution = *solved;

  Clip clip;
  clip.fps = options.fps;
  clip.skeleton = skeleton;
  const int n = FrameIntervals(params.duration, options.fps);
  clip.frames.resize(n + 1);
  MotionRecord record;
  record.motion = "squat";
  for (std::size_t i = 0; i < values.size(); ++i) {
    record.parameters.push_back({std::string(kSpecs[i].name), values[i], std::string(kSpecs[i].unit),
                                 kSpecs[i].kind == ParamKind::kChoice ? FormatParamValue(kSpecs[i], values[i]) : ""});
  }
  record.phases = {"K1-K2"};
  record.first_frame = 0;
  record.last_frame = n;
  record.quasi_static = true;
  record.notes.push_back("heels down (heel lift is not implemented)");
  clip.motions.push_back(record);
  clip.keyframes.push_back({0, "K1", 0});
  clip.keyframes.push_back({n, "K2", 0});

  const std::uint32_t feet = detail::FeetFlatContacts();
  double shoulder = 0.0;
  const double hip_z0 = rig.ankle_rest.x();
  const double hip_z1 = detail::HipFromLegAngles(rig, rig.ankle_rest, solution.bottom.thigh, solution.bottom.shank).x();
  for (int i = 0; i <= n; ++i) {
    const double t = Ease(params.easing, double(i) / n);
    SquatKey k;
    k.thigh = t * solution.bottom.thigh;
    k.shank = t * solution.bottom.shank;
    // the trunk leans in step with the hips' backward travel, which the arms alone cannot offset
    const double hip_z = detail::HipFromLegAngles(rig, rig.ankle_rest, k.thigh, k.shank).x();
    const double travel = std::clamp((hip_z - hip_z0) / (hip_z1 - hip_z0), 0.0, 1.0);
    k.lean = solution.bottom.lean * (1.0 - (1.0 - travel) * (1.0 - travel));
    // the arms hold the CoM at its standing position; the last frame uses the solved bottom
    const int slot = reverse ? n - i : i;
    ClipFrame& frame = clip.frames[slot];
    const double hanging = 0.0;
    const double* fixed = i == n ? &solution.shoulder_bottom : i == 0 ? &hanging : nullptr;
    // the CoM moves from where it stands to its place at the bottom as the hips go down
    const double target_z = Lerp(solution.standing_z, solution.target_z, t);
    const double previous = shoulder;
    shoulder = ArmsForCom(rig, k, target_z, previous, fixed, &frame.pose, &frame.model, &frame.com);
    if (fixed == nullptr && frame.com.z() < target_z - 1e-9) {
      // the arms alone fall short here: lean further, the arms solved at each trial lean
      auto com_at = [&](double lean) {
        SquatKey trial = k;
        trial.lean = lean;
        Pose pose;
        ModelPose model;
        Vec3 com;
        ArmsForCom(rig, trial, target_z, previous, nullptr, &pose, &model, &com);
        return com.z();
      };
      const double lean_limit = std::min(DegreesToRadians(80.0),
                                         std::max(0.0, DegreesToRadians(kHipFlexionLimit) + k.thigh) +
                                             DegreesToRadians(kLumbarFlexionLimit));
      k.lean = detail::SolveIncreasing(com_at, k.lean, lean_limit, target_z);
      shoulder = ArmsForCom(rig, k, target_z, previous, nullptr, &frame.pose, &frame.model, &frame.com);
    }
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
