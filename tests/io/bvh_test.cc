#include "imhap/io/bvh.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "fixture.h"
#include "imhap/io/atomic_file.h"
#include "imhap/motion/motion.h"

#ifdef IMHAP_HAVE_ASSIMP
#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#endif

namespace imhap {
namespace {

Clip Generated(const char* motion, const char* body = "adult-male") {
  auto clip = GenerateMotion(motion, test::PresetSkeleton(body), {}, GenerateOptions{30.0});
  EXPECT_TRUE(clip) << motion;
  return *clip;
}

std::map<std::string, int> IndexByName(const BvhMotion& bvh) {
  std::map<std::string, int> index;
  for (std::size_t i = 0; i < bvh.joints.size(); ++i) index[bvh.joints[i].name] = int(i);
  return index;
}

TEST(Bvh, OwnReaderGivesTheClipsJointPositions) {
  for (const char* motion : {"stand-up", "squat"}) {
    for (BvhUnits units : {BvhUnits::kCentimetres, BvhUnits::kMetres}) {
      const Clip clip = Generated(motion);
      auto bvh = ParseBvh(ClipToBvh(clip, {units}), "test.bvh");
      ASSERT_TRUE(bvh) << bvh.error().message;
      ASSERT_EQ(bvh->frames.size(), clip.frames.size());
      EXPECT_NEAR(bvh->frame_time, 1.0 / 30.0, 1e-8);
      const double scale = units == BvhUnits::kCentimetres ? 0.01 : 1.0;
      const auto index = IndexByName(*bvh);
      double worst = 0.0;
      for (std::size_t f = 0; f < clip.frames.size(); ++f) {
        const std::vector<Vec3> p = BvhWorldPositions(*bvh, int(f));
        for (int j = 0; j < kJointCount; ++j) {
          worst = std::max(worst, (p[index.at(std::string(kJointNames[j]))] * scale - clip.frames[f].model.joint_positions[j]).norm());
        }
        // End Sites at the toe tips, hand tips and skull top
        worst = std::max(worst, (p[index.at("l_metatarsophalangeal_end")] * scale -
                                 clip.frames[f].model.site_positions[Index(Site::kLToeTip)]).norm());
        worst = std::max(worst, (p[index.at("skullbase_end")] * scale -
                                 clip.frames[f].model.site_positions[Index(Site::kSkullTip)]).norm());
      }
      EXPECT_LT(worst, 1e-6) << motion;
    }
  }
}

TEST(Bvh, HeaderDeclaresTheHierarchyAndChannels) {
  const std::string text = ClipToBvh(Generated("squat"));
  EXPECT_EQ(text.rfind("HIERARCHY\nROOT humanoid_root\n{\n\tOFFSET 0.000000 0.000000 0.000000\n"
                       "\tCHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation\n\tJOINT sacroiliac\n", 0),
            0u);
  EXPECT_NE(text.find("MOTION\nFrames: 46\nFrame Time: 0.03333333\n"), std::string::npos);
  // the root starts at its rest height in centimetres: the figure stands upright on the floor
  auto bvh = ParseBvh(text, "t.bvh");
  ASSERT_TRUE(bvh);
  const auto p = BvhWorldPositions(*bvh, 0);
  const auto index = IndexByName(*bvh);
  EXPECT_NEAR(p[index.at("skullbase_end")].y(), 175.0, 1e-4);
  EXPECT_NEAR(p[index.at("l_talocrural")].y(), 0.039 * 175.0, 1e-4);
}

TEST(Bvh, IsDeterministic) {
  EXPECT_EQ(ClipToBvh(Generated("stand-up")), ClipToBvh(Generated("stand-up")));
}

TEST(Bvh, MalformedFilesGiveTheLine) {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"", "x.bvh:1: expected HIERARCHY at the start of the file"},
      {"HIERARCHY\nJOINT a", "x.bvh:2: expected ROOT after HIERARCHY"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0\n", "x.bvh:5: expected 3 OFFSET numbers in a"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Wrotation\n}", "x.bvh:5: unknown channel 'Wrotation' in a"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n1\n",
       "x.bvh:11: the file ends before its 2 frames"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\nabc\n",
       "x.bvh:10: expected a number, found 'abc'"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1e60\nFrame Time: 0.1\n1\n",
       "x.bvh:9: Frames: 1000000000000000 is more than the file holds"},
  };
  for (const Case& c : cases) {
    auto bvh = ParseBvh(c.text, "x.bvh");
    ASSERT_FALSE(bvh) << c.text;
    EXPECT_EQ(bvh.error().message, c.message);
  }
}

