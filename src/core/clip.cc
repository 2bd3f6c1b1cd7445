#include "imhap/core/clip.h"

#include <algorithm>
#include <cmath>

#include "imhap/core/format.h"

namespace imhap {

int FrameIntervals(double duration, double fps) {
  return std::max(1, int(std::lround(duration * fps)));
}

namespace {

// a turn about +Y: cos and sin of the angle and of its half (for the quaternion)
struct Yaw {
  double c, s, half_c, half_s;
  explicit Yaw(double heading)
      : c(std::cos(heading)), s(std::sin(heading)), half_c(std::cos(0.5 * heading)), half_s(std::sin(0.5 * heading)) {}
  // YawRotation(heading) * p, written out: only x and z change
  Vec3 Turn(const Vec3& p, const Vec3& offset) const {
    return Vec3(c * p.x() + s * p.z() + offset.x(), p.y() + offset.y(), -s * p.x() + c * p.z() + offset.z());
  }
  // YawRotation(heading) * q, written out (the yaw quaternion has only w and y)
  Quat Turn(const Quat& q) const {
    return Quat(half_c * q.w() - half_s * q.y(), half_c * q.x() + half_s * q.z(), half_c * q.y() + half_s * q.w(),
                half_c * q.z() - half_s * q.x());
  }
};

void Place(ClipFrame* frame, const Yaw& yaw, const Vec3& offset) {
  ClipFrame& f = *frame;
  f.pose.root_translation = yaw.Turn(f.pose.root_translation, offset);
  f.pose.rotations[0] = yaw.Turn(f.pose.rotations[0]);
  for (int j = 0; j < kJointCount; ++j) {
    f.model.joint_positions[j] = yaw.Turn(f.model.joint_positions[j], offset);
    f.model.joint_orientations[j] = yaw.Turn(f.model.joint_orientations[j]);
  }
  for (Vec3& site : f.model.site_positions) site = yaw.Turn(site, offset);
  f.com = yaw.Turn(f.com, offset);
}

}  // namespace

void PlaceFrame(ClipFrame* frame, const Vec3& offset, double heading) { Place(frame, Yaw(heading), offset); }

void PlaceRecords(Clip* clip, const Vec3& offset, double heading) {
  const Yaw yaw(heading);
  for (Chair& c : clip->chairs) {
    c.seat_front = yaw.Turn(c.seat_front, offset);
    c.facing += heading;
  }
  for (MotionRecord& m : clip->motions) {
    for (ComTarget& t : m.com_targets) t.point = yaw.Turn(t.point, offset);
    m.end_position = yaw.Turn(m.end_position, offset);
    m.end_heading += heading;
  }
}

void PlaceClip(Clip* clip, const Vec3& offset, double heading) {
  if (heading == 0.0 && offset == Vec3::Zero()) return;
  const Yaw yaw(heading);
  for (ClipFrame& f : clip->frames) Place(&f, yaw, offset);
  PlaceRecords(clip, offset, heading);
}

Status AppendClip(Clip* clip, const Clip& next, double max_jump) { return AppendClip(clip, next, max_jump, Vec3::Zero(), 0.0); }

Status AppendClip(Clip* clip, const Clip& next_clip, double max_jump, const Vec3& place, double heading) {
  const bool placed = heading != 0.0 || place != Vec3::Zero();
  // (the records placed first: they are small; the frames are placed as they are copied)
  Clip records;
  const Clip* source = &next_clip;
  if (placed) {
    records.fps = next_clip.fps;
    records.skeleton = next_clip.skeleton;
    records.keyframes = next_clip.keyframes;
    records.motions = next_clip.motions;
    records.chairs = next_clip.chairs;
    PlaceRecords(&records, place, heading);
    source = &records;
  }
  const Clip& next = *source;
  const auto& frames = next_clip.frames;
  if (frames.empty()) return Status::Ok();
  if (clip->frames.empty()) {
    *clip = next_clip;
    if (placed) PlaceClip(clip, place, heading);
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
  ClipFrame first = frames.front();
  const Yaw yaw(heading);
  if (placed) Place(&first, yaw, place);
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
  const std::size_t needed = clip->frames.size() + frames.size() - 1;
  if (clip->frames.capacity() < needed) clip->frames.reserve(std::max(needed, 2 * clip->frames.capacity()));
  for (std::size_t i = 1; i < frames.size(); ++i) {
    ClipFrame& f = clip->frames.emplace_back(frames[i]);
    if (placed) Place(&f, yaw, place);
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
