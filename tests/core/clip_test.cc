#include "imhap/core/clip.h"

#include <gtest/gtest.h>

#include "fixture.h"

namespace imhap {
namespace {

Clip Ramp(const Skeleton& sk, int frames, double start_x, const std::string& name) {
  Clip clip;
  clip.skeleton = sk;
  MotionRecord m;
  m.motion = name;
  m.phases = {"p"};
  m.last_frame = frames - 1;
  clip.motions.push_back(m);
  clip.keyframes.push_back({0, "K1", 0});
  clip.keyframes.push_back({frames - 1, "K2", 0});
  for (int i = 0; i < frames; ++i) {
    ClipFrame f;
    f.time = i / 60.0;
    f.pose = Pose::Rest(sk);
    f.pose.root_translation.x() = start_x + 0.01 * i;
    ForwardKinematics(sk, f.pose, &f.model);
    clip.frames.push_back(f);
  }
  return clip;
}

TEST(Clip, FrameIntervalsRoundDurationTimesFps) {
  EXPECT_EQ(FrameIntervals(2.0, 60.0), 120);
  EXPECT_EQ(FrameIntervals(0.001, 60.0), 1);
  EXPECT_EQ(FrameIntervals(1.0 / 60.0 * 10.4, 60.0), 10);
}

TEST(Clip, ReverseKeepsTimesAndMovesLabels) {
  const Skeleton sk = test::PresetSkeleton("adult-male");
  const Clip forward = Ramp(sk, 5, 0.0, "a");
  const Clip back = ReverseClip(forward, "b");
  ASSERT_EQ(back.frames.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(back.frames[i].time, forward.frames[i].time);
    EXPECT_EQ(back.frames[i].pose.root_translation, forward.frames[4 - i].pose.root_translation);
  }
  EXPECT_EQ(back.motions[0].motion, "b");
  EXPECT_EQ(back.keyframes[0].name, "K2");
  EXPECT_EQ(back.keyframes[0].frame, 0);
  EXPECT_EQ(back.keyframes[1].name, "K1");
  EXPECT_EQ(back.keyframes[1].frame, 4);
}

TEST(Clip, AppendSharesTheMeetingFrame) {
  const Skeleton sk = test::PresetSkeleton("adult-male");
  Clip clip;
  ASSERT_TRUE(AppendClip(&clip, Ramp(sk, 5, 0.0, "a")));
  ASSERT_TRUE(AppendClip(&clip, Ramp(sk, 4, 0.04, "b")));
  ASSERT_EQ(clip.frames.size(), 8u);
  EXPECT_NEAR(clip.frames[7].time, 7 / 60.0, 1e-12);
  EXPECT_EQ(clip.frames[7].motion, 1);
  EXPECT_EQ(clip.motions[1].first_frame, 4);
  EXPECT_EQ(clip.motions[1].last_frame, 7);
  EXPECT_EQ(clip.keyframes[3].frame, 7);
  EXPECT_EQ(clip.keyframes[3].motion, 1);
}

TEST(Clip, AppendRejectsAJump) {
  const Skeleton sk = test::PresetSkeleton("adult-male");
  Clip clip = Ramp(sk, 5, 0.0, "walk");
  Status s = AppendClip(&clip, Ramp(sk, 4, 1.0, "squat"));
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().message, "'squat' does not start where 'walk' ends: humanoid_root jumps 0.9600 m");
}

TEST(RecyclingAllocator, HandsFreedFrameBuffersOutAgain) {
  const std::size_t frames = 200;  // about 400 KB
  [[maybe_unused]] const void* first = nullptr;  // compared only where buffers are kept (not under ASan)
  {
    std::vector<ClipFrame, RecyclingAllocator<ClipFrame>> a;
    a.reserve(frames);
    first = a.data();
    a.emplace_back().com = Vec3(1, 2, 3);
    EXPECT_EQ(a.front().com, Vec3(1, 2, 3));
  }
  std::vector<ClipFrame, RecyclingAllocator<ClipFrame>> b;
  b.reserve(frames - 10);  // a little smaller fits the kept buffer
  b.resize(frames - 10);
  for (std::size_t i = 0; i < b.size(); ++i) b[i].time = double(i);
  EXPECT_EQ(b.back().time, double(frames - 11));
#if !defined(__SANITIZE_ADDRESS__)
  EXPECT_EQ(static_cast<const void*>(b.data()), first);
#endif
  // a request under half the kept buffer's size does not take it
  const void* second = b.data();
  b = {};
  std::vector<ClipFrame, RecyclingAllocator<ClipFrame>> c;
  c.reserve(frames / 3);  // about 130 KB: kept buffers start at 64 KB
  EXPECT_NE(static_cast<const void*>(c.data()), second);
  c = {};
  detail::ReleaseRecycledBuffers();
}

}  // namespace
}  // namespace imhap
