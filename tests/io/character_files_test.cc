// The sample characters of examples/characters (made by Blender's exporters: a Z-up Collada, an
// FBX with an "Armature" object and a "Body" mesh, a glTF with an animation of its own, a Z-up
// BVH, an X3D humanoid): each comes back upright in every format, keeps its skinned mesh, plays
// imhap's animation first; and --with-scene's chairs and boxes land where the scene has them.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include <tiny_gltf.h>

#include "fixture.h"
#include "imhap/io/atomic_file.h"
#include "imhap/io/character.h"
#include "imhap/io/gltf.h"
#include "imhap/io/scene_json.h"
#include "imhap/motion/motion.h"
#include "imhap/plan/planner.h"

#ifdef IMHAP_HAVE_ASSIMP
#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#endif

namespace imhap {
namespace {

std::string Sample(const std::string& name) { return std::string(IMHAP_SOURCE_DIR) + "/examples/characters/" + name; }

Clip Walk(const Skeleton& skeleton) {
  auto clip = GenerateMotion("walk", skeleton, {}, GenerateOptions{30.0});
  EXPECT_TRUE(clip) << (clip ? "" : clip.error().message);
  return clip ? *clip : Clip{};
}

// an axis-aligned box round points
struct Bounds {
  Vec3 lo = Vec3::Constant(1e30), hi = Vec3::Constant(-1e30);
  void Add(const Vec3& p) { lo = lo.cwiseMin(p), hi = hi.cwiseMax(p); }
};

TEST(CharacterFiles, EverySampleLoadsWithItsSkeletonOnly) {
  for (const char* name : {"mychar.bvh", "mychar.glb", "mychar.fbx", "mychar.dae", "mychar.x3d"}) {
    auto c = LoadCharacter(Sample(name));
    ASSERT_TRUE(c) << name << ": " << c.error().message;
    for (int j = 0; j < kJointCount; ++j) {
      // (sacroiliac is an H-Anim file's only: elsewhere the hips joint carries the pelvis)
      if (Joint(j) != Joint::kSacroiliac || c->format == CharacterFormat::kX3d) {
        EXPECT_GE(c->mapping.joints[j], 0) << name << " " << kJointNames[j];
      }
    }
    // no joint for Blender's armature object or its mesh
    for (const RigJoint& joint : c->rig.joints) {
      EXPECT_NE(joint.name, "Armature") << name;
      EXPECT_NE(joint.name, "Body") << name;
    }
    EXPECT_NEAR(c->skeleton.stature, 1.681, 0.005) << name;
    EXPECT_NEAR(c->floor_height, 0.02, 1e-4) << name;
    const std::string ext = std::string(name).substr(7);
    // FBX, Collada and glTF: the skinned body, 22 boxes of 8 vertices (the glTF's split per face,
    // 24) at the rig's rest pose, Y up
    ASSERT_EQ(c->meshes.size(), ext == "fbx" || ext == "dae" || ext == "glb" ? 1u : 0u) << name;
    for (const ExportMesh& mesh : c->meshes) {
      EXPECT_EQ(mesh.name, "Body");
      EXPECT_EQ(mesh.positions.size(), ext == "glb" ? 528u : 176u) << name;
      EXPECT_EQ(mesh.triangles.size(), 22u * 12u) << name;
      Bounds b;
      int shared = 0;
      for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
        b.Add(mesh.positions[v]);
        double sum = 0.0;
        for (const VertexWeight& w : mesh.weights[v]) sum += w.weight;
        EXPECT_NEAR(sum, 1.0, 1e-9);
        shared += mesh.weights[v].size() == 2;
      }
      // the 4 upper-end vertices of the 18 boxes whose bone hangs under another (not the hips)
      EXPECT_EQ(shared, 18 * 4 * (ext == "glb" ? 3 : 1)) << name;
      // Blender's Z-up (x, y, z) is (x, z, -y) here: the head's box reaches 1.70 m, the sloping
      // foot's box 0.0163 m below the floor
      EXPECT_NEAR(b.hi.y(), 1.70, 1e-4) << name;
      EXPECT_NEAR(b.lo.y(), -0.01632, 1e-4) << name;
      EXPECT_NEAR(b.hi.z(), 0.17, 1e-4) << name;  // the toes' box ends in front (+Z)
    }
  }
}

#ifdef IMHAP_HAVE_ASSIMP
struct AssimpFile {
  Assimp::Importer importer;
  const aiScene* scene = nullptr;
  std::map<std::string, aiMatrix4x4> world;  // every node's world matrix (the file's rest pose)
  std::map<std::string, const aiNode*> nodes;

