#include "imhap/io/clip_json.h"

#include <gtest/gtest.h>

#include "fixture.h"
#include "imhap/core/quality.h"
#include "imhap/core/zmp.h"
#include "imhap/motion/motion.h"
#include "imhap/motion/sequence.h"

namespace imhap {
namespace {

Clip Generated(const char* motion) {
  auto clip = GenerateMotion(motion, test::PresetSkeleton("short-adult"), {}, GenerateOptions{30.0});
  EXPECT_TRUE(clip);
  return *clip;
}

TEST(ClipJson, RoundTripKeepsFramesContactsAndLabels) {
  for (const char* motion : {"stand-up", "sit-down", "squat", "rise"}) {
    const Clip clip = Generated(motion);
    auto back = ClipFromJson(ClipToJson(clip), "clip.json");
    ASSERT_TRUE(back) << back.error().message;
    ASSERT_EQ(back->frames.size(), clip.frames.size());
    EXPECT_EQ(back->fps, clip.fps);
    for (std::size_t f = 0; f < clip.frames.size(); ++f) {
      const ClipFrame& a = clip.frames[f];
      const ClipFrame& b = back->frames[f];
      EXPECT_NEAR(a.time, b.time, 1e-9);
      EXPECT_EQ(a.contacts, b.contacts);
      EXPECT_EQ(a.phase, b.phase);
      IMHAP_EXPECT_VEC_NEAR(a.com, b.com, 1e-9);
      IMHAP_EXPECT_VEC_NEAR(a.pose.root_translation, b.pose.root_translation, 1e-9);
      for (int j = 0; j < kJointCount; ++j) {
        IMHAP_EXPECT_VEC_NEAR(a.model.joint_positions[j], b.model.joint_positions[j], 1e-9);
        EXPECT_LT(a.pose.rotations[j].angularDistance(b.pose.rotations[j]), 1e-8);
      }
      for (int s = 0; s < kSiteCount; ++s) IMHAP_EXPECT_VEC_NEAR(a.model.site_positions[s], b.model.site_positions[s], 1e-9);
    }
    ASSERT_EQ(back->keyframes.size(), clip.keyframes.size());
    for (std::size_t k = 0; k < clip.keyframes.size(); ++k) {
      EXPECT_EQ(back->keyframes[k].frame, clip.keyframes[k].frame);
      EXPECT_EQ(back->keyframes[k].name, clip.keyframes[k].name);
    }
    EXPECT_EQ(back->motions[0].motion, motion);
    EXPECT_EQ(back->motions[0].com_targets.size(), clip.motions[0].com_targets.size());
    for (int j = 0; j < kJointCount; ++j) {
      IMHAP_EXPECT_VEC_NEAR(back->skeleton.offsets[j], clip.skeleton.offsets[j], 1e-9);
      EXPECT_NEAR(back->skeleton.segment_mass[j], clip.skeleton.segment_mass[j], 1e-9);
    }
    // the check gives the same verdict on the file as on the clip
    const QualityReport original = CheckClip(clip), read = CheckClip(*back);
    EXPECT_TRUE(read.passed()) << (read.failures.empty() ? "" : read.failures.front());
    EXPECT_EQ(original.quasi_static_frames, read.quasi_static_frames);
    EXPECT_NEAR(original.max_com_outside_mm, read.max_com_outside_mm, 1e-5);
  }
}

TEST(ClipJson, KeepsWhereEachMotionLeavesTheCharacter) {
  const Skeleton sk = test::PresetSkeleton("adult-male");
  const std::vector<SequenceStep> steps = {{"walk", {{"steps", "3"}}, "a"}, {"turn", {{"angle", "-90"}}, "b"},
                                           {"walk", {{"steps", "1"}}, "c"}};
  auto clip = GenerateSequence(sk, steps, GenerateOptions{30.0});
  ASSERT_TRUE(clip) << clip.error().message;
  auto back = ClipFromJson(ClipToJson(*clip), "walk.json");
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_EQ(back->motions.size(), 3u);
  for (std::size_t m = 0; m < 3; ++m) {
    EXPECT_NEAR((back->motions[m].end_position - clip->motions[m].end_position).norm(), 0.0, 1e-8);
    EXPECT_NEAR(back->motions[m].end_heading, clip->motions[m].end_heading, 1e-9);
    EXPECT_EQ(back->motions[m].next_lead, clip->motions[m].next_lead);
  }
  // 3 steps of 0.65 m ahead, a right turn (to -X), one step that way
  EXPECT_NEAR((back->motions[2].end_position - Vec3(-0.65, 0, 1.95)).norm(), 0.0, 1e-8);
  EXPECT_NEAR(back->motions[2].end_heading, -kPi / 2, 1e-9);
  // and every frame's pose, so the 3D turn survives the file too
  for (std::size_t f = 0; f < clip->frames.size(); ++f) {
    for (int j = 0; j < kJointCount; ++j) {
      EXPECT_NEAR((back->frames[f].model.joint_positions[j] - clip->frames[f].model.joint_positions[j]).norm(), 0.0, 1e-8);
    }
  }
}

TEST(ClipJson, HoldsTheDocumentedFields) {
  const std::string text = ClipToJson(Generated("stand-up"));
  for (const char* field : {"\"format\": \"imhap-clip\"", "\"fps\": 30.0", "\"skeleton\"", "\"segment_mass\"",
                            "\"keyframes\"", "\"name\": \"K2\"", "\"positions\":{\"humanoid_root\"", "\"l_heel\":[",
                            "\"com\":[", "\"contacts\":[\"l_heel\"", "\"rotations\":{", "\"phase\":\"K1-K2\"",
                            "\"chair_height\": 0.45", "\"zmp\":[", "\"dynamic\": false"}) {
    EXPECT_NE(text.find(field), std::string::npos) << field;
  }
}

// the "zmp" of frame `index` as written: [x, y, z], or NaNs for null
Vec3 WrittenZmp(const std::string& text, int index) {
  std::size_t at = text.find("\"frames\": [");
  for (int i = 0; i <= index; ++i) at = text.find("\"zmp\":", at + 1);
  at += 6;
  if (text.compare(at, 4, "null") == 0) return Vec3::Constant(std::nan(""));
  Vec3 v;
  EXPECT_EQ(std::sscanf(text.c_str() + at, "[%lf,%lf,%lf]", &v.x(), &v.y(), &v.z()), 3);
  return v;
}

TEST(ClipJson, WritesTheZeroMomentPointOfEveryFrame) {
  const Clip clip = Generated("stand-up");
  const std::string text = ClipToJson(clip);
  const std::vector<Vec3> zmp = ComputeZmp(clip);
  for (int f : {0, 7, 20, int(clip.frames.size()) - 1}) {
    const Vec3 w = WrittenZmp(text, f);
    EXPECT_EQ(w.y(), 0.0);
    IMHAP_EXPECT_VEC_NEAR(w, zmp[f], 1e-9) << "frame " << f;
  }
  // standing still at the end: the CoM projection
  const ClipFrame& last = clip.frames.back();
  EXPECT_NEAR(zmp.back().x(), last.com.x(), 1e-3);
  // where the ZMP does not exist it is null: a squat dropping at 2 g
  Clip falling = Generated("squat");
  for (ClipFrame& f : falling.frames) {
    const Vec3 drop(0, -kGravity * f.time * f.time, 0);
    for (Vec3& p : f.model.joint_positions) p += drop;
    for (Vec3& p : f.model.site_positions) p += drop;
    f.com += drop;
  }
  const std::vector<Vec3> wz = ComputeZmp(falling);
  const std::string wtext = ClipToJson(falling);
  for (std::size_t f = 0; f < wz.size(); ++f) {
    EXPECT_TRUE(std::isnan(wz[f].x())) << f;
    EXPECT_TRUE(std::isnan(WrittenZmp(wtext, int(f)).x())) << f;
  }
  EXPECT_NE(wtext.find("\"zmp\":null,\"contacts\""), std::string::npos);
  // read back: accepted, and the motions' dynamic flag survives
  Clip flagged = clip;
  flagged.motions[0].dynamic = true;
  auto back = ClipFromJson(ClipToJson(flagged), "d.json");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_TRUE(back->motions[0].dynamic);
  EXPECT_FALSE(ClipFromJson(text, "s.json")->motions[0].dynamic);
  // the ZMP recomputed from the file agrees with the one written
  const std::vector<Vec3> again = ComputeZmp(*back);
  for (std::size_t f = 0; f < again.size(); ++f) IMHAP_EXPECT_VEC_NEAR(again[f], zmp[f], 1e-5) << f;
  // a malformed zmp names the frame
  std::string bad = text;
  bad.replace(bad.find("\"zmp\":["), 7, "\"zmp\":[\"a\",");
  auto err = ClipFromJson(bad, "z.json");
  ASSERT_FALSE(err);
  EXPECT_EQ(err.error().message, "z.json: frames[0].zmp: expected an array of 3 numbers");
}

TEST(ClipJson, TotalMassMustBeTheSumOfTheSegments) {
  std::string text = ClipToJson(Generated("squat"));
  text.replace(text.find("\"total_mass\": 55.0"), 18, "\"total_mass\": 150.0");
  auto clip = ClipFromJson(text, "m.json");
  ASSERT_FALSE(clip);
  EXPECT_EQ(clip.error().message,
            "m.json: skeleton.total_mass: 150 kg is not the sum of the segment masses (55 kg), which must be positive");
}

TEST(ClipJson, IsDeterministic) {
  EXPECT_EQ(ClipToJson(Generated("squat")), ClipToJson(Generated("squat")));
}

TEST(ClipJson, ErrorsGiveThePositionOrTheField) {
  auto clip = ClipFromJson("{\"format\": \"imhap-clip\",\n  \"fps\": }", "bad.json");
  ASSERT_FALSE(clip);
  EXPECT_EQ(clip.error().message.rfind("bad.json: line 2, column 10: parse error", 0), 0u) << clip.error().message;
  clip = ClipFromJson("{\"format\": \"other\"}", "x.json");
  ASSERT_FALSE(clip);
  EXPECT_EQ(clip.error().message, "x.json: format: expected \"imhap-clip\" (is this an imhap clip file?)");
  std::string text = ClipToJson(Generated("squat"));
  text.replace(text.find("\"fps\": 30.0"), 11, "\"fps\": \"x\"");
  clip = ClipFromJson(text, "y.json");
  ASSERT_FALSE(clip);
  EXPECT_EQ(clip.error().message, "y.json: fps: expected a number, found string");
  text = ClipToJson(Generated("squat"));
  text.replace(text.find("\"l_knee\":["), 8, "\"l_kneX\"");
  clip = ClipFromJson(text, "z.json");
  ASSERT_FALSE(clip);
  EXPECT_NE(clip.error().message.find("z.json: frames[0].rotations.l_knee: expected [x, y, z, w]"), std::string::npos)
      << clip.error().message;
}

}  // namespace
}  // namespace imhap
