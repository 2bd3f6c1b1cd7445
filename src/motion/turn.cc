#include "imhap/motion/turn.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "imhap/core/curves.h"
#include "imhap/core/format.h"
#include "imhap/core/leg_ik.h"
#include "imhap/core/rom.h"
#include "imhap/motion/squat.h"
#include "sagittal_rig.h"

namespace imhap {
namespace {

constexpr std::string_view kLeads[] = {"auto", "left", "right"};
constexpr std::string_view kFeet[] = {"left", "right"};

constexpr ParamSpec kSpecs[] = {
    {"angle", ParamKind::kNumber, "deg", 90.0, -180.0, 180.0, "how far to turn: + to the left (toward +X), - to the right"},
    {"max_step_angle", ParamKind::kNumber, "deg", 45.0, 10.0, 60.0, "the most the feet turn in one pair of steps"},
    {"step_height", ParamKind::kNumber, "m", 0.03, 0.01, 0.2, "how high a stepping foot lifts"},
    {"step_duration", ParamKind::kNumber, "s", 0.45, 0.15, 5.0, "one foot's step"},
    {"dip", ParamKind::kNumber, "m", 0.01, 0.0, 0.1, "how far the hips lower while turning (the knees bend a little)"},
    {"lead", ParamKind::kChoice, "", 0.0, 0.0, 2.0, "the foot that steps first; auto: the one on the side of the turn", kLeads},
};

// hip_height, ankle_dorsiflexion and arm_flexion as crouch-walk has them (the squat's)
constexpr ParamSpec kCrouchSpecs[] = {
    {"angle", ParamKind::kNumber, "deg", 90.0, -180.0, 180.0, "how far to turn: + to the left (toward +X), - to the right"},
    {"max_step_angle", ParamKind::kNumber, "deg", 30.0, 10.0, 60.0,
     "the most the feet turn in one pair of steps (smaller than standing: the hips are behind the feet)"},
    {"step_height", ParamKind::kNumber, "m", 0.03, 0.01, 0.2, "how high a stepping foot's ball lifts"},
    {"step_duration", ParamKind::kNumber, "s", 0.6, 0.15, 5.0, "one foot's step"},
    {"hip_height", ParamKind::kNumber, "m", 0.55, 0.10, 1.5, "hip joint centres above the floor: the squat's depth"},
    {"ankle_dorsiflexion", ParamKind::kNumber, "deg", 20.0, 0.0, 20.0, "the squat's knees-forward angle"},
    {"arm_flexion", ParamKind::kNumber, "deg", 90.0, 0.0, 180.0, "the squat's arms, raised forward"},
    {"lead", ParamKind::kChoice, "", 0.0, 0.0, 2.0, "the foot that steps first; auto: the one on the side of the turn", kLeads},
};

constexpr double kSettle = 0.25;              // s, lowering before the first step and rising after the last
constexpr double kLiftedDorsiflexion = 15.0;  // deg, the most a lifted foot's ankle bends up
constexpr double kMaxRoll = 40.0;             // deg, the most a foot tips about its ball

// one foot's step: which foot, from and to which heading
struct FootStep {
  int side = 0;
  double from = 0.0, to = 0.0;
};

// the steps of a turn, shared by turn and crouch-turn
struct Stepping {
  double angle = 0.0;           // deg
  double max_step_angle = 0.0;  // deg
  double step_height = 0.0;     // m
  double step_duration = 0.0;   // s
  int lead = 0;                 // 0 auto, 1 left, 2 right
};

// the posture a turn turns, and what its messages say
struct TurnedPosture {
  std::string_view motion;  // "turn", "crouch-turn": the record's name and the messages' prefix
  // the local pose the turn starts from, facing +Z: its feet flat (world orientation identity),
  // its sacroiliac at rest (every motion keeps it there); its legs are solved again at every frame
  Pose pose;
  double dip = 0.0;     // m, how far the hips lower while turning
  double settle = 0.0;  // s, lowering before the first step and rising after the last (0: none)
  std::string_view keyframe;  // the keyframe at both ends: "stand", "squat"
  std::string reach_advice;   // appended when a leg cannot reach its foot: what to change
  std::string rom_context;    // appended to a range-of-motion failure
  // deg: when set, a foot on the floor whose ankle would bend up beyond this rolls onto its ball
  // (the heel rises), and a lifted foot's ankle bends up no further either
  std::optional<double> max_dorsiflexion;
};

Error Infeasible(std::string_view motion, std::string message) {
  return MakeError(ErrorCode::kInfeasible, std::string(motion) + ": " + std::move(message));
}

// The stepping turn of `posture`: the feet turn about the vertical through the ground origin in
// pairs of steps, the whole posture turns with the mean of their headings (about the same
// vertical) and lowers by the dip, and the legs are solved in 3D from the turned hips to the feet.
// The record's parameters are left for the caller.
Expected<Clip> GenerateStepping(const Skeleton& skeleton, const Stepping& p, const TurnedPosture& posture,
                                const GenerateOptions& options) {
  const std::string_view motion = posture.motion;
  const double total = DegreesToRadians(p.angle);
  const int parts = std::abs(p.angle) < 1e-9 ? 0 : int(std::ceil(std::abs(p.angle) / p.max_step_angle - 1e-9));
  const int lead = p.lead == 0 ? (p.angle >= 0.0 ? 0 : 1) : p.lead - 1;
  std::vector<FootStep> steps;
  for (int i = 0; i < parts; ++i) {
    const double from = total * i / parts, to = total * (i + 1) / parts;
    steps.push_back({lead, from, to});
    steps.push_back({1 - lead, from, to});
  }

  // the posture before the turn: where its balls stand, relative to the ground origin (the point
  // between the feet)
  const Pose& base = posture.pose;
  ModelPose base_model;
  ForwardKinematics(skeleton, base, &base_model);
  const Vec3 balls[2] = {base_model.joint_positions[Index(Joint::kLMetatarsophalangeal)],
                         base_model.joint_positions[Index(Joint::kRMetatarsophalangeal)]};
  const Vec3 ball_offsets[2] = {skeleton.offsets[Index(Joint::kLMetatarsophalangeal)],
                                skeleton.offsets[Index(Joint::kRMetatarsophalangeal)]};
  // (through the sacroiliac at rest)
  const Vec3 hip_offsets[2] = {RestOffsetFromRoot(skeleton, Index(Joint::kLHip)), RestOffsetFromRoot(skeleton, Index(Joint::kRHip))};
  const Vec3 root_ground(base.root_translation.x(), 0.0, base.root_translation.z());
  const Vec3 root_up(0.0, base.root_translation.y(), 0.0);
  const Quat& root_rotation = base.rotations[Index(Joint::kHumanoidRoot)];

  const double fps = options.fps;
  const int settle = posture.settle > 0.0 ? FrameIntervals(posture.settle, fps) : 0;
  const int step_frames = FrameIntervals(p.step_duration, fps);
  if (step_frames < 2 && parts > 0) {
    return MakeError(ErrorCode::kOutOfRange, std::string(motion) + ": step_duration = " + FormatNumber(p.step_duration) +
                                                 " s at " + FormatNumber(fps) + " fps gives " + std::to_string(step_frames) +
                                                 " frame interval for a foot's step; it needs at least 2 (the foot must leave the floor)");
  }
  const int total_frames = 2 * settle + int(steps.size()) * step_frames;
  // phase numbers: with settling, "lower" before the steps and "rise" after them
  const int first_step_phase = settle > 0 ? 1 : 0;

  Clip clip;
  clip.fps = fps;
  clip.skeleton = skeleton;
  if (Status budget = CheckFrameBudget(motion, total_frames + 1, options, "a larger max_step_angle (fewer steps), a shorter step_duration"); !budget) {
    return budget.error();
  }
  clip.frames.reserve(total_frames + 1);
  MotionRecord record;
  record.motion = std::string(motion);
  if (settle > 0) {
    record.phases = {"lower", "left step", "right step", "rise"};
  } else {
    record.phases = {"left step", "right step"};
  }
  record.first_frame = 0;
  record.last_frame = total_frames;
  record.end_heading = total;
  record.next_lead = std::string(kFeet[lead]);
  if (parts > 0) {
    record.notes.push_back(std::to_string(parts) + (parts == 1 ? " pair of steps" : " pairs of steps") + " of " +
                           FormatFixed(p.angle / parts, 1) + " deg, " + std::string(kFeet[lead]) + " foot first");
  }
  clip.keyframes.push_back({0, std::string(posture.keyframe), 0});

  std::string failure;
  // every pair of steps after the first is the first turned on by the pair's angle: those frames
  // are copies (the geometry, its limits and its contacts are the same)
  const int pair_frames = 2 * step_frames;
  const int last_copy = settle + parts * pair_frames - (settle > 0 ? 1 : 0);  // (the rise starts after)
  for (int f = 0; f <= total_frames; ++f) {
    if (parts > 1 && f > settle + pair_frames && f <= last_copy) {
      const int pair = (f - settle - 1) / pair_frames;
      ClipFrame frame = clip.frames[std::size_t(f - pair * pair_frames)];
      PlaceFrame(&frame, Vec3::Zero(), total * pair / parts);
      frame.time = f / fps;
      clip.frames.push_back(frame);
      if ((f - settle) % step_frames == 0) {
        const FootStep& step = steps[(f - settle) / step_frames - 1];
        clip.keyframes.push_back({f, std::string(kFeet[step.side]) + " down", 0});
      }
      continue;
    }
    // where in the turn: lowering, a foot's step, or rising
    double dip = posture.dip;
    int phase = 0;
    int moving = -1;
    double u = 0.0;
    double foot_heading[2] = {0.0, 0.0};
    if (settle > 0 && f <= settle) {
      dip = posture.dip * Ease(Easing::kEaseInOut, double(f) / settle);
    } else if (settle > 0 && f >= total_frames - settle) {
      dip = posture.dip * (1.0 - Ease(Easing::kEaseInOut, double(f - (total_frames - settle)) / settle));
      phase = 3;
      foot_heading[0] = foot_heading[1] = total;
    } else if (!steps.empty()) {
      // (without settling the first frame is the first step's start)
      const int s = std::max(0, f - settle - 1) / step_frames;
      const FootStep& step = steps[s];
      moving = step.side;
      u = double(f - settle - s * step_frames) / step_frames;
      phase = first_step_phase + step.side;
      // the other foot stands where its last step put it
      foot_heading[1 - step.side] = (s % 2 == 1) ? step.to : step.from;
      foot_heading[step.side] = step.from + (step.to - step.from) * Ease(Easing::kEaseInOut, u);
      if (f == total_frames) foot_heading[0] = foot_heading[1] = total;  // exactly turned
    }
    const double yaw = 0.5 * (foot_heading[0] + foot_heading[1]);
    const Quat heading = YawRotation(yaw);
    ClipFrame& frame = clip.frames.emplace_back();
    Pose& pose = frame.pose;
    pose = base;
    // the whole posture turned about the vertical through the ground origin, lowered by the dip
    pose.root_translation = heading * root_ground + root_up - Vec3(0.0, dip, 0.0);
    const Quat pelvis = heading * root_rotation;
    pose.rotations[Index(Joint::kHumanoidRoot)] = pelvis;
    std::uint32_t contacts = 0;
    for (int side = 0; side < 2; ++side) {
      const bool lifted = side == moving && u > 0.0 && u < 1.0;
      const double lift = lifted ? p.step_height * std::sin(kPi * u) : 0.0;
      const Quat turn = YawRotation(foot_heading[side]);
      const Vec3 hip = pose.root_translation + pelvis * hip_offsets[side];
      const Side s = side == 0 ? Side::kLeft : Side::kRight;
      // a lifted foot hangs from its shank: its ball follows the lift, and where the ankle would
      // bend up beyond kLiftedDorsiflexion the heel rises (the foot tips down about the ball)
      const Vec3 ball = turn * Vec3(balls[side].x(), 0.0, balls[side].z()) + Vec3(0.0, balls[side].y() + lift, 0.0);
      // (the limit is at least what the planted foot already has: the dip or the crouch bends the
      // ankles too)
      const bool rolls = posture.max_dorsiflexion.has_value();
      double limit = kLiftedDorsiflexion;
      if (lifted) {
        const Vec3 planted = turn * Vec3(balls[side].x(), 0.0, balls[side].z()) + Vec3(0.0, balls[side].y(), 0.0) -
                             turn * ball_offsets[side];
        const LegIkResult down = SolveLegIk(skeleton, s, pelvis, hip, planted, turn);
        limit = std::max(limit, AnatomicalAngleDegrees(AnkleJoint(s), down.ankle));
        if (rolls) limit = std::min(limit, *posture.max_dorsiflexion);
      } else if (rolls) {
        limit = *posture.max_dorsiflexion;
      }
      double pitch = 0.0;
      LegIkResult leg;
      Quat foot;
      if (rolls) {
        // any foot whose ankle would bend up beyond the limit tips about its ball: a planted one
        // rolls onto it (the heel rises, the ball and toes stay), by the least pitch that brings
        // the ankle back to the limit (a hair inside it)
        auto solve = [&](double tip, Quat* tipped) {
          *tipped = turn * PitchRotation(tip);
          return SolveLegIk(skeleton, s, pelvis, hip, ball - *tipped * ball_offsets[side], *tipped);
        };
        leg = solve(0.0, &foot);
        double excess = AnatomicalAngleDegrees(AnkleJoint(s), leg.ankle) - limit;
        if (excess > 1e-9) {
          // secant steps on the tip from no tip (the angle only falls as the foot tips, nearly one
          // for one), to a hair inside the limit; bisection keeps them in the bracket
          double lo = 0.0, lo_excess = excess, hi = -1.0, hi_excess = 0.0;
          double tip = DegreesToRadians(excess + 1e-7);
          for (int iteration = 0; iteration < 40; ++iteration) {
            leg = solve(tip, &foot);
            const double e = AnatomicalAngleDegrees(AnkleJoint(s), leg.ankle) - limit;
            if (e <= 1e-9 && e > -1e-6) break;
            if (e > 1e-9) {
              lo = tip;
              lo_excess = e;
            } else {
              hi = tip;
              hi_excess = e;
            }
            if (hi < 0.0) {
              tip = std::min(DegreesToRadians(kMaxRoll), tip + DegreesToRadians(e + 1e-7));
              if (tip >= DegreesToRadians(kMaxRoll) && lo >= DegreesToRadians(kMaxRoll)) break;
            } else {
              const double secant = lo + (lo_excess + 1e-7) * (hi - lo) / (lo_excess - hi_excess);
              tip = (secant > lo && secant < hi) ? secant : 0.5 * (lo + hi);
            }
          }
          pitch = tip;
          leg = solve(pitch, &foot);
        }
      } else {
        // (the tip that brings the ankle to the limit, by secant steps from no tip: a hair inside it)
        double previous_pitch = 0.0, previous_excess = 0.0;
        for (int iteration = 0;; ++iteration) {
          foot = turn * PitchRotation(pitch);
          const Vec3 ankle = ball - foot * ball_offsets[side];
          leg = SolveLegIk(skeleton, s, pelvis, hip, ankle, foot);
          const double excess = AnatomicalAngleDegrees(AnkleJoint(s), leg.ankle) - limit;
          if (!lifted || iteration == 12 || excess <= 1e-9) break;
          double step = DegreesToRadians(excess + 1e-6);
          if (iteration > 0 && previous_excess - excess > 1e-12) {
            step = (excess + 1e-6) * (pitch - previous_pitch) / (previous_excess - excess);
          }
          previous_pitch = pitch;
          previous_excess = excess;
          pitch += step;
        }
      }
      if (!leg.reached && failure.empty()) {
        failure = "the " + std::string(kFeet[side]) + " leg cannot reach its foot turned " +
                  FormatFixed(RadiansToDegrees(foot_heading[side] - yaw), 1) + " deg against the pelvis" +
                  posture.reach_advice;
      }
      pose.rotations[Index(Joint(Index(AnkleJoint(s)) + 1))] = PitchRotation(-pitch);  // toes level
      pose.rotations[Index(HipJoint(s))] = leg.hip;
      pose.rotations[Index(KneeJoint(s))] = leg.knee;
      pose.rotations[Index(AnkleJoint(s))] = leg.ankle;
      if (side != moving || u <= 0.0 || u >= 1.0) {
        // (a foot rolled onto its ball stands on its toes)
        if (pitch == 0.0) contacts |= ContactBit(side == 0 ? Site::kLHeel : Site::kRHeel);
        contacts |= ContactBit(side == 0 ? Site::kLToeTip : Site::kRToeTip);
      }
    }
    ForwardKinematics(skeleton, pose, &frame.model);
    frame.com = CenterOfMass(skeleton, frame.model);
    frame.time = f / fps;
    frame.contacts = contacts;
    frame.phase = phase;
    if (f > settle && (f - settle) % step_frames == 0 && (f - settle) / step_frames <= int(steps.size())) {
      const FootStep& step = steps[(f - settle) / step_frames - 1];
      clip.keyframes.push_back({f, std::string(kFeet[step.side]) + " down", 0});
    }
    if (auto violation = detail::RomViolationOf(pose); violation && failure.empty()) {
      failure = "frame " + std::to_string(f) + " needs " + *violation + posture.rom_context;
    }
  }
  if (!failure.empty()) return Infeasible(motion, failure);
  clip.keyframes.push_back({total_frames, std::string(posture.keyframe), 0});
  clip.motions.push_back(std::move(record));
  return clip;
}

}  // namespace

std::span<const ParamSpec> TurnParams::Specs() { return kSpecs; }

TurnParams TurnParams::FromValues(std::span<const double> v) {
  TurnParams p;
  p.angle = v[0];
  p.max_step_angle = v[1];
  p.step_height = v[2];
  p.step_duration = v[3];
  p.dip = v[4];
  p.lead = int(v[5]);
  return p;
}

std::vector<double> TurnParams::ToValues() const {
  return {angle, max_step_angle, step_height, step_duration, dip, double(lead)};
}

Expected<Clip> GenerateTurn(const Skeleton& skeleton, const TurnParams& p, const GenerateOptions& options) {
  const std::vector<double> values = p.ToValues();
  if (Status ranges = CheckRanges("turn", kSpecs, values); !ranges) return ranges.error();
  if (Status limbs = detail::CheckSymmetricLimbs(skeleton, "turn"); !limbs) return limbs.error();
  // the rest pose, dipping while it turns
  TurnedPosture standing;
  standing.motion = "turn";
  standing.pose = Pose::Rest(skeleton);
  standing.dip = p.dip;
  standing.settle = kSettle;
  standing.keyframe = "stand";
  standing.reach_advice = "; raise dip (now " + FormatNumber(p.dip) +
                          " m: the knees must bend a little for the hips to turn over planted feet)";
  auto clip = GenerateStepping(skeleton, {p.angle, p.max_step_angle, p.step_height, p.step_duration, p.lead}, standing,
                               options);
  if (!clip) return clip.error();
  clip->motions.front().parameters = RecordParameters(kSpecs, values);
  return clip;
}

std::span<const ParamSpec> CrouchTurnParams::Specs() { return kCrouchSpecs; }

CrouchTurnParams CrouchTurnParams::FromValues(std::span<const double> v) {
  CrouchTurnParams p;
  p.angle = v[0];
  p.max_step_angle = v[1];
  p.step_height = v[2];
  p.step_duration = v[3];
  p.hip_height = v[4];
  p.ankle_dorsiflexion = v[5];
  p.arm_flexion = v[6];
  p.lead = int(v[7]);
  return p;
}

std::vector<double> CrouchTurnParams::ToValues() const {
  return {angle, max_step_angle, step_height, step_duration, hip_height, ankle_dorsiflexion, arm_flexion, double(lead)};
}

namespace {

Expected<Clip> CrouchTurn(const Skeleton& skeleton, const CrouchTurnParams& p, const GenerateOptions& options) {
  const std::vector<double> values = p.ToValues();
  if (Status ranges = CheckRanges("crouch-turn", kCrouchSpecs, values); !ranges) return ranges.error();
  if (Status limbs = detail::CheckSymmetricLimbs(skeleton, "crouch-turn"); !limbs) return limbs.error();
  // the squat's bottom, as the squat's last frame has it
  const detail::SagittalRig rig(skeleton);
  SquatParams squat;
  squat.hip_height = p.hip_height;
  squat.ankle_dorsiflexion = p.ankle_dorsiflexion;
  squat.arm_flexion = p.arm_flexion;
  auto bottom = detail::SquatBottom(rig, squat, options.suggest_ranges);
  if (!bottom) {
    std::string message = bottom.error().message;
    if (message.rfind("squat: ", 0) == 0) message = message.substr(7);
    return Infeasible("crouch-turn", "the crouch is the squat's bottom, and " + message);
  }
  // the whole crouch turns, without a dip; a planted foot whose ankle would bend up beyond the
  // squat's ankle_dorsiflexion rolls onto its ball
  TurnedPosture crouched;
  crouched.motion = "crouch-turn";
  detail::BuildPose(rig, *bottom, &crouched.pose);
  crouched.keyframe = "squat";
  crouched.max_dorsiflexion = p.ankle_dorsiflexion;
  crouched.reach_advice = " at hip_height " + FormatNumber(p.hip_height) + " m; a smaller max_step_angle (now " +
                          FormatNumber(p.max_step_angle) + " deg) turns the feet less against it";
  crouched.rom_context = " at hip_height " + FormatNumber(p.hip_height) + " m with step_height " + FormatNumber(p.step_height) +
                         " m and max_step_angle " + FormatNumber(p.max_step_angle) + " deg";
  auto clip = GenerateStepping(skeleton, {p.angle, p.max_step_angle, p.step_height, p.step_duration, p.lead}, crouched,
                               options);
  if (!clip) return clip.error();
  clip->motions.front().parameters = RecordParameters(kCrouchSpecs, values);
  return clip;
}

// the hip heights that work with the other parameters as given, for messages (1 cm steps; one
// pair of steps of the same size stands for them all, since every pair turns alike)
std::string CrouchHipHeightRange(const Skeleton& skeleton, CrouchTurnParams p, const GenerateOptions& options) {
  const int parts = int(std::ceil(std::abs(p.angle) / p.max_step_angle - 1e-9));
  p.angle /= parts;
  GenerateOptions trial = options;
  trial.suggest_ranges = false;
  const double standing = detail::SagittalRig(skeleton).hip_standing_height;
  const detail::ScannedRange r = detail::ScanRange(0.10, standing - 0.01 - 1e-6, 0.01, [&](double height) {
    p.hip_height = height;
    return bool(CrouchTurn(skeleton, p, trial));
  });
  if (r.lo < 0.0) return "no hip_height works for this body with the other parameters as given";
  return std::string("for this body hip_height ") + (r.gaps ? "works at some heights between [" : "works within [") +
         FormatFixed(r.lo, 2) + ", " + FormatFixed(r.hi, 2) + "] m with the other parameters as given";
}

}  // namespace

Expected<Clip> GenerateCrouchTurn(const Skeleton& skeleton, const CrouchTurnParams& p, const GenerateOptions& options) {
  auto clip = CrouchTurn(skeleton, p, options);
  // a leg that cannot follow its foot, or a joint beyond its range: say which depths work
  // (unless the caller, trying values, asks not to)
  if (!clip && options.suggest_ranges && clip.error().code == ErrorCode::kInfeasible &&
      clip.error().message.find("the squat's bottom") == std::string::npos &&
      clip.error().message.find("differ") == std::string::npos) {
    Error e = clip.error();
    e.message += "; " + CrouchHipHeightRange(skeleton, p, options);
    return e;
  }
  return clip;
}

}  // namespace imhap
