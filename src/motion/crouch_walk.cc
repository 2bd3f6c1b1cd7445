#include "imhap/motion/crouch_walk.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "gait.h"
#include "imhap/core/curves.h"
#include "imhap/core/format.h"
#include "imhap/motion/squat.h"

namespace imhap {
namespace {

using detail::FootGeometry;
using detail::FootPose;
using detail::SagittalRig;
using detail::SymmetricPose;

constexpr std::string_view kFeet[] = {"left", "right"};

constexpr ParamSpec kSpecs[] = {
    {"steps", ParamKind::kInteger, "", 4, 1, 200, "steps forward; a closing half step then brings the feet together"},
    {"step_length", ParamKind::kNumber, "m", 0.40, 0.05, 1.2, "footprint to the other foot's footprint at the keyframe"},
    {"hip_height", ParamKind::kNumber, "m", 0.55, 0.10, 1.5, "hip joint centres above the floor: the squat's depth"},
    {"ankle_dorsiflexion", ParamKind::kNumber, "deg", 20.0, 0.0, 20.0,
     "the squat's knees-forward angle; a stance foot's heel rises rather than bend the ankle further"},
    {"arm_flexion", ParamKind::kNumber, "deg", 90.0, 0.0, 180.0, "the squat's arms, raised forward"},
    {"foot_lift", ParamKind::kNumber, "m", 0.05, 0.005, 0.4, "how high the swinging foot's ball rises"},
    {"foot_shape", ParamKind::kNumber, "", 0.25, 0.0, 0.5,
     "the swing curve's inner control points, as a fraction of the swing: 0 lifts straight up and sets straight down, 0.5 a flat arc"},
    {"hip_bob", ParamKind::kNumber, "m", 0.01, 0.0, 0.1, "how much the hips rise in the middle of each step"},
    {"cadence", ParamKind::kNumber, "steps/min", 90.0, 20.0, 200.0, "steps per minute"},
    {"lead", ParamKind::kChoice, "", 0.0, 0.0, 1.0, "the foot that steps first", kFeet},
};

Error Infeasible(std::string message) { return MakeError(ErrorCode::kInfeasible, "crouch-walk: " + std::move(message)); }

struct Step {
  std::string phase;
  int frames = 1;
  int swing = 0;
  double from = 0.0, to = 0.0;  // the swinging foot's footprints (ankle z)
  double stance = 0.0;          // the stance foot's footprint
  double hip_from = 0.0, hip_to = 0.0;
  std::string keyframe;
};

Expected<Clip> Generate(const Skeleton& skeleton, const CrouchWalkParams& p, const GenerateOptions& options) {
  const std::vector<double> values = p.ToValues();
  if (Status ranges = CheckRanges("crouch-walk", kSpecs, values); !ranges) return ranges.error();
  if (Status limbs = detail::CheckSymmetricLimbs(skeleton, "crouch-walk"); !limbs) return limbs.error();
  const SagittalRig rig(skeleton);
  const FootGeometry foot(skeleton);
  SquatParams squat;
  squat.hip_height = p.hip_height;
  squat.ankle_dorsiflexion = p.ankle_dorsiflexion;
  squat.arm_flexion = p.arm_flexion;
  auto bottom = detail::SquatBottom(rig, squat, options.suggest_ranges);
  if (!bottom) {
    std::string message = bottom.error().message;
    if (message.rfind("squat: ", 0) == 0) message = message.substr(7);
    return Infeasible("the crouch is the squat's bottom, and " + message);
  }
  const SymmetricPose& crouch = *bottom;
  const double S = p.step_length;
  const double z0 = rig.ankle_rest.x();
  const double behind = z0 - crouch.hip.x();  // the hips' place behind the feet's midpoint
  const double step_time = 60.0 / p.cadence;
  // stance feet roll over the ball once the ankle reaches the squat's limit (exactly: the squat may
  // end there); swinging feet, whose limit is met by iteration, keep a hair inside it
  const double max_dorsiflexion = DegreesToRadians(p.ankle_dorsiflexion);
  const double swing_dorsiflexion = DegreesToRadians(std::max(0.0, p.ankle_dorsiflexion - 0.05));
  const int lead = p.lead, trail = 1 - lead;

  std::vector<Step> steps;
  auto print = [&](int k) { return z0 + k * S; };
  for (int k = 1; k <= p.steps + 1; ++k) {
    Step s;
    const bool first = k == 1, closing = k == p.steps + 1;
    s.swing = k % 2 == 1 ? lead : trail;
    s.from = first ? z0 : print(k - 2);
    s.to = closing ? print(k - 1) : print(k);
    s.stance = first ? z0 : print(k - 1);
    // the feet's midpoint before and after
    const double mid_from = first ? z0 : 0.5 * (print(k - 2) + print(k - 1));
    const double mid_to = closing ? print(k - 1) : 0.5 * (print(k - 1) + print(k));
    s.hip_from = mid_from - behind;
    s.hip_to = mid_to - behind;
    s.phase = first ? "start" : closing ? "close" : "step";
    // the half steps at both ends take a whole step's time: the hips ease in from rest (out to
    // rest) and reach the steps' constant speed where they meet them
    s.frames = FrameIntervals(step_time, options.fps);
    if (s.frames < 2) {
      return MakeError(ErrorCode::kOutOfRange, "crouch-walk: cadence = " + FormatNumber(p.cadence) + " steps/min at " +
                                                   FormatNumber(options.fps) + " fps gives " + std::to_string(s.frames) +
                                                   " frame interval a step; a step needs at least 2 (the foot must leave the floor)");
    }
    s.keyframe = closing ? "squat" : "K";
    steps.push_back(s);
  }

  Clip clip;
  clip.fps = options.fps;
  clip.skeleton = skeleton;
  int total = 0;
  for (const Step& s : steps) total += s.frames;
  if (Status budget = CheckFrameBudget("crouch-walk", total + 1, options, "fewer steps, a higher cadence"); !budget) {
    return budget.error();
  }
  clip.frames.reserve(total + 1);
  MotionRecord record;
  record.motion = "crouch-walk";
  record.parameters = RecordParameters(kSpecs, values);
  record.phases = {"start", "step", "close"};
  record.first_frame = 0;
  record.last_frame = total;
  record.end_position = Vec3(0.0, 0.0, p.steps * S);
  record.next_lead = std::string(kFeet[steps.back().swing == lead ? trail : lead]);
  clip.keyframes.push_back({0, "squat", 0});

  const double head = -std::clamp(0.5 * crouch.trunk(), -DegreesToRadians(40.0), DegreesToRadians(40.0));
  FootPose feet[2] = {detail::FootFlat(foot, z0), detail::FootFlat(foot, z0)};
  {
    // the first frame: the squat's bottom, both feet flat
    SagittalPose first;
    detail::BuildSagittal(rig, crouch, &first);
    ClipFrame& start = clip.frames.emplace_back();
    start.com = SagittalForwardKinematics(skeleton, first, 0.0, 0.0, &start.pose, &start.model);
    start.contacts = detail::FeetFlatContacts();
  }
  std::string failure, rom_failure;
  struct Tracks {
    std::string phase;
    int frames;
    double dz, swing_dz, ball_y;
    std::vector<Vec2> hip, ball;
  };
  std::vector<Tracks> tracks;
  int frame_index = 0;
  double time = 0.0;
  // steps 3 .. n repeat step 2 mirrored and moved on
  const bool mirror = detail::IsMirrorSymmetric(skeleton);
  for (std::size_t si = 0; si < steps.size(); ++si) {
    const Step& s = steps[si];
    const int stance = 1 - s.swing;
    if (mirror && si >= 2 && si + 1 < steps.size()) {
      const std::size_t first = clip.frames.size() - s.frames;
      for (int i = 0; i < s.frames; ++i) {
        // (both references taken after the new frame is in place: safe if the vector grows)
        clip.frames.emplace_back();
        detail::MirrorFrame(clip.frames[first + i], S, s.frames / options.fps, &clip.frames.back());
      }
      // the feet where this step leaves them: the swing foot down, the stance foot as planted
      feet[s.swing] = detail::FootFlat(foot, s.to);
      TwoLinkSolution unused;
      feet[stance] = detail::PlantOnPrint(rig, foot, s.stance, Vec2(s.hip_to, crouch.hip.y()), max_dorsiflexion, &unused);
      frame_index += s.frames;
      time += s.frames / options.fps;
      clip.keyframes.push_back({frame_index, s.keyframe, 0});
      continue;
    }
    const double y = crouch.hip.y();
    const double k = 4.0 / 3.0;
    const double dz = s.hip_to - s.hip_from;
    // the swinging foot leaves from its stance pose (heel maybe up) and lands flat
    const FootPose lift_off = feet[s.swing];
    const Vec2 ball0 = detail::BallOf(foot, lift_off);
    const Vec2 ball1 = Vec2(s.to, foot.ankle_height) + foot.ball;
    const double swing_dz = ball1.x() - ball0.x();
    // the hips' and the ball's points at every frame of the step, relative to where they start:
    // the same for every step of a kind, so they are found along the curves once
    auto known = std::find_if(tracks.begin(), tracks.end(), [&](const Tracks& t) {
      return t.phase == s.phase && t.frames == s.frames && std::abs(t.dz - dz) < 1e-12 &&
             std::abs(t.swing_dz - swing_dz) < 1e-12 && std::abs(t.ball_y - ball0.y()) < 1e-12;
    });
    if (known == tracks.end()) {
      Tracks t{s.phase, s.frames, dz, swing_dz, ball0.y(), {}, {}};
      const CubicBezier hip_curve(Vec3(0, y, 0), Vec3(0, y + k * p.hip_bob, dz / 3.0), Vec3(0, y + k * p.hip_bob, 2.0 * dz / 3.0),
                                  Vec3(0, y, dz));
      const double lift = k * p.foot_lift;
      const CubicBezier foot_curve(Vec3(0, ball0.y(), 0), Vec3(0, ball0.y() + lift, p.foot_shape * swing_dz),
                                   Vec3(0, ball1.y() + lift, swing_dz - p.foot_shape * swing_dz), Vec3(0, ball1.y(), swing_dz));
      for (int i = 0; i <= s.frames; ++i) {
        const double u = double(i) / s.frames;
        const double along = s.phase == "start" ? u * u : s.phase == "close" ? 1.0 - (1.0 - u) * (1.0 - u) : u;
        const Vec3 h = hip_curve.EvaluateAtFraction(along);
        const Vec3 b = foot_curve.EvaluateAtFraction(Ease(Easing::kEaseInOut, u));
        t.hip.emplace_back(h.z(), h.y());
        t.ball.emplace_back(b.z(), b.y());
      }
      tracks.push_back(std::move(t));
      known = tracks.end() - 1;
    }
    const int phase_id = s.phase == "start" ? 0 : s.phase == "step" ? 1 : 2;
    for (int i = 1; i <= s.frames; ++i) {
      const double u = double(i) / s.frames;
      const Vec2 hip = known->hip[i] + Vec2(s.hip_from, 0.0);
      TwoLinkSolution legs[2];
      feet[stance] = detail::PlantOnPrint(rig, foot, s.stance, hip, max_dorsiflexion, &legs[stance]);
      const double e = Ease(Easing::kEaseInOut, u);
      const Vec2 ball = known->ball[i] + Vec2(ball0.x(), 0.0);
      FootPose& sw = feet[s.swing];
      sw.pitch = lift_off.pitch * (1.0 - e);
      sw.toe_pitch = 0.0;
      sw.ankle = ball - detail::RotatePitch(foot.ball, sw.pitch);
      sw.contacts = i == s.frames ? detail::kHeelDown | detail::kToeDown : 0u;
      if (i == s.frames) sw = detail::FootFlat(foot, s.to);  // exactly on its footprint
      // the foot hangs from the shank: where the ankle would bend up beyond its limit the foot
      // tips down about its ball, which stays on its curve
      legs[s.swing] = SolveTwoLink(hip, sw.ankle, rig.thigh, rig.shank, true);
      if (i < s.frames && legs[s.swing].lower_pitch - sw.pitch > swing_dorsiflexion) {
        detail::HoldAnkle(rig, ball, foot.ball, hip, swing_dorsiflexion, &sw, &legs[s.swing]);
        sw.toe_pitch = 0.0;
      }
      // the trunk keeps the squat's lean, but where a thigh swinging forward would flex its hip
      // beyond the limit the pelvis tilts less and the lumbar spine takes the rest
      const double tilt = std::min(crouch.pelvis_tilt, DegreesToRadians(detail::kHipFlexionLimit) +
                                                           std::min(legs[0].upper_pitch, legs[1].upper_pitch));
      const double lumbar = crouch.trunk() - tilt;
      if (lumbar > DegreesToRadians(detail::kLumbarFlexionLimit) && failure.empty()) {
        failure = "at hip_height " + FormatNumber(p.hip_height) + " m a leg swinging forward needs the hips flexed beyond " +
                  FormatNumber(detail::kHipFlexionLimit) + " deg with the trunk's lean (the pelvis cannot tilt back further)";
      }
      SagittalPose sagittal;
      const Vec2 root = hip - detail::RotatePitch(rig.root_to_hip, tilt);
      sagittal.root_forward = root.x();
      sagittal.root_height = root.y();
      auto& pitch = sagittal.pitch;
      pitch[Index(Joint::kHumanoidRoot)] = tilt;
      pitch[Index(Joint::kVl5)] = lumbar;
      pitch[Index(Joint::kSkullbase)] = head;
      std::uint32_t contacts = 0;
      for (int side = 0; side < 2; ++side) {
        if (!legs[side].reached && failure.empty()) {
          failure = "the " + std::string(kFeet[side]) + " leg cannot reach its foot in the " + s.phase +
                    " step (hip_height " + FormatNumber(p.hip_height) + " m, step_length " + FormatNumber(S) + " m)";
        }
        const detail::LegPitches leg = detail::LegFrom(legs[side], feet[side], tilt);
        const int j = Index(side == 0 ? Joint::kLHip : Joint::kRHip);
        pitch[j] = leg.hip;
        pitch[j + 1] = leg.knee;
        pitch[j + 2] = leg.ankle;
        pitch[j + 3] = leg.toe;
        contacts |= detail::SiteContacts(side, feet[side]);
        const int a = Index(side == 0 ? Joint::kLShoulder : Joint::kRShoulder);
        pitch[a] = crouch.shoulder;
        pitch[a + 1] = crouch.elbow;
      }
      ClipFrame& frame = clip.frames.emplace_back();
      frame.com = SagittalForwardKinematics(skeleton, sagittal, 0.0, 0.0, &frame.pose, &frame.model);
      frame.time = time + i / options.fps;
      frame.contacts = contacts;
      frame.phase = phase_id;
      // range of motion, at every frame computed (the mirrored steps repeat them)
      if (rom_failure.empty()) {
        if (auto violation = detail::RomViolationOf(sagittal)) {
          rom_failure = "frame " + std::to_string(clip.frames.size() - 1) + " (" + s.phase + ") needs " + *violation;
        }
      }
    }
    frame_index += s.frames;
    time += s.frames / options.fps;
    clip.keyframes.push_back({frame_index, s.keyframe, 0});
  }
  if (!failure.empty()) return Infeasible(failure);
  if (!rom_failure.empty()) {
    return Infeasible(rom_failure + " with step_length " + FormatNumber(S) + " m at hip_height " + FormatNumber(p.hip_height) + " m");
  }
  clip.motions.push_back(std::move(record));
  return clip;
}

// the step lengths that work with the other parameters as given, for messages (1 cm steps)
std::string StepLengthRange(const Skeleton& skeleton, CrouchWalkParams p, const GenerateOptions& options) {
  p.steps = 2;
  const double step_length = p.step_length;
  const detail::ScannedRange r = detail::ScanRange(0.05, 1.2, 0.01, [&](double s) {
    p.step_length = s;
    return bool(Generate(skeleton, p, options));
  });
  if (r.lo < 0.0) {
    // then say which depths work with this step length
    p.step_length = step_length;
    const double standing = SagittalRig(skeleton).hip_standing_height;
    const detail::ScannedRange h = detail::ScanRange(0.10, standing - 0.01 - 1e-6, 0.01, [&](double height) {
      p.hip_height = height;
      return bool(Generate(skeleton, p, options));
    });
    if (h.lo < 0.0) return "no step_length works at this hip_height, and no hip_height with this step_length";
    return "no step_length works at this hip_height; with step_length " + FormatNumber(step_length) +
           " m hip_height works between " + FormatFixed(h.lo, 2) + " and " + FormatFixed(h.hi, 2) + " m";
  }
  return std::string("at this hip_height step_length ") + (r.gaps ? "works at some lengths between [" : "works within [") +
         FormatFixed(r.lo, 2) + ", " + FormatFixed(r.hi, 2) + "] m with the other parameters as given";
}

}  // namespace

std::span<const ParamSpec> CrouchWalkParams::Specs() { return kSpecs; }

CrouchWalkParams CrouchWalkParams::FromValues(std::span<const double> v) {
  CrouchWalkParams p;
  p.steps = int(v[0]);
  p.step_length = v[1];
  p.hip_height = v[2];
  p.ankle_dorsiflexion = v[3];
  p.arm_flexion = v[4];
  p.foot_lift = v[5];
  p.foot_shape = v[6];
  p.hip_bob = v[7];
  p.cadence = v[8];
  p.lead = int(v[9]);
  return p;
}

std::vector<double> CrouchWalkParams::ToValues() const {
  return {double(steps), step_length, hip_height, ankle_dorsiflexion, arm_flexion, foot_lift, foot_shape,
          hip_bob, cadence, double(lead)};
}

Expected<Clip> GenerateCrouchWalk(const Skeleton& skeleton, const CrouchWalkParams& p, const GenerateOptions& options) {
  auto clip = Generate(skeleton, p, options);
  if (!clip && clip.error().code == ErrorCode::kInfeasible &&
      clip.error().message.find("the squat's bottom") == std::string::npos &&
      clip.error().message.find("differ") == std::string::npos && options.suggest_ranges) {
    Error e = clip.error();
    e.message += "; " + StepLengthRange(skeleton, p, options);
    return e;
  }
  return clip;
}

}  // namespace imhap
