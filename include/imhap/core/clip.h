// A generated animation clip: frames with local and world poses, CoM, contacts and labels.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "imhap/core/expected.h"
#include "imhap/core/kinematics.h"
#include "imhap/core/recycling_allocator.h"

namespace imhap {

// One frame of a clip.
struct ClipFrame {
  double time = 0.0;           // s from the clip's start
  Pose pose;                   // local rotations and root translation
  ModelPose model;             // world joints and sites (forward kinematics of `pose`)
  Vec3 com = Vec3::Zero();     // m, whole-body centre of mass, world
  std::uint32_t contacts = 0;  // bit Index(Site) set when that site is planted
  int motion = 0;              // index into Clip::motions
  int phase = 0;               // index into that motion's phases
};

inline bool HasContact(const ClipFrame& frame, Site site) {
  return (frame.contacts >> Index(site)) & 1u;
}
inline std::uint32_t ContactBit(Site site) { return 1u << Index(site); }

// A keyframe of the paper's design, e.g. "K2" of stand-up.
struct Keyframe {
  int frame = 0;
  std::string name;
  int motion = 0;
};

// A centre-of-mass target a motion was solved for (stand-up's K2 on the heel, K3 on the toe).
struct ComTarget {
  std::string keyframe;   // name of the keyframe
  int frame = 0;          // frame index of that keyframe
  Vec3 point = Vec3::Zero();  // m, world point on the floor the CoM projection was solved to
  std::string description;
};

// A parameter value as the motion used it (after defaults), in user units (degrees, metres).
struct RecordedParameter {
  std::string name;
  double value = 0.0;
  std::string unit;
  std::string choice;  // the name for choice parameters, else empty
};

// One motion of a clip and the frames it covers.
struct MotionRecord {
  std::string motion;                        // "stand-up", "squat", ...
  std::vector<RecordedParameter> parameters;
  std::vector<std::string> phases;           // phase names, indexed by ClipFrame::phase
  int first_frame = 0;
  int last_frame = 0;                        // inclusive
  bool quasi_static = false;                 // the CoM must stay over the support every frame
  // dynamically balanced: the zero-moment point (zmp.h) must stay within
  // QualityThresholds::zmp_outside_mm of the support every frame; other motions only report it
  bool dynamic = false;
  std::vector<ComTarget> com_targets;
  std::vector<std::string> notes;            // decisions the generator made, for the user
  // where the motion leaves the character, in the clip's world: the ground point under it
  // (y = 0) and its heading (rad about +Y, 0 = facing +Z); the next motion of a sequence starts
  // there. Motions on the spot leave both where they started.
  Vec3 end_position = Vec3::Zero();
  double end_heading = 0.0;
  // the foot a following stepping motion should lead with ("left", "right"), empty if any
  std::string next_lead;
};

// A chair in the clip's scene.
struct Chair {
  Vec3 seat_front = Vec3::Zero();  // m, middle of the seat's front edge (y = seat height)
  double depth = 0.0;              // m, front edge to the back of the seat
  double width = 0.0;              // m
  double facing = 0.0;             // rad about +Y, 0 = a seated person faces +Z
};

struct Clip {
  double fps = 60.0;
  Skeleton skeleton;
  std::vector<ClipFrame, RecyclingAllocator<ClipFrame>> frames;
  std::vector<Keyframe> keyframes;
  std::vector<MotionRecord> motions;
  std::vector<Chair> chairs;

  double duration() const { return frames.empty() ? 0.0 : frames.back().time; }
};

// Number of frame intervals for `duration` seconds at `fps`: at least one.
int FrameIntervals(double duration, double fps);

// Appends `next` to `clip` so that they play as one: next's first frame must match clip's last
// (every joint within `max_jump` metres) and is shared; times, frame indices and motion indices
// are shifted. Fails naming both motions and the jump when they do not meet, or when the
// skeletons differ. An empty `clip` becomes a copy of `next`.
Status AppendClip(Clip* clip, const Clip& next, double max_jump = 1e-3);

// The same with `next` placed on the way in (as PlaceClip(next, offset, heading) would place it;
// `next` itself is left as it is): one pass over the frames instead of two.
Status AppendClip(Clip* clip, const Clip& next, double max_jump, const Vec3& offset, double heading);

// Moves a whole clip on the ground: every position is turned by `heading` (rad about +Y) and
// moved by `offset` (its y should be 0), every world orientation turned; chairs, CoM targets and
// the motions' end placements follow.
void PlaceClip(Clip* clip, const Vec3& offset, double heading);

// The same for one frame: positions turned by `heading` about the vertical through the origin and
// moved by `offset`, world orientations turned.
void PlaceFrame(ClipFrame* frame, const Vec3& offset, double heading);

// PlaceClip for everything but the frames (the motions' end places, CoM targets, chairs).
void PlaceRecords(Clip* clip, const Vec3& offset, double heading);

// Reverses a clip frame for frame (times run forward again; keyframe and phase labels follow
// their frames). sit-down is stand-up reversed, rise is squat reversed.
Clip ReverseClip(Clip clip, const std::string& motion_name);

}  // namespace imhap
