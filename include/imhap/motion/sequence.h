// Sequences: several motions chained into one continuous clip.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "imhap/motion/motion.h"

namespace imhap {

// One step of a sequence: a motion and the settings given for it.
struct SequenceStep {
  std::string motion;
  std::vector<ParamSetting> settings;
  std::string where;  // names the step in messages, e.g. "sequence[2]" or "file.json: line 4"
};

struct SequenceOptions {
  // where a motion's start posture does not follow the previous motion's end (crouch-walk after
  // a walk), insert the motions that bridge them (squat) with their defaults and carried
  // parameters, and say so in their notes; otherwise such a sequence is rejected naming them
  bool insert_transitions = false;
  // when set, receives each motion's generation time in microseconds (for reports; clips never
  // hold times, so that output files are deterministic)
  std::vector<double>* part_microseconds = nullptr;
};

// Generates the steps in order and joins them into one clip: each motion starts exactly where
// the previous one ended, placed on the floor where it left the character (position and
// heading, MotionRecord::end_position and end_heading) and leading with the foot it left free
// (MotionRecord::next_lead, for motions with a `lead` parameter the step does not set).
// Parameters a motion carries (MotionInfo::carried) come from the last earlier step whose motion
// had them, when this step does not set them. Motions with an `easing` parameter the step does
// not set use ease-in-out, so that they start and end at rest and the joins are smooth (set
// easing=linear for the paper's timing). Fails naming the step: an unknown motion, a bad
// setting, a posture that does not follow (naming the motions to insert), or impossible geometry.
Expected<Clip> GenerateSequence(const Skeleton& skeleton, std::span<const SequenceStep> steps,
                                const GenerateOptions& options, const SequenceOptions& sequence_options = {});

// The motions of a sequence as separate clips, each already placed where the one before left the
// character (inserted transitions included), before they are joined: GenerateSequence is these
// joined with AppendClip.
Expected<std::vector<Clip>> GenerateSequenceParts(const Skeleton& skeleton, std::span<const SequenceStep> steps,
                                                  const GenerateOptions& options,
                                                  const SequenceOptions& sequence_options = {});

}  // namespace imhap
