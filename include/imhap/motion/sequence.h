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

// Generates the steps in order and joins them into one clip: each motion starts exactly where
// the previous one ended. Parameters a motion carries (MotionInfo::carried) come from the last
// earlier step whose motion had them, when this step does not set them. Fails naming the step: an unknown motion, a
// bad setting, a posture that does not follow (with the motion to insert), or impossible
// geometry.
Expected<Clip> GenerateSequence(const Skeleton& skeleton, std::span<const SequenceStep> steps,
                                const GenerateOptions& options);

}  // namespace imhap
