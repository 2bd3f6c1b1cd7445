#include "imhap/motion/sequence.h"

#include <algorithm>
#include <chrono>

#include "imhap/core/format.h"

namespace imhap {
namespace {

// the shortest chain of motions from posture `from` to `to` (at most two)
std::vector<const MotionInfo*> Bridge(Posture from, Posture to) {
  for (const MotionInfo& m : Motions()) {
    if (m.start == from && m.end == to) return {&m};
  }
  for (const MotionInfo& a : Motions()) {
    if (a.start != from || a.end == from) continue;
    for (const MotionInfo& b : Motions()) {
      if (b.start == a.end && b.end == to) return {&a, &b};
    }
  }
  return {};
}

std::string Names(const std::vector<const MotionInfo*>& chain) {
  std::string text;
  for (const MotionInfo* m : chain) text += (text.empty() ? "'" : " then '") + std::string(m->name) + "'";
  return text;
}

bool Sets(const SequenceStep& step, std::string_view name) {
  return std::any_of(step.settings.begin(), step.settings.end(), [&](const ParamSetting& s) { return s.name == name; });
}

const ParamSpec* FindParam(const MotionInfo& motion, std::string_view name) {
  auto it = std::find_if(motion.params.begin(), motion.params.end(), [&](const ParamSpec& s) { return s.name == name; });
  return it == motion.params.end() ? nullptr : &*it;
}

// the parts, and where each comes from (for messages)
Expected<std::vector<Clip>> Parts(const Skeleton& skeleton, std::span<const SequenceStep> given, const GenerateOptions& options,
                                  const SequenceOptions& sequence_options, std::vector<std::string>* wheres) {
  if (given.empty()) return MakeError(ErrorCode::kInvalidArgument, "the sequence has no motions");
  if (Status fps = CheckFps(options); !fps) return fps.error();
  // resolve the motions, and the transitions to insert
  std::vector<SequenceStep> steps;
  std::vector<std::string> inserted_notes;  // per step: why it was inserted, or empty
  const MotionInfo* previous = nullptr;
  for (const SequenceStep& step : given) {
    const MotionInfo* motion = FindMotion(step.motion);
    if (motion == nullptr) return MakeError(ErrorCode::kNotFound, step.where + ": " + UnknownMotion(step.motion).message);
    if (previous != nullptr && previous->end != motion->start) {
      const std::vector<const MotionInfo*> bridge = Bridge(previous->end, motion->start);
      const std::string between = "'" + step.motion + "' starts " + std::string(PostureName(motion->start)) + " but '" +
                                  std::string(previous->name) + "' before it ends " + std::string(PostureName(previous->end));
      if (!sequence_options.insert_transitions || bridge.empty()) {
        return MakeError(ErrorCode::kInfeasible,
                         step.where + ": " + between + "; insert " +
                             (bridge.empty() ? std::string("a motion between them") : Names(bridge)) + " between them" +
                             (bridge.empty() ? "" : " (or let the sequence insert it: insert_transitions)"));
      }
      for (const MotionInfo* m : bridge) {
        // a motion that goes from standing into a posture (squat, sit-down) takes the posture the
        // next step asks for (a squat the crouch walk's depth); one that comes out of a posture
        // (rise, stand-up) starts from the previous motion's, which it carries anyway
        std::vector<ParamSetting> posture;
        for (const ParamSetting& given_setting : step.settings) {
          if (m->start == Posture::kStanding &&
              std::find(m->carried.begin(), m->carried.end(), given_setting.name) != m->carried.end()) {
            posture.push_back(given_setting);
          }
        }
        steps.push_back({std::string(m->name), posture, step.where + " (inserted " + std::string(m->name) + ")"});
        inserted_notes.push_back("inserted before " + step.where + ": " + between);
      }
    }
    steps.push_back(step);
    inserted_notes.emplace_back();
    previous = motion;
  }

  SequenceBuilder builder(skeleton, options);
  for (std::size_t index = 0; index < steps.size(); ++index) {
    auto part = builder.Add(steps[index], inserted_notes[index]);
    if (!part) return part.error();
  }
  if (sequence_options.part_microseconds != nullptr) {
    const std::vector<double>& times = builder.part_microseconds();
    sequence_options.part_microseconds->insert(sequence_options.part_microseconds->end(), times.begin(), times.end());
  }
  std::vector<Clip> parts = builder.TakeParts();
  for (const SequenceStep& step : steps) wheres->push_back(step.where);
  return parts;
}

// joins placed parts into one clip: one allocation for all the frames
Expected<Clip> JoinParts(std::vector<Clip> parts, std::span<const std::string> wheres) {
  std::size_t frames = 0;
  for (const Clip& part : parts) frames += part.frames.size() - 1;
  Clip clip = std::move(parts.front());
  clip.frames.reserve(frames + 1);
  for (std::size_t i = 1; i < parts.size(); ++i) {
    if (Status joined = AppendClip(&clip, parts[i]); !joined) {
      return MakeError(joined.error().code, wheres[i] + ": " + joined.error().message);
    }
  }
  return clip;
}

}  // namespace

Expected<std::vector<Clip>> GenerateSequenceParts(const Skeleton& skeleton, std::span<const SequenceStep> steps,
                                                  const GenerateOptions& options,
                                                  const SequenceOptions& sequence_options) {
  std::vector<std::string> wheres;
  return Parts(skeleton, steps, options, sequence_options, &wheres);
}

Expected<Clip> GenerateSequence(const Skeleton& skeleton, std::span<const SequenceStep> steps,
                                const GenerateOptions& options, const SequenceOptions& sequence_options) {
  std::vector<std::string> wheres;
  auto generated = Parts(skeleton, steps, options, sequence_options, &wheres);
  if (!generated) return generated.error();
  return JoinParts(std::move(*generated), wheres);
}

SequenceBuilder::SequenceBuilder(const Skeleton& skeleton, const GenerateOptions& options, const Vec3& position,
                                 double heading, bool keep_parts)
    : skeleton_(&skeleton), options_(options), keep_parts_(keep_parts), position_(position), heading_(heading) {}

Expected<const Clip*> SequenceBuilder::Add(const SequenceStep& step, const std::string& note) {
  if (Status fps = CheckFps(options_); !fps) return fps.error();
  const MotionInfo* motion = FindMotion(step.motion);
  if (motion == nullptr) return MakeError(ErrorCode::kNotFound, step.where + ": " + UnknownMotion(step.motion).message);
  if (posture_ && *posture_ != motion->start) {
    return MakeError(ErrorCode::kInfeasible, step.where + ": '" + step.motion + "' starts " +
                                                 std::string(PostureName(motion->start)) + " but the motion before it ends " +
                                                 std::string(PostureName(*posture_)));
  }
  // carried parameters first, so that the step's own settings override them
  std::vector<ParamSetting> settings;
  for (std::string_view name : motion->carried) {
    auto from = std::find_if(carried_.begin(), carried_.end(), [&](const ParamSetting& s) { return s.name == name; });
    if (!Sets(step, name) && from != carried_.end()) settings.push_back(*from);
  }
  // the foot the previous stepping motion left free leads, unless the motion picks its own
  // ("auto": a turn leads with the foot on the side it turns to)
  const ParamSpec* lead = FindParam(*motion, "lead");
  if (lead != nullptr && !Sets(step, "lead") && !next_lead_.empty() &&
      (lead->choices.empty() || lead->choices[std::size_t(lead->default_value)] != "auto")) {
    settings.push_back({"lead", next_lead_});
  }
  if (FindParam(*motion, "easing") != nullptr && !Sets(step, "easing")) settings.push_back({"easing", "ease-in-out"});
  settings.insert(settings.end(), step.settings.begin(), step.settings.end());
  // carried values that were never given (defaults of an earlier motion) may adapt as defaults do
  std::vector<std::string> defaulted;
  for (std::string_view name : motion->carried) {
    if (!Sets(step, name) && std::find(given_.begin(), given_.end(), name) == given_.end()) defaulted.emplace_back(name);
  }
  std::string adapted;
  auto values = ResolveMotionParams(*motion, settings, defaulted, &adapted);
  if (!values) return MakeError(values.error().code, step.where + ": " + values.error().message);
  // the frame budget is the whole clip's: this part gets what the parts before it left (they
  // share their boundary frames)
  GenerateOptions part_options = options_;
  const std::int64_t before = FramesSoFar();
  if (options_.max_frames > 0) part_options.max_frames = std::max<std::int64_t>(1, options_.max_frames - before + (before > 0));
  const auto start = std::chrono::steady_clock::now();
  auto part = motion->generate(*skeleton_, *values, part_options);
  const double microseconds = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  if (!part) {
    std::string message = step.where + ": " + part.error().message;
    if (part.error().code == ErrorCode::kLimit && before > 0) {
      message += " (the sequence's budget is " + std::to_string(options_.max_frames) + " frames, and the motions before this one take " +
                 std::to_string(before) + ")";
    }
    return MakeError(part.error().code, message);
  }
  microseconds_.push_back(microseconds);
  if (!adapted.empty()) part->motions.front().notes.insert(part->motions.front().notes.begin(), adapted);
  if (!note.empty()) part->motions.front().notes.push_back(note);
  for (const ParamSetting& s : step.settings) {
    if (std::find(given_.begin(), given_.end(), s.name) == given_.end()) given_.push_back(s.name);
  }
  if (keep_parts_) {
    PlaceClip(&*part, position_, heading_);
  } else {
    // placed as it is joined; the part keeps its own frames and gets its placed records
    if (Status joined = AppendClip(&joined_, *part, 1e-3, position_, heading_); !joined) {
      return MakeError(joined.error().code, step.where + ": " + joined.error().message);
    }
    PlaceRecords(&*part, position_, heading_);
  }
  position_ = part->motions.back().end_position;
  heading_ = part->motions.back().end_heading;
  if (!part->motions.back().next_lead.empty()) next_lead_ = part->motions.back().next_lead;
  posture_ = motion->end;
  for (std::size_t i = 0; i < motion->params.size(); ++i) {
    const ParamSpec& spec = motion->params[i];
    const std::string text = spec.kind == ParamKind::kNumber || spec.kind == ParamKind::kInteger
                                 ? FormatExact((*values)[i])
                                 : FormatParamValue(spec, (*values)[i]);
    auto it = std::find_if(carried_.begin(), carried_.end(), [&](const ParamSetting& s) { return s.name == spec.name; });
    if (it != carried_.end()) {
      it->value = text;
    } else {
      carried_.push_back({std::string(spec.name), text});
    }
  }
  if (!keep_parts_) parts_.clear();
  parts_.push_back(std::move(*part));
  wheres_.push_back(step.where);
  return &parts_.back();
}

std::int64_t SequenceBuilder::FramesSoFar() const {
  if (!keep_parts_) return std::int64_t(joined_.frames.size());
  std::int64_t frames = 0;
  for (const Clip& part : parts_) frames += std::int64_t(part.frames.size());
  return parts_.empty() ? 0 : frames - std::int64_t(parts_.size() - 1);
}

Expected<Clip> SequenceBuilder::Join() {
  if (!keep_parts_) {
    if (joined_.frames.empty()) return MakeError(ErrorCode::kInvalidArgument, "the sequence has no motions");
    parts_.clear();
    wheres_.clear();
    return std::move(joined_);
  }
  if (parts_.empty()) return MakeError(ErrorCode::kInvalidArgument, "the sequence has no motions");
  auto joined = JoinParts(std::move(parts_), wheres_);
  parts_.clear();
  wheres_.clear();
  return joined;
}

}  // namespace imhap
