#include "imhap/motion/motion.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "imhap/core/format.h"
#include "imhap/motion/crouch_walk.h"
#include "imhap/motion/squat.h"
#include "imhap/motion/stand_up.h"
#include "imhap/motion/turn.h"
#include "imhap/motion/walk.h"

namespace imhap {
namespace {

Expected<Clip> StandUp(const Skeleton& s, std::span<const double> v, const GenerateOptions& o) {
  return GenerateStandUp(s, StandUpParams::FromValues(v), o);
}
Expected<Clip> SitDown(const Skeleton& s, std::span<const double> v, const GenerateOptions& o) {
  return GenerateSitDown(s, StandUpParams::FromValues(v), o);
}
Expected<Clip> Squat(const Skeleton& s, std::span<const double> v, const GenerateOptions& o) {
  return GenerateSquat(s, SquatParams::FromValues(v), o);
}
Expected<Clip> Walk(const Skeleton& s, std::span<const double> v, const GenerateOptions& o) {
  return GenerateWalkFromValues(s, v, o);
}
Expected<Clip> CrouchWalk(const Skeleton& s, std::span<const double> v, const GenerateOptions& o) {
  return GenerateCrouchWalk(s, CrouchWalkParams::FromValues(v), o);
}
Expected<Clip> Turn(const Skeleton& s, std::span<const double> v, const GenerateOptions& o) {
  return GenerateTurn(s, TurnParams::FromValues(v), o);
}
Expected<Clip> CrouchTurn(const Skeleton& s, std::span<const double> v, const GenerateOptions& o) {
  return GenerateCrouchTurn(s, CrouchTurnParams::FromValues(v), o);
}
Expected<Clip> Rise(const Skeleton& s, std::span<const double> v, const GenerateOptions& o) {
  return GenerateRise(s, SquatParams::FromValues(v), o);
}

constexpr std::string_view kChairState[] = {"chair_height", "sitting_depth", "shank_angle", "pelvis_advance",
                                            "k2_com_target", "k3_com_target", "arm_raise"};
constexpr std::string_view kSquatState[] = {"hip_height", "ankle_dorsiflexion", "arm_flexion"};

const MotionInfo kMotions[] = {
    {"stand-up", "stand up from a chair (paper 4.1)",
     "K1 seated; K2 trunk forward until the CoM is over the heel; K3 pelvis forward and up until the "
     "CoM is over the toe; K4 standing",
     StandUpParams::Specs(), &StandUp, Posture::kSeated, Posture::kStanding, kChairState, &AdaptStandUpDefaults},
    {"sit-down", "sit down on a chair: stand-up reversed frame for frame",
     "stand-up's keyframes in reverse order: K4 standing ... K1 seated", StandUpParams::Specs(), &SitDown,
     Posture::kStanding, Posture::kSeated, kChairState, &AdaptStandUpDefaults},
    {"squat", "squat down to a hip height, arms forward for balance (paper 4.2)",
     "K1 standing; K2 hips at hip_height, trunk and arms solved so the CoM stays over the feet",
     SquatParams::Specs(), &Squat, Posture::kStanding, Posture::kSquatting, kSquatState},
    {"rise", "rise from a squat: squat reversed frame for frame",
     "squat's keyframes in reverse order: K2 squatting, K1 standing", SquatParams::Specs(), &Rise,
     Posture::kSquatting, Posture::kStanding, kSquatState},
    {"walk", "walk a number of steps along the heading, from standing to standing (natural gait; style=paper: paper 4.3)",
     "natural: gait events per foot as keyframes over the cycle, HS heel strike, HO heel off, TO toe off (phases "
     "LR loading response, MSt mid-stance, TSt terminal stance); paper: per step K1 swing heel at step_height, stance "
     "leg at forward_angle; K2 heel strike, the legs an isosceles triangle on the heel prints with base step_length; "
     "K3 toe off, front leg at backward_angle",
     WalkSpecs(), &Walk, Posture::kStanding, Posture::kStanding, {}},
    {"crouch-walk", "walk crouched at a squat's depth, from the squat to the squat (paper 4.4)",
     "one keyframe per step: the feet step_length apart, the hips at hip_height over their midpoint "
     "(the squat's offset); hips and swinging foot on cubic Bezier curves",
     CrouchWalkParams::Specs(), &CrouchWalk, Posture::kSquatting, Posture::kSquatting, kSquatState},
    {"turn", "turn on the spot by an angle, stepping (beyond the paper)",
     "per pair of steps the lead foot turns about the point between the feet, then the other; the pelvis "
     "faces between them",
     TurnParams::Specs(), &Turn, Posture::kStanding, Posture::kStanding, {}},
    {"crouch-turn", "turn on the spot while crouched, stepping (beyond the paper)",
     "squat at both ends (the squat's bottom, then turned by angle); per pair of steps the lead foot turns "
     "about the point between the feet, then the other; the crouched body turns with the mean of their headings",
     CrouchTurnParams::Specs(), &CrouchTurn, Posture::kSquatting, Posture::kSquatting, kSquatState},
};

}  // namespace

std::span<const MotionInfo> Motions() { return kMotions; }

std::string_view PostureName(Posture posture) {
  switch (posture) {
    case Posture::kSeated:
      return "seated";
    case Posture::kStanding:
      return "standing";
    case Posture::kSquatting:
      return "squatting";
  }
  return "?";
}

const MotionInfo* FindMotion(std::string_view name) {
  for (const MotionInfo& m : kMotions) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

Error UnknownMotion(std::string_view name) {
  std::string names;
  for (const MotionInfo& m : kMotions) names += (names.empty() ? "" : ", ") + std::string(m.name);
  return MakeError(ErrorCode::kNotFound, "unknown motion '" + std::string(name) + "' (motions: " + names + ")");
}

Status CheckFps(const GenerateOptions& options) {
  if (!std::isfinite(options.fps) || options.fps < kMinFps || options.fps > kMaxFps) {
    // (FormatExact: 1000.0001 must not read 1000)
    return MakeError(ErrorCode::kOutOfRange, "fps = " + FormatExact(options.fps) + " is outside [" +
                                                 FormatNumber(kMinFps) + ", " + FormatNumber(kMaxFps) + "]");
  }
  return Status::Ok();
}

Status CheckFrameBudget(std::string_view motion, std::int64_t frames, const GenerateOptions& options,
                        std::string_view shorter) {
  if (options.max_frames <= 0 || frames <= options.max_frames) return Status::Ok();
  // the frame rate at which it would fit (the frames grow about linearly with the fps)
  const double fitting_fps = std::floor(options.fps * double(options.max_frames) / double(frames));
  std::string how = std::string(shorter);
  if (fitting_fps >= kMinFps) how += (how.empty() ? "" : ", or ") + std::string("an fps of at most about ") + FormatNumber(fitting_fps);
  return MakeError(ErrorCode::kLimit, std::string(motion) + ": " + std::to_string(frames) + " frames (" +
                                          FormatNumber(double(frames - 1) / options.fps) + " s at " +
                                          FormatExact(options.fps) + " fps) are over the budget of " +
                                          std::to_string(options.max_frames) + " frames per clip; to fit, ask for " +
                                          (how.empty() ? std::string("a shorter motion") : how));
}

Expected<std::vector<double>> ResolveMotionParams(const MotionInfo& motion, std::span<const ParamSetting> settings,
                                                  std::span<const std::string> not_given, std::string* note) {
  auto values = ResolveParams(motion.name, motion.params, settings);
  if (!values || motion.adapt_defaults == nullptr) return values;
  // (a std::vector<bool> has no contiguous bools for the span)
  const std::size_t count = motion.params.size();
  std::unique_ptr<bool[]> given(new bool[count]);
  for (std::size_t i = 0; i < count; ++i) {
    const std::string_view name = motion.params[i].name;
    const bool set = std::any_of(settings.begin(), settings.end(), [&](const ParamSetting& s) { return s.name == name; });
    const bool defaulted = std::find(not_given.begin(), not_given.end(), name) != not_given.end();
    given[i] = set && !defaulted;
  }
  std::string adapted = motion.adapt_defaults(*values, std::span<const bool>(given.get(), count));
  if (note != nullptr) *note = std::move(adapted);
  return values;
}

Expected<Clip> GenerateMotion(std::string_view name, const Skeleton& skeleton,
                              std::span<const ParamSetting> settings, const GenerateOptions& options) {
  const MotionInfo* motion = FindMotion(name);
  if (motion == nullptr) return UnknownMotion(name);
  if (Status fps = CheckFps(options); !fps) return fps.error();
  std::string note;
  auto values = ResolveMotionParams(*motion, settings, {}, &note);
  if (!values) return values.error();
  auto clip = motion->generate(skeleton, *values, options);
  if (clip && !note.empty() && !clip->motions.empty()) clip->motions.front().notes.insert(clip->motions.front().notes.begin(), note);
  return clip;
}

}  // namespace imhap