  AssimpFile(const std::string& bytes, const char* hint) {
    scene = importer.ReadFileFromMemory(bytes.data(), bytes.size(), 0, hint);
    EXPECT_NE(scene, nullptr) << hint << ": " << importer.GetErrorString();
    if (!scene) return;
    auto walk = [&](auto&& self, const aiNode* node, const aiMatrix4x4& parent) -> void {
      const aiMatrix4x4 w = parent * node->mTransformation;
      world[node->mName.C_Str()] = w;
      nodes[node->mName.C_Str()] = node;
      for (unsigned i = 0; i < node->mNumChildren; ++i) self(self, node->mChildren[i], w);
    };
    walk(walk, scene->mRootNode, aiMatrix4x4());
  }
  // the world position of the node whose name ends with `tail` ("HeadTop_End" finds
  // "mixamorig:HeadTop_End" and Collada's id "mixamorig_HeadTop_End")
  std::optional<Vec3> Position(const std::string& tail) const {
    for (const auto& [name, m] : world) {
      if (name.size() >= tail.size() && name.compare(name.size() - tail.size(), tail.size(), tail) == 0 &&
          (name.size() == tail.size() || name[name.size() - tail.size() - 1] == ':' ||
           name[name.size() - tail.size() - 1] == '_'))
        return Vec3(m.a4, m.b4, m.c4);
    }
    return std::nullopt;
  }
  // the world bounds of the meshes of the node named `name`
  std::optional<Bounds> MeshBounds(const std::string& name) const {
    auto it = nodes.find(name);
    if (it == nodes.end() || it->second->mNumMeshes == 0) return std::nullopt;
    const aiMatrix4x4& m = world.at(name);
    Bounds b;
    for (unsigned k = 0; k < it->second->mNumMeshes; ++k) {
      const aiMesh* mesh = scene->mMeshes[it->second->mMeshes[k]];
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        const aiVector3D p = m * mesh->mVertices[v];
        b.Add(Vec3(p.x, p.y, p.z));
      }
    }
    return b;
  }
};

const char* Hint(ClipFormat format) { return format == ClipFormat::kFbx ? "fbx" : format == ClipFormat::kCollada ? "dae" : "glb"; }

TEST(CharacterFiles, ZUpAndArmatureRigsComeBackUprightWithTheirMeshInEveryFormat) {
  for (const char* name : {"mychar.dae", "mychar.bvh", "mychar.fbx", "mychar.glb", "mychar.x3d"}) {
    auto c = LoadCharacter(Sample(name));
    ASSERT_TRUE(c) << c.error().message;
    const Clip clip = Walk(c->skeleton);
    auto moved = RetargetClip(clip, *c);
    ASSERT_TRUE(moved) << moved.error().message;
    const bool has_mesh = !c->meshes.empty();
    for (ClipFormat format : {ClipFormat::kGlb, ClipFormat::kFbx, ClipFormat::kCollada}) {
      auto bytes = SerializeCharacterClip(*c, *moved, format);
      ASSERT_TRUE(bytes) << name << ": " << bytes.error().message;
      const std::string what = std::string(name) + " -> " + Hint(format);
      AssimpFile file(*bytes, Hint(format));
      ASSERT_NE(file.scene, nullptr) << what;
      // upright, Y up: the head's top 0.75 m above the hips, straight over them
      const auto top = file.Position(c->format == CharacterFormat::kX3d ? "skull_tip" : "HeadTop_End");
      const auto hips = file.Position(c->format == CharacterFormat::kX3d ? "humanoid_root" : "Hips");
      ASSERT_TRUE(top && hips) << what;
      EXPECT_NEAR(top->y() - hips->y(), 1.70 - 0.95, 1e-3) << what;
      EXPECT_NEAR(top->x() - hips->x(), 0.0, 1e-3) << what;
      EXPECT_NEAR(top->z() - hips->z(), 0.01, 1e-3) << what;  // the head 1 cm forward of the hips
      // (a glTF character is its own file, with Blender's Armature node as its skeleton's parent)
      if (c->format != CharacterFormat::kGltf) {
        EXPECT_FALSE(file.nodes.count("Armature")) << what;
      }
      // the character's own mesh
      std::size_t bones = 0, weights = 0, vertices = 0;
      std::set<std::string> bone_names;
      for (unsigned m = 0; m < file.scene->mNumMeshes; ++m) {
        const aiMesh* mesh = file.scene->mMeshes[m];
        vertices += mesh->mNumVertices;
        bones = std::max<std::size_t>(bones, mesh->mNumBones);
        for (unsigned b = 0; b < mesh->mNumBones; ++b) {
          bone_names.insert(mesh->mBones[b]->mName.C_Str());
          weights += mesh->mBones[b]->mNumWeights;
        }
      }
      EXPECT_FALSE(bone_names.count("Armature") || bone_names.count("Body")) << what;
      if (has_mesh) {
        EXPECT_GE(vertices, 176u) << what;
        EXPECT_GE(bones, 20u) << what;
        EXPECT_GT(weights, vertices) << what;  // vertices shared by two bones
      }
    }
  }
}
#endif

