#include "imhap/core/clip.h"

#include <algorithm>
#include <cmath>

namespace imhap {

int FrameIntervals(double duration, double fps) {
  return std::max(1, int(std::lround(duration * fps)));
}

Clip ReverseClip(const Clip& clip, const std::string& motion_name) {
  Clip out = clip;
  const int n = int(clip.frames.size());
  for (int i = 0; i < n; ++i) {
    out.frames[i] = clip.frames[n - 1 - i];
    out.frames[i].time = clip.frames[i].time;
  }
  for (Keyframe& k : out.keyframes) k.frame = n - 1 - k.frame;
  std::reverse(out.keyframes.begin(), out.keyframes.end());
  for (MotionRecord& m : out.motions) {
    m.motion = motion_name;
    const int first = n - 1 - m.last_frame, last = n - 1 - m.first_frame;
    m.first_frame = first;
    m.last_frame = last;
    for (ComTarget& t : m.com_targets) t.frame = n - 1 - t.frame;
    std::reverse(m.com_targets.begin(), m.com_targets.end());
  }
  return out;
}

}  // namespace imhap
