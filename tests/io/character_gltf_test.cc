// A glTF character with Mixamo names, a T-pose and bone-along-+Y joint frames, animated in its
// own file and read back by Assimp.
#include <gtest/gtest.h>

#include <map>

#include "fixture.h"
#include "imhap/core/quality.h"
#include "imhap/io/character.h"
#include "imhap/io/gltf.h"
#include "imhap/motion/motion.h"

#ifdef IMHAP_HAVE_ASSIMP
#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#endif

namespace imhap {
namespace {

struct Bone {
  std::string name;
  std::string parent;
  Vec3 offset;  // m, from the parent at rest (T-pose), world axes
};

// a Mixamo-like skeleton: extra spine, neck, clavicle and finger joints, arms out sideways,
// long legs and short arms, the floor at y = 0 under the toe bases
std::vector<Bone> MixamoBones() {
  std::vector<Bone> bones = {
      {"Hips", "", {0, 1.06, 0}},          {"Spine", "Hips", {0, 0.10, -0.01}},
      {"Spine1", "Spine", {0, 0.12, 0}},   {"Spine2", "Spine1", {0, 0.12, 0}},
      {"Neck", "Spine2", {0, 0.14, 0.01}}, {"Head", "Neck", {0, 0.08, 0.02}},
      {"HeadTop_End", "Head", {0, 0.19, 0}}};
  for (int side = 0; side < 2; ++side) {
    const double s = side == 0 ? 1.0 : -1.0;
    const std::string p = side == 0 ? "Left" : "Right";
    auto name = [&](const char* n) { return p + n; };
    bones.push_back({name("UpLeg"), "Hips", {s * 0.09, -0.07, 0.0}});
    bones.push_back({name("Leg"), name("UpLeg"), {s * 0.01, -0.47, 0.01}});
    bones.push_back({name("Foot"), name("Leg"), {0, -0.45, -0.02}});
    bones.push_back({name("ToeBase"), name("Foot"), {0, -0.06, 0.13}});
    bones.push_back({name("Toe_End"), name("ToeBase"), {0, 0, 0.07}});
    bones.push_back({name("Shoulder"), "Spine2", {s * 0.05, 0.10, 0}});
    bones.push_back({name("Arm"), name("Shoulder"), {s * 0.12, 0, 0}});
    bones.push_back({name("ForeArm"), name("Arm"), {s * 0.24, 0, 0}});
    bones.push_back({name("Hand"), name("ForeArm"), {s * 0.21, 0, 0}});
    bones.push_back({name("HandMiddle1"), name("Hand"), {s * 0.09, 0, 0}});
    bones.push_back({name("HandMiddle2"), name("HandMiddle1"), {s * 0.04, 0, 0}});
    bones.push_back({name("HandMiddle3"), name("HandMiddle2"), {s * 0.03, 0, 0}});
    bones.push_back({name("HandMiddle4"), name("HandMiddle3"), {s * 0.02, 0, 0}});
  }
  return bones;
}

// the rig with each joint's +Y along its bone (toward its first child), as Mixamo and Blender have
Export MixamoCharacter() {
  const std::vector<Bone> bones = MixamoBones();
  Export ex;
  ex.rig.name = "mixamo-like";
  std::map<std::string, int> index;
  std::vector<Vec3> world_pos;
  std::vector<Quat> world_rot;
  for (const Bone& b : bones) {
    const int parent = b.parent.empty() ? -1 : index.at(b.parent);
    index[b.name] = int(ex.rig.joints.size());
    world_pos.push_back(parent < 0 ? b.offset : Vec3(world_pos[parent] + b.offset));
    world_rot.push_back(Quat::Identity());
    ex.rig.joints.push_back({std::string("mixamorig:") + b.name, parent});
  }
  for (std::size_t i = 0; i < bones.size(); ++i) {
    // a leaf keeps its parent's frame
    if (ex.rig.joints[i].parent >= 0) world_rot[i] = world_rot[ex.rig.joints[i].parent];
    for (std::size_t k = i + 1; k < bones.size(); ++k) {
      if (ex.rig.joints[k].parent == int(i)) {
        world_rot[i] = Quat::FromTwoVectors(Vec3::UnitY(), world_pos[k] - world_pos[i]);
        break;
      }
    }
  }
  for (std::size_t i = 0; i < bones.size(); ++i) {
    RigJoint& j = ex.rig.joints[i];
    const Quat parent_rot = j.parent < 0 ? Quat::Identity() : world_rot[j.parent];
    const Vec3 parent_pos = j.parent < 0 ? Vec3::Zero() : world_pos[j.parent];
    j.rest_translation = parent_rot.conjugate() * (world_pos[i] - parent_pos);
    j.rest_rotation = (parent_rot.conjugate() * world_rot[i]).normalized();
  }
  ex.frames.push_back(RestFrame(ex.rig));
  // a visible body: a capsule along every bone
  for (std::size_t i = 0; i < bones.size(); ++i) {
    const int parent = ex.rig.joints[i].parent;
    if (parent < 0) continue;
    ex.shapes.push_back({parent, "bone", Vec3::Zero(), ex.rig.joints[i].rest_translation, 0.04});
  }
  return ex;
}

#ifdef IMHAP_HAVE_ASSIMP
// world positions of the named nodes at every key of the file's first animation, imhap's (Assimp)
std::map<std::string, std::vector<Vec3>> AssimpTracks(const std::string& bytes, std::size_t frames) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFileFromMemory(bytes.data(), bytes.size(), 0, "glb");
  EXPECT_NE(scene, nullptr) << importer.GetErrorString();
  std::map<std::string, std::vector<Vec3>> tracks;
  if (!scene) return tracks;
  EXPECT_GE(scene->mNumAnimations, 2u);  // imhap's, then the file's own
  const aiAnimation* animation = scene->mAnimations[0];
  EXPECT_STREQ(animation->mName.C_Str(), "imhap");
  std::map<std::string, const aiNodeAnim*> channels;
  for (unsigned c = 0; c < animation->mNumChannels; ++c) channels[animation->mChannels[c]->mNodeName.C_Str()] = animation->mChannels[c];
  for (std::size_t f = 0; f < frames; ++f) {
    auto walk = [&](auto&& self, const aiNode* node, const aiMatrix4x4& parent) -> void {
      aiMatrix4x4 local = node->mTransformation;
      auto it = channels.find(node->mName.C_Str());
      if (it != channels.end()) {
        const aiNodeAnim* ch = it->second;
        aiVector3D scaling(1, 1, 1), position;
        aiQuaternion rotation;
        local.Decompose(scaling, rotation, position);
        if (ch->mNumPositionKeys) position = ch->mPositionKeys[std::min<std::size_t>(f, ch->mNumPositionKeys - 1)].mValue;
        if (ch->mNumRotationKeys) rotation = ch->mRotationKeys[std::min<std::size_t>(f, ch->mNumRotationKeys - 1)].mValue;
        local = aiMatrix4x4(scaling, rotation, position);
      }
      const aiMatrix4x4 world = parent * local;
      tracks[node->mName.C_Str()].push_back(Vec3(world.a4, world.b4, world.c4));
      for (unsigned i = 0; i < node->mNumChildren; ++i) self(self, node->mChildren[i], world);
    };
    walk(walk, scene->mRootNode, aiMatrix4x4());
  }
  return tracks;
}
#endif

TEST(CharacterGltf, MixamoNamedTPoseIsMappedAndMeasured) {
  auto bytes = ExportToGltf(MixamoCharacter());
  ASSERT_TRUE(bytes) << bytes.error().message;
  auto character = LoadCharacterFromBytes(*bytes, "mixamo.glb");
  ASSERT_TRUE(character) << character.error().message;
  EXPECT_EQ(character->mapping.table, "Mixamo");
  EXPECT_NEAR(character->body.segments[Index(Joint::kLHip)].length, Vec3(0.01, -0.47, 0.01).norm(), 1e-6);
  EXPECT_NEAR(character->body.segments[Index(Joint::kLShoulder)].length, 0.24, 1e-6);
  EXPECT_NEAR(character->body.segments[Index(Joint::kLRadiocarpal)].length, 0.18, 1e-6);
  EXPECT_NEAR(character->floor_height, 0.01, 1e-6);  // the toe bases' rest height
}

#ifdef IMHAP_HAVE_ASSIMP
TEST(CharacterGltf, MixamoNamedCharacterWalksAndSitsInItsOwnFile) {
  auto source = ExportToGltf(MixamoCharacter());
  ASSERT_TRUE(source);
  auto character = LoadCharacterFromBytes(*source, "mixamo.glb");
  ASSERT_TRUE(character) << character.error().message;
  for (const char* motion : {"walk", "stand-up"}) {
    std::vector<ParamSetting> settings;
    if (std::string(motion) == "stand-up") settings = {{"chair_height", "0.60"}};
    auto clip = GenerateMotion(motion, character->skeleton, settings, GenerateOptions{30.0});
    ASSERT_TRUE(clip) << clip.error().message;
    auto moved = RetargetClip(*clip, *character);
    ASSERT_TRUE(moved) << moved.error().message;
    auto bytes = SerializeCharacterClip(*character, *moved, ClipFormat::kGlb);
    ASSERT_TRUE(bytes) << bytes.error().message;
    auto tracks = AssimpTracks(*bytes, clip->frames.size());
    const auto& lfoot = tracks["mixamorig:LeftFoot"];
    const auto& ltoe = tracks["mixamorig:LeftToeBase"];
    ASSERT_EQ(lfoot.size(), clip->frames.size());
    const Vec3 lift(0, character->floor_height, 0);
    double ankle_error = 0.0, toe_skate = 0.0;
    for (std::size_t f = 0; f < clip->frames.size(); ++f) {
      ankle_error = std::max(ankle_error, (lfoot[f] - lift - clip->frames[f].model.joint_positions[Index(Joint::kLTalocrural)]).norm());
      if (f > 0 && HasContact(clip->frames[f], Site::kLToeTip) && HasContact(clip->frames[f - 1], Site::kLToeTip))
        toe_skate = std::max(toe_skate, (ltoe[f] - ltoe[f - 1]).norm());
    }
    EXPECT_LT(ankle_error, 1e-4) << motion;  // (glTF stores single-precision floats)
    EXPECT_LT(toe_skate, 1e-3) << motion;
    // out of its T-pose: the arms hang as imhap's do (the hand under the shoulder by the arm's
    // length), the head stays over the hips
    const std::size_t last = clip->frames.size() - 1;
    const Vec3 arm = tracks["mixamorig:LeftArm"][last], hand = tracks["mixamorig:LeftHand"][last];
    EXPECT_NEAR((hand - arm).y(), -(0.24 + 0.21), 0.03) << motion;
    const Vec3 wrist = clip->frames[last].model.joint_positions[Index(Joint::kLRadiocarpal)];
    // (within the few centimetres by which the character's shoulders, on its clavicles and its
    // bent spine, differ from the measured body's)
    EXPECT_LT((hand - lift - wrist).norm(), 0.05) << motion;
    const Vec3 head = tracks["mixamorig:Head"][last], hips = tracks["mixamorig:Hips"][last];
    EXPECT_LT(std::hypot(head.x() - hips.x(), head.z() - hips.z()), 0.1) << motion;
    if (std::string(motion) == "stand-up") {
      const Vec3 hips = 0.5 * (tracks["mixamorig:LeftUpLeg"][0] + tracks["mixamorig:RightUpLeg"][0]) - lift;
      EXPECT_NEAR(hips.y(), 0.60 - character->skeleton.site_offsets[Index(Site::kLIschialTuberosity)].y(), 1e-3);
    }
    // the mesh is still there
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFileFromMemory(bytes->data(), bytes->size(), 0, "glb");
    ASSERT_NE(scene, nullptr);
    EXPECT_GE(scene->mNumMeshes, 1u);
    EXPECT_GT(scene->mMeshes[0]->mNumBones, 20u);
  }
}
#endif

}  // namespace
}  // namespace imhap