// Blender, three.js and Assimp play (or list) the first animation: imhap's comes first, and the
// character's own (its "Idle") stays
TEST(CharacterFiles, GltfCharacterPlaysImhapsAnimationFirstAndKeepsItsOwn) {
  auto c = LoadCharacter(Sample("mychar.glb"));
  ASSERT_TRUE(c) << c.error().message;
  auto moved = RetargetClip(Walk(c->skeleton), *c);
  ASSERT_TRUE(moved);
  for (ClipFormat format : {ClipFormat::kGlb, ClipFormat::kGltf}) {
    auto bytes = SerializeCharacterClip(*c, *moved, format);
    ASSERT_TRUE(bytes) << bytes.error().message;
    tinygltf::TinyGLTF loader;
    tinygltf::Model model;
    std::string error, warning;
    const bool ok = format == ClipFormat::kGlb
                        ? loader.LoadBinaryFromMemory(&model, &error, &warning,
                                                      reinterpret_cast<const unsigned char*>(bytes->data()), unsigned(bytes->size()))
                        : loader.LoadASCIIFromString(&model, &error, &warning, bytes->data(), unsigned(bytes->size()), "");
    ASSERT_TRUE(ok) << error;
    ASSERT_EQ(model.animations.size(), 2u);
    EXPECT_EQ(model.animations[0].name, "imhap");
    EXPECT_EQ(model.animations[1].name, "Idle");
    EXPECT_EQ(model.meshes.size(), 1u);  // the character's Body, untouched
    EXPECT_EQ(model.skins.size(), 1u);
  }
}

#ifdef IMHAP_HAVE_ASSIMP
// --with-scene: each box as a static mesh where the scene has it
void ExpectSceneMeshes(const std::string& bytes, ClipFormat format, const std::vector<ExportMesh>& expected,
                       const Vec3& lift, const std::string& what) {
  AssimpFile file(bytes, Hint(format));
  ASSERT_NE(file.scene, nullptr) << what;
  ASSERT_FALSE(expected.empty());
  for (const ExportMesh& mesh : expected) {
    Bounds want;
    for (const Vec3& p : mesh.positions) want.Add(p + lift);
    const auto got = file.MeshBounds(mesh.name);
    ASSERT_TRUE(got) << what << ": no mesh node " << mesh.name;
    IMHAP_EXPECT_VEC_NEAR(got->lo, want.lo, 1e-5);
    IMHAP_EXPECT_VEC_NEAR(got->hi, want.hi, 1e-5);
  }
}

