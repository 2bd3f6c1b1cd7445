// Sequences: several motions chained into one continuous clip.
#pragma once

#include <optional>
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

// The frame budget (GenerateOptions::max_frames) is the joined clip's: a motion that would take
// the clip over it fails with ErrorCode::kLimit before its frames are allocated.
//
// Builds a sequence one motion at a time (what GenerateSequence does, for callers that choose
// each motion's parameters as they go, like the planner): each added motion is generated with the
// parameters carried from earlier ones, the lead foot left free and ease-in-out, and placed where
// the previous one left the character. A motion that fails leaves the builder as it was, so the
// caller can try other parameters.
class SequenceBuilder {
 public:
  // the first motion starts at `position` (on the floor) facing `heading` (rad about +Y). With
  // `keep_parts` false each part is joined to the clip as soon as it is made (and only the last is
  // kept), which touches far less memory for long sequences; parts() then holds the last part only,
  // its records placed but its frames where the motion made them (the joined clip has them placed).
  SequenceBuilder(const Skeleton& skeleton, const GenerateOptions& options, const Vec3& position = Vec3::Zero(),
                  double heading = 0.0, bool keep_parts = true);

  // generates `step` and appends it; fails naming step.where when the motion is unknown, a
  // setting is bad, its start posture is not the previous motion's end posture, or the geometry
  // is impossible. `note`, when given, is added to the motion's notes.
  Expected<const Clip*> Add(const SequenceStep& step, const std::string& note = {});

  const std::vector<Clip>& parts() const { return parts_; }
  std::vector<Clip> TakeParts() { return std::move(parts_); }
  // where the character is now: the ground point, heading and the foot a stepping motion leads with
  const Vec3& position() const { return position_; }
  double heading() const { return heading_; }
  const std::string& next_lead() const { return next_lead_; }
  // the posture the last motion ended in (nullopt before the first)
  std::optional<Posture> posture() const { return posture_; }
  // the generation time of each part, in microseconds
  const std::vector<double>& part_microseconds() const { return microseconds_; }
  // the parts joined into one clip (the builder is left empty)
  Expected<Clip> Join();
  // the clip joined so far (when parts are not kept)
  const Clip& joined() const { return joined_; }
  // room for this many frames in the joined clip (when parts are not kept)
  void ReserveFrames(std::size_t frames) { joined_.frames.reserve(frames); }

 private:
  const Skeleton* skeleton_;
  GenerateOptions options_;
  bool keep_parts_ = true;
  std::vector<Clip> parts_;
  Clip joined_;  // when parts are not kept
  std::vector<std::string> wheres_;
  // the frames of the clip so far (boundary frames once), for the frame budget
  std::int64_t FramesSoFar() const;

  std::vector<ParamSetting> carried_;  // the latest value of every parameter used so far, as text
  std::vector<std::string> given_;     // the parameters some step set itself (not carried defaults)
  std::vector<double> microseconds_;
  Vec3 position_;
  double heading_;
  std::string next_lead_;
  std::optional<Posture> posture_;
};

}  // namespace imhap
