// The motion library: every generator by name, with its parameter specs.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "imhap/core/clip.h"
#include "imhap/motion/params.h"

namespace imhap {

struct GenerateOptions {
  double fps = 60.0;  // frames per second, [1, 1000]
  // when a motion's geometry is impossible, scan for the range of the parameter that would work
  // and name it in the error (costs many generations; a planner trying values turns it off)
  bool suggest_ranges = true;
  // the most frames one generated clip may hold (0 = no limit): a motion or sequence that would
  // need more fails with ErrorCode::kLimit, naming the budget, before it allocates the frames
  std::int64_t max_frames = 0;
};
inline constexpr double kMinFps = 1.0, kMaxFps = 1000.0;

// The posture a motion starts or ends in; consecutive motions of a sequence must agree.
enum class Posture { kSeated, kStanding, kSquatting };
std::string_view PostureName(Posture posture);  // "seated", "standing", "squatting"

// A motion generator (the paper's local planner) and what it takes.
struct MotionInfo {
  std::string_view name;         // "stand-up"
  std::string_view summary;      // one line
  std::string_view keyframes;    // how its keyframes are defined
  std::span<const ParamSpec> params;
  // values in spec order, as ResolveParams returns them
  Expected<Clip> (*generate)(const Skeleton& skeleton, std::span<const double> values,
                             const GenerateOptions& options);
  Posture start, end;
  // parameters that describe a posture shared with other motions (the chair, the squat's
  // depth): in a sequence they carry over from the last earlier motion that had them, unless the
  // step sets them, so that sit-down reverses the stand-up before it and rise starts from the
  // squat's depth
  std::span<const std::string_view> carried;
  // lets parameters the user did not set adapt to the ones set (a default that would not fit
  // them otherwise): `given[i]` says whether values[i] was set; returns a note for the clip when
  // it changed a value, else empty. nullptr: the defaults are used as they are.
  std::string (*adapt_defaults)(std::span<double> values, std::span<const bool> given) = nullptr;
};

// Every motion: stand-up, sit-down, squat, rise, walk, crouch-walk, turn, crouch-turn.
std::span<const MotionInfo> Motions();

// nullptr when unknown.
const MotionInfo* FindMotion(std::string_view name);

// The error for an unknown motion, listing the known ones.
Error UnknownMotion(std::string_view name);

// Fails when options.fps is outside [kMinFps, kMaxFps] (or not a number).
Status CheckFps(const GenerateOptions& options);

// Fails with ErrorCode::kLimit when a clip of `frames` frames is over options.max_frames (0: no
// limit), naming the budget, the frames needed and how to get under it (`shorter`, e.g. "fewer
// steps", or a lower fps). Generators call it before they allocate their frames.
Status CheckFrameBudget(std::string_view motion, std::int64_t frames, const GenerateOptions& options,
                        std::string_view shorter);

// Resolves `settings` against the motion's specs (ResolveParams) and lets the parameters they do
// not set adapt (MotionInfo::adapt_defaults); the names in `not_given` count as not set even when
// `settings` has them (a sequence's carried values that were defaults). `note` receives the
// adaptation's note, if any.
Expected<std::vector<double>> ResolveMotionParams(const MotionInfo& motion, std::span<const ParamSetting> settings,
                                                  std::span<const std::string> not_given = {},
                                                  std::string* note = nullptr);

// Looks up `name`, resolves `settings` against its specs and generates the clip. Fails on an
// unknown motion (listing the known ones), a bad setting, a bad fps, or impossible geometry.
Expected<Clip> GenerateMotion(std::string_view name, const Skeleton& skeleton,
                              std::span<const ParamSetting> settings, const GenerateOptions& options);

}  // namespace imhap