#ifdef IMHAP_HAVE_ASSIMP
// world transforms of every named node at frame `frame`, from Assimp's animation channels
void AssimpWorld(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, unsigned frame,
                 std::map<std::string, Vec3>* out) {
  aiMatrix4x4 local = node->mTransformation;
  const aiAnimation* anim = scene->mAnimations[0];
  for (unsigned c = 0; c < anim->mNumChannels; ++c) {
    const aiNodeAnim* ch = anim->mChannels[c];
    if (ch->mNodeName != node->mName) continue;
    const aiVector3D p = ch->mPositionKeys[std::min(frame, ch->mNumPositionKeys - 1)].mValue;
    const aiQuaternion q = ch->mRotationKeys[std::min(frame, ch->mNumRotationKeys - 1)].mValue;
    local = aiMatrix4x4(aiVector3D(1, 1, 1), q, p);
  }
  const aiMatrix4x4 world = parent * local;
  (*out)[node->mName.C_Str()] = Vec3(world.a4, world.b4, world.c4);
  for (unsigned i = 0; i < node->mNumChildren; ++i) AssimpWorld(scene, node->mChildren[i], world, frame, out);
}

TEST(Bvh, AssimpReadsTheSameJointPositions) {
  // a motion in the sagittal plane, one that walks off, one that turns and a 3D walk (pelvis
  // rotation, list and sway): every joint where the clip has it, every frame
  std::vector<std::pair<std::string, Clip>> clips = {{"stand-up", Generated("stand-up", "adult-female")},
                                                     {"walk", Generated("walk", "tall-adult")},
                                                     {"turn", Generated("turn", "child")}};
  const std::vector<ParamSetting> natural = {
      {"pelvic_rotation", "5"}, {"pelvic_list", "4"}, {"lateral_sway", "0.03"}, {"arm_swing", "20"}};
  auto detailed = GenerateMotion("walk", test::PresetSkeleton("adult-male"), natural, GenerateOptions{30.0});
  ASSERT_TRUE(detailed) << detailed.error().message;
  clips.emplace_back("walk 3D", *detailed);
  for (const auto& [name, clip] : clips) {
    const std::string path = (std::filesystem::temp_directory_path() / "imhap_assimp_test.bvh").string();
    ASSERT_TRUE(WriteFileAtomically(path, ClipToBvh(clip)));
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile(path, 0);
    ASSERT_NE(scene, nullptr) << importer.GetErrorString();
    ASSERT_EQ(scene->mNumAnimations, 1u);
    double worst = 0.0;
    for (std::size_t f = 0; f < clip.frames.size(); ++f) {
      std::map<std::string, Vec3> world;
      AssimpWorld(scene, scene->mRootNode, aiMatrix4x4(), unsigned(f), &world);
      for (int j = 0; j < kJointCount; ++j) {
        const auto it = world.find(std::string(kJointNames[j]));
        ASSERT_NE(it, world.end()) << kJointNames[j];
        worst = std::max(worst, (it->second * 0.01 - clip.frames[f].model.joint_positions[j]).norm());
      }
    }
    EXPECT_LT(worst, 1e-6) << name;
    std::filesystem::remove(path);
  }
}
#endif

}  // namespace
}  // namespace imhap