TEST(CharacterFiles, WithSceneTheChairAndTheBoxesAreInTheExports) {
  // a stand-up: its chair, from the floor to the seat, behind the seat's front edge
  Skeleton skeleton = *BuildSkeleton(*MakePresetBody("adult-male"));
  const std::vector<ParamSetting> seat = {{"chair_height", "0.5"}};
  auto clip = GenerateMotion("stand-up", skeleton, seat, GenerateOptions{30.0});
  ASSERT_TRUE(clip) << clip.error().message;
  ASSERT_EQ(clip->chairs.size(), 1u);
  const std::vector<ExportMesh> chair = SceneMeshes(*clip);
  ASSERT_EQ(chair.size(), 1u);
  EXPECT_EQ(chair[0].name, "chair_seat");
  {
    Bounds b;
    for (const Vec3& p : chair[0].positions) b.Add(p);
    const Chair& c = clip->chairs[0];
    EXPECT_NEAR(b.lo.y(), 0.0, 1e-12);
    EXPECT_NEAR(b.hi.y(), 0.5, 1e-12);
    EXPECT_NEAR(b.hi.x() - b.lo.x(), c.width, 1e-9);  // facing +Z: width along x, depth along z
    EXPECT_NEAR(b.hi.z(), c.seat_front.z(), 1e-9);
    EXPECT_NEAR(b.hi.z() - b.lo.z(), c.depth, 1e-9);
  }
  ClipWriteOptions options;
  options.scene_meshes = chair;
  for (ClipFormat format : {ClipFormat::kGlb, ClipFormat::kFbx, ClipFormat::kCollada}) {
    auto bytes = SerializeClip(*clip, format, options);
    ASSERT_TRUE(bytes) << bytes.error().message;
    ExpectSceneMeshes(*bytes, format, chair, Vec3::Zero(), std::string("stand-up -> ") + Hint(format));
  }
  // a plan through the office: every obstacle and chair (seat and back) of the scene
  auto scene = LoadSceneFile(std::string(IMHAP_SOURCE_DIR) + "/examples/scenes/office.json");
  ASSERT_TRUE(scene) << scene.error().message;
  auto plan = PlanScene(*scene, skeleton);
  ASSERT_TRUE(plan) << plan.error().message;
  options.scene_meshes = SceneMeshes(plan->clip, &*scene);
  std::size_t chairs = 0;
  for (const SceneChair& c : scene->chairs) chairs += c.back_height > 0 ? 2 : 1;
  EXPECT_EQ(options.scene_meshes.size(), scene->obstacles.size() + chairs);
  for (ClipFormat format : {ClipFormat::kGlb, ClipFormat::kFbx, ClipFormat::kCollada}) {
    auto bytes = SerializeClip(plan->clip, format, options);
    ASSERT_TRUE(bytes) << bytes.error().message;
    ExpectSceneMeshes(*bytes, format, options.scene_meshes, Vec3::Zero(), std::string("office -> ") + Hint(format));
  }
  // on a character: the chair stands on the character's floor (its feet's rest height)
  for (const char* name : {"mychar.glb", "mychar.fbx"}) {
    auto c = LoadCharacter(Sample(name));
    ASSERT_TRUE(c);
    auto up = GenerateMotion("stand-up", c->skeleton, seat, GenerateOptions{30.0});
    ASSERT_TRUE(up) << up.error().message;
    auto moved = RetargetClip(*up, *c);
    ASSERT_TRUE(moved);
    ClipWriteOptions with;
    with.scene_meshes = SceneMeshes(*up);
    for (ClipFormat format : {ClipFormat::kGlb, ClipFormat::kFbx, ClipFormat::kCollada}) {
      auto bytes = SerializeCharacterClip(*c, *moved, format, with);
      ASSERT_TRUE(bytes) << bytes.error().message;
      ExpectSceneMeshes(*bytes, format, with.scene_meshes, Vec3(0, c->floor_height, 0),
                        std::string(name) + " stand-up -> " + Hint(format));
    }
  }
}
#endif

}  // namespace
}  // namespace imhap

namespace imhap {
namespace {

// a damaged skin in a Collada or FBX character costs its mesh at worst, never the skeleton
TEST(CharacterFiles, DamagedSkinsLeaveTheSkeletonReadable) {
  const std::string dae = *ReadFile(Sample("mychar.dae"));
  auto replace_all = [](std::string text, const std::string& from, const std::string& to) {
    for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
      text.replace(at, from.size(), to);
    return text;
  };
  const std::vector<std::string> damaged = {
      replace_all(dae, "offset=\"1\"", "offset=\"-7\""),
      replace_all(dae, "offset=\"1\"", "offset=\"100000\""),
      replace_all(dae, "<vcount>", "<vcount>99999999 "),
      replace_all(dae, "0 0 0 1</float_array>", "0 0 0 nan</float_array>"),
      replace_all(dae, "<v>", "<v>-3 -4 77777 88888 "),
      replace_all(dae, "#Armature_Body-skin", "#nothing"),
      replace_all(dae, "<p>", "<p>1e300 -1 "),
  };
  for (std::size_t i = 0; i < damaged.size(); ++i) {
    ASSERT_NE(damaged[i], dae) << i;
    auto c = LoadCharacterFromBytes(damaged[i], "damaged.dae");
    ASSERT_TRUE(c) << i << ": " << c.error().message;
    EXPECT_NEAR(c->skeleton.stature, 1.681, 0.005) << i;
    for (const ExportMesh& mesh : c->meshes)
      for (const Vec3& p : mesh.positions) EXPECT_TRUE(p.allFinite()) << i;
  }
}

}  // namespace
}  // namespace imhap
