// Invariants every generated clip must satisfy, checked frame by frame.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <vector>

#include "imhap/core/quality.h"

namespace imhap::test {

// planted feet skate < 1 mm, nothing below the floor by > 1 mm, bone lengths constant to
// 1e-6 m, CoM over the support in quasi-static motions, joint angles inside the ROM table,
// CoM within 2 mm of each keyframe target; times increase by 1/fps
inline void ExpectValidClip(const Clip& clip, const std::string& label) {
  const QualityReport r = CheckClip(clip);
  EXPECT_LT(r.max_skate_mm, 1.0) << label << " at " << r.skate_site << " frame " << r.skate_frame;
  EXPECT_LT(r.max_penetration_mm, 1.0) << label << " at " << r.penetration_point;
  EXPECT_LT(r.max_bone_drift_m, 1e-6) << label;
  EXPECT_LE(r.max_com_outside_mm, 1.0) << label << " frame " << r.com_outside_frame;
  for (const RomViolation& v : r.rom_violations) {
    ADD_FAILURE() << label << ": " << v.joint << " " << v.movement << " " << v.angle_degrees << " at frame " << v.frame;
  }
  for (const ComTargetResult& t : r.com_targets) EXPECT_LT(t.distance_mm, 2.0) << label << " " << t.keyframe;
  for (std::size_t i = 1; i < clip.frames.size(); ++i) {
    EXPECT_NEAR(clip.frames[i].time - clip.frames[i - 1].time, 1.0 / clip.fps, 1e-12) << label;
  }
  EXPECT_TRUE(r.passed()) << label << ": " << (r.failures.empty() ? "" : r.failures.front());
}

// largest second difference of any joint or site position over frames (m): how much a point's
// per-frame step changes from one frame to the next; frames listed in `kinks` (where a motion
// changes phase with linear timing) and their neighbours are left out
inline double MaxSecondDifference(const Clip& clip, const std::vector<int>& kinks = {}) {
  double worst = 0.0;
  for (std::size_t f = 2; f < clip.frames.size(); ++f) {
    bool skip = false;
    for (int k : kinks) skip |= std::abs(int(f) - 1 - k) <= 1;
    if (skip) continue;
    const ModelPose& a = clip.frames[f - 2].model;
    const ModelPose& b = clip.frames[f - 1].model;
    const ModelPose& c = clip.frames[f].model;
    for (int j = 0; j < kJointCount; ++j) {
      worst = std::max(worst, (c.joint_positions[j] - 2.0 * b.joint_positions[j] + a.joint_positions[j]).norm());
    }
    for (int s = 0; s < kSiteCount; ++s) {
      worst = std::max(worst, (c.site_positions[s] - 2.0 * b.site_positions[s] + a.site_positions[s]).norm());
    }
  }
  return worst;
}

// b is a frame-for-frame reversal of a: same poses, exactly
inline void ExpectExactReverse(const Clip& a, const Clip& b) {
  ASSERT_EQ(a.frames.size(), b.frames.size());
  const std::size_t n = a.frames.size();
  for (std::size_t i = 0; i < n; ++i) {
    const ClipFrame& fa = a.frames[n - 1 - i];
    const ClipFrame& fb = b.frames[i];
    EXPECT_EQ(fb.time, a.frames[i].time);
    EXPECT_EQ(fa.pose.root_translation, fb.pose.root_translation);
    for (int j = 0; j < kJointCount; ++j) {
      EXPECT_EQ(fa.pose.rotations[j].coeffs(), fb.pose.rotations[j].coeffs());
      EXPECT_EQ(fa.model.joint_positions[j], fb.model.joint_positions[j]);
    }
    EXPECT_EQ(fa.com, fb.com);
    EXPECT_EQ(fa.contacts, fb.contacts);
  }
}

}  // namespace imhap::test
