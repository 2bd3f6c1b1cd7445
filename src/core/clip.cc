#include "imhap/core/clip.h"

#include <algorithm>
#include <cmath>

#include "imhap/core/format.h"

namespace imhap {

int FrameIntervals(double duration, double fps) {
  return std::max(1, int(std::lround(duration * fps)));
}

Status AppendClip(Clip* clip, const Clip& next, double max_jump) {
  if (next.frames.empty()) return Status::Ok();
  if (clip->frames.empty()) {
    *clip = next;
    return Status::Ok();
  }
  for (int j = 0; j < kJointCount; ++j) {
    if ((clip->skeleton.offsets[j] - next.skeleton.offsets[j]).norm() > 1e-12 ||
        clip->skeleton.segment_mass[j] != next.skeleton.segment_mass[j]) {
      return MakeError(ErrorCode::kInvalidArgument, "cannot join clips of different skeletons");
    }
  }
  if (clip->fps != next.fps) return MakeError(ErrorCode::kInvalidArgument, "cannot join clips of different frame rates");
  const ClipFrame& last = clip->frames.back();
  const ClipFrame& first = next.frames.front();
  double jump = 0.0;
  int worst = 0;
  for (int j = 0; j < kJointCount; ++j) {
    const double d = (last.model.joint_positions[j] - first.model.joint_positions[j]).norm();
    if (d > jump) {
      jump = d;
      worst = j;
    }
  }
  if (jump > max_jump) {
    return MakeError(ErrorCode::kInfeasible,
                     "'" + next.motions.front().motion + "' does not start where '" + clip->motions.back().motion +
                         "' ends: " + std::string(kJointNames[worst]) + " jumps " + FormatFixed(jump, 4) + " m");
  }
  const int offset = int(clip->frames.size()) - 1;
  const int motion_offset = int(clip->motions.size());
  const double time_offset = last.time;
  const std::size_t needed = clip->frames.size() + next.frames.size() - 1;
  if (clip->frames.capacity() < needed) clip->frames.reserve(std::max(needed, 2 * clip->frames.capacity()));
  for (std::size_t i = 1; i < next.frames.size(); ++i) {
    ClipFrame& f = clip->frames.emplace_back(next.frames[i]);
    f.time += time_offset;
    f.motion += motion_offset;
  }
  for (MotionRecord m : next.motions) {
    m.first_frame += offset;
    m.last_frame += offset;
    for (ComTarget& t : m.com_targets) t.frame += offset;
    clip->motions.push_back(m);
  }
  for (Keyframe k : next.keyframes) {
    k.frame += offset;
    k.motion += motion_offset;
    clip->keyframes.push_back(k);
  }
  for (const Chair& c : next.chairs) {
    bool known = false;
    for (const Chair& d : clip->chairs) known |= (c.seat_front - d.seat_front).norm() < 1e-9;
    if (!known) clip->chairs.push_back(c);
  }
  return Status::Ok();
}

void PlaceFrame(ClipFrame* frame, const Quat& turn, const Eigen::Matrix3d& r, const Vec3& offset) {
  ClipFrame& f = *frame;
  f.pose.root_translation = r * f.pose.root_translation + offset;
  f.pose.rotations[0] = turn * f.pose.rotations[0];
  for (int j = 0; j < kJointCount; ++j) {
    f.model.joint_positions[j] = r * f.model.joint_positions[j] + offset;
    f.model.joint_orientations[j] = turn * f.model.joint_orientations[j];
  }
  for (Vec3& s : f.model.site_positions) s = r * s + offset;
  f.com = r * f.com + offset;
}

void PlaceClip(Clip* clip, const Vec3& offset, double heading) {
  if (heading == 0.0) {
    if (offset == Vec3::Zero()) return;
    // a move without a turn: translations only
    for (ClipFrame& f : clip->frames) {
      f.pose.root_translation += offset;
      for (Vec3& p : f.model.joint_positions) p += offset;
      for (Vec3& s : f.model.site_positions) s += offset;
      f.com += offset;
    }
    for (Chair& c : clip->chairs) c.seat_front += offset;
    for (MotionRecord& m : clip->motions) {
      for (ComTarget& t : m.com_targets) t.point += offset;
      m.end_position += offset;
    }
    return;
  }
  const Quat turn = YawRotation(heading);
  const Eigen::Matrix3d r = turn.toRotationMatrix();
  for (ClipFrame& f : clip->frames) PlaceFrame(&f, turn, r, offset);
  for (Chair& c : clip->chairs) {
    c.seat_front = r * c.seat_front + offset;
    c.facing += heading;
  }
  for (MotionRecord& m : clip->motions) {
    for (ComTarget& t : m.com_targets) t.point = r * t.point + offset;
    m.end_position = r * m.end_position + offset;
    m.end_heading += heading;
  }
}

Clip ReverseClip(Clip clip, const std::string& motion_name) {
  const int n = int(clip.frames.size());
  std::vector<double> times(n);
  for (int i = 0; i < n; ++i) times[i] = clip.frames[i].time;
  std::reverse(clip.frames.begin(), clip.frames.end());
  for (int i = 0; i < n; ++i) clip.frames[i].time = times[i];
  for (Keyframe& k : clip.keyframes) k.frame = n - 1 - k.frame;
  std::reverse(clip.keyframes.begin(), clip.keyframes.end());
  for (MotionRecord& m : clip.motions) {
    m.motion = motion_name;
    const int first = n - 1 - m.last_frame, last = n - 1 - m.first_frame;
    m.first_frame = first;
    m.last_frame = last;
    for (ComTarget& t : m.com_targets) t.frame = n - 1 - t.frame;
    std::reverse(m.com_targets.begin(), m.com_targets.end());
  }
  return clip;
}

}  // namespace imhap
