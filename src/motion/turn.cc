#include "imhap/motion/turn.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "imhap/core/curves.h"
#include "imhap/core/format.h"
#include "imhap/core/leg_ik.h"
#include "imhap/core/rom.h"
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

constexpr double kSettle = 0.25;              // s, lowering before the first step and rising after the last
constexpr double kLiftedDorsiflexion = 15.0;  // deg, the most a lifted foot's ankle bends up

Error Infeasible(std::string message) { return MakeError(ErrorCode::kInfeasible, "turn: " + std::move(message)); }

// one foot's step: which foot, from and to which heading
struct FootStep {
  int side = 0;
  double from = 0.0, to = 0.0;
};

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
  const double total = DegreesToRadians(p.angle);
  const int parts = std::abs(p.angle) < 1e-9 ? 0 : int(std::ceil(std::abs(p.angle) / p.max_step_angle - 1e-9));
  const int lead = p.lead == 0 ? (p.angle >= 0.0 ? 0 : 1) : p.lead - 1;
  std::vector<FootStep> steps;
  for (int i = 0; i < parts; ++i) {
    const double from = total * i / parts, to = total * (i + 1) / parts;
    steps.push_back({lead, from, to});
    steps.push_back({1 - lead, from, to});
  }

  // the rest pose: where the ankles stand, relative to the point between the feet
  ModelPose rest;
  ForwardKinematics(skeleton, Pose::Rest(skeleton), &rest);
  const Vec3 balls[2] = {rest.joint_positions[Index(Joint::kLMetatarsophalangeal)],
                         rest.joint_positions[Index(Joint::kRMetatarsophalangeal)]};
  const Vec3 ball_offsets[2] = {skeleton.offsets[Index(Joint::kLMetatarsophalangeal)],
                                skeleton.offsets[Index(Joint::kRMetatarsophalangeal)]};
  const Vec3 hip_offsets[2] = {RestOffsetFromRoot(skeleton, Index(Joint::kLHip)), RestOffsetFromRoot(skeleton, Index(Joint::kRHip))};

  const double fps = options.fps;
  const int settle = FrameIntervals(kSettle, fps);
  const int step_frames = FrameIntervals(p.step_duration, fps);
  if (step_frames < 2 && parts > 0) {
    return MakeError(ErrorCode::kOutOfRange, "turn: step_duration = " + FormatNumber(p.step_duration) + " s at " +
                                                 FormatNumber(fps) + " fps gives " + std::to_string(step_frames) +
                                                 " frame interval for a foot's step; it needs at least 2 (the foot must leave the floor)");
  }
  const int total_frames = 2 * settle + int(steps.size()) * step_frames;

  Clip clip;
  clip.fps = fps;
  clip.skeleton = skeleton;
  clip.frames.reserve(total_frames + 1);
  MotionRecord record;
  record.motion = "turn";
  record.parameters = RecordParameters(kSpecs, values);
  record.phases = {"lower", "left step", "right step", "rise"};
  record.first_frame = 0;
  record.last_frame = total_frames;
  record.end_heading = total;
  record.next_lead = std::string(kFeet[lead]);
  if (parts > 0) {
    record.notes.push_back(std::to_string(parts) + (parts == 1 ? " pair of steps" : " pairs of steps") + " of " +
                           FormatFixed(p.angle / parts, 1) + " deg, " + std::string(kFeet[lead]) + " foot first");
  }
  clip.keyframes.push_back({0, "stand", 0});

  std::string failure;
  for (int f = 0; f <= total_frames; ++f) {
    // where in the turn: lowering, a foot's step, or rising
    double dip = p.dip;
    int phase = 0;
    int moving = -1;
    double u = 0.0;
    double foot_heading[2] = {0.0, 0.0};
    if (f <= settle) {
      dip = p.dip * Ease(Easing::kEaseInOut, double(f) / settle);
    } else if (f >= total_frames - settle) {
      dip = p.dip * (1.0 - Ease(Easing::kEaseInOut, double(f - (total_frames - settle)) / settle));
      phase = 3;
      foot_heading[0] = foot_heading[1] = total;
    } else {
      const int s = (f - settle - 1) / step_frames;
      const FootStep& step = steps[s];
      moving = step.side;
      u = double(f - settle - s * step_frames) / step_frames;
      phase = 1 + step.side;
      // the other foot stands where its last step put it
      foot_heading[1 - step.side] = (s % 2 == 1) ? step.to : step.from;
      foot_heading[step.side] = step.from + (step.to - step.from) * Ease(Easing::kEaseInOut, u);
    }
    const double yaw = 0.5 * (foot_heading[0] + foot_heading[1]);
    const Quat pelvis = YawRotation(yaw);
    ClipFrame& frame = clip.frames.emplace_back();
    Pose& pose = frame.pose;
    pose.root_translation = skeleton.root_rest_position - Vec3(0.0, dip, 0.0);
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
      // (the limit is at least what the planted foot already has: the dip bends the ankles too)
      double limit = kLiftedDorsiflexion;
      if (lifted) {
        const Vec3 planted = turn * Vec3(balls[side].x(), 0.0, balls[side].z()) + Vec3(0.0, balls[side].y(), 0.0) -
                             turn * ball_offsets[side];
        const LegIkResult down = SolveLegIk(skeleton, s, pelvis, hip, planted, turn);
        limit = std::max(limit, AnatomicalAngleDegrees(AnkleJoint(s), down.ankle));
      }
      double pitch = 0.0;
      LegIkResult leg;
      Quat foot;
      for (int iteration = 0;; ++iteration) {
        foot = turn * PitchRotation(pitch);
        const Vec3 ankle = ball - foot * ball_offsets[side];
        leg = SolveLegIk(skeleton, s, pelvis, hip, ankle, foot);
        const double dorsiflexion = AnatomicalAngleDegrees(AnkleJoint(s), leg.ankle);
        if (!lifted || iteration == 12 || dorsiflexion <= limit + 1e-9) break;
        pitch += DegreesToRadians(dorsiflexion - limit);
      }
      if (!leg.reached && failure.empty()) {
        failure = "the " + std::string(kFeet[side]) + " leg cannot reach its foot turned " +
                  FormatFixed(RadiansToDegrees(foot_heading[side] - yaw), 1) + " deg against the pelvis; raise dip (now " +
                  FormatNumber(p.dip) + " m: the knees must bend a little for the hips to turn over planted feet)";
      }
      pose.rotations[Index(Joint(Index(AnkleJoint(s)) + 1))] = PitchRotation(-pitch);  // toes level
      pose.rotations[Index(HipJoint(s))] = leg.hip;
      pose.rotations[Index(KneeJoint(s))] = leg.knee;
      pose.rotations[Index(AnkleJoint(s))] = leg.ankle;
      if (side != moving || u <= 0.0 || u >= 1.0) {
        contacts |= ContactBit(side == 0 ? Site::kLHeel : Site::kRHeel) | ContactBit(side == 0 ? Site::kLToeTip : Site::kRToeTip);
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
      failure = "frame " + std::to_string(f) + " needs " + *violation;
    }
  }
  if (!failure.empty()) return Infeasible(failure);
  clip.keyframes.push_back({total_frames, "stand", 0});
  clip.motions.push_back(std::move(record));
  return clip;
}

}  // namespace imhap
