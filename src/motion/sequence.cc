#include "imhap/motion/sequence.h"

#include <algorithm>

#include "imhap/core/format.h"

namespace imhap {
namespace {

// the motion that takes `from` to `to`, for messages
std::string Bridge(Posture from, Posture to) {
  for (const MotionInfo& m : Motions()) {
    if (m.start == from && m.end == to) return "'" + std::string(m.name) + "'";
  }
  return "a motion from " + std::string(PostureName(from)) + " to " + std::string(PostureName(to));
}

}  // namespace

Expected<Clip> GenerateSequence(const Skeleton& skeleton, std::span<const SequenceStep> steps,
                                const GenerateOptions& options) {
  if (steps.empty()) return MakeError(ErrorCode::kInvalidArgument, "the sequence has no motions");
  std::vector<Clip> parts;
  parts.reserve(steps.size());
  const MotionInfo* previous = nullptr;
  // the latest value of every parameter any earlier step used, as text: a motion's carried
  // parameters come from the last motion that had them
  std::vector<ParamSetting> carried;
  for (const SequenceStep& step : steps) {
    const MotionInfo* motion = FindMotion(step.motion);
    if (motion == nullptr) {
      std::string names;
      for (const MotionInfo& m : Motions()) names += (names.empty() ? "" : ", ") + std::string(m.name);
      return MakeError(ErrorCode::kNotFound, step.where + ": unknown motion '" + step.motion + "' (motions: " + names + ")");
    }
    if (previous != nullptr && previous->end != motion->start) {
      return MakeError(ErrorCode::kInfeasible,
                       step.where + ": '" + step.motion + "' starts " + std::string(PostureName(motion->start)) +
                           " but '" + std::string(previous->name) + "' before it ends " +
                           std::string(PostureName(previous->end)) + "; insert " +
                           Bridge(previous->end, motion->start) + " between them");
    }
    // carried parameters first, so that the step's own settings override them
    std::vector<ParamSetting> settings;
    for (std::string_view name : motion->carried) {
      const bool given = std::any_of(step.settings.begin(), step.settings.end(),
                                     [&](const ParamSetting& s) { return s.name == name; });
      auto from = std::find_if(carried.begin(), carried.end(), [&](const ParamSetting& s) { return s.name == name; });
      if (!given && from != carried.end()) settings.push_back(*from);
    }
    settings.insert(settings.end(), step.settings.begin(), step.settings.end());
    auto values = ResolveParams(motion->name, motion->params, settings);
    if (!values) return MakeError(values.error().code, step.where + ": " + values.error().message);
    auto part = motion->generate(skeleton, *values, options);
    if (!part) return MakeError(part.error().code, step.where + ": " + part.error().message);
    parts.push_back(std::move(*part));
    previous = motion;
    for (std::size_t i = 0; i < motion->params.size(); ++i) {
      const ParamSpec& spec = motion->params[i];
      const std::string text = spec.kind == ParamKind::kNumber || spec.kind == ParamKind::kInteger
                                   ? FormatExact((*values)[i])
                                   : FormatParamValue(spec, (*values)[i]);
      auto it = std::find_if(carried.begin(), carried.end(), [&](const ParamSetting& s) { return s.name == spec.name; });
      if (it != carried.end()) {
        it->value = text;
      } else {
        carried.push_back({std::string(spec.name), text});
      }
    }
  }
  // join them: one allocation for all the frames
  std::size_t frames = 0;
  for (const Clip& part : parts) frames += part.frames.size() - 1;
  Clip clip = std::move(parts.front());
  clip.frames.reserve(frames + 1);
  for (std::size_t i = 1; i < parts.size(); ++i) {
    if (Status joined = AppendClip(&clip, parts[i]); !joined) {
      return MakeError(joined.error().code, steps[i].where + ": " + joined.error().message);
    }
  }
  return clip;
}

}  // namespace imhap
