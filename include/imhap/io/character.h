// Characters from files: a skeleton read from BVH, glTF/GLB, FBX, Collada or X3D H-Anim, its
// joints mapped to H-Anim LOA 1 by name, its segment lengths measured into a body, and motions
// generated for that body written back onto the character in its own rest pose and joint frames.
// See docs/characters.md.
//
// How a motion is moved onto the character (RetargetClip): the clip is generated for the
// measured body, so every segment has the character's length. Each mapped joint of the
// character then takes the world rotation of its H-Anim joint, corrected by the fixed rotation
// that turns the character's rest bone (toward the next mapped joint) onto imhap's rest bone
// (arms hanging, legs straight); joints that are not mapped keep their rest rotation relative to
// their parent. The hips are placed where imhap's are, and each leg is finally solved so that the
// ankle is exactly where imhap's is (two-bone IK with imhap's knee as the pole), which keeps the
// feet planted however the character's offsets differ from imhap's idealised ones.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "imhap/core/body.h"
#include "imhap/core/clip.h"
#include "imhap/core/expected.h"
#include "imhap/io/clip_file.h"
#include "imhap/io/rig.h"

namespace imhap {

enum class CharacterFormat { kBvh, kGltf, kFbx, kCollada, kX3d };

// the points a mapping names: the 18 joints, then the tips (skull_tip, toe tips, hand tips)
inline constexpr int kMappedTipCount = 5;
inline constexpr int kMappedPointCount = kJointCount + kMappedTipCount;
inline constexpr std::array<Site, kMappedTipCount> kMappedTips = {Site::kSkullTip, Site::kLToeTip, Site::kRToeTip,
                                                                  Site::kLHandTip, Site::kRHandTip};

// Which rig joint is which H-Anim point.
struct JointMapping {
  std::array<int, kMappedPointCount> joints{};  // rig joint per point (Joint index, then tips), -1 if none
  std::string table;                            // "H-Anim", "Mixamo", "CMU BVH", ..., "+ mapping file"
  JointMapping() { joints.fill(-1); }
  int operator[](Joint joint) const { return joints[Index(joint)]; }
};

// the H-Anim joints a character must have for imhap to move it
inline constexpr std::array<Joint, 7> kRequiredJoints = {Joint::kHumanoidRoot, Joint::kLHip, Joint::kLKnee,
                                                         Joint::kLTalocrural, Joint::kRHip, Joint::kRKnee,
                                                         Joint::kRTalocrural};

struct CharacterReadOptions {
  // the file's length unit in metres; default: the file's own (glTF, X3D: metres; FBX: its
  // UnitScaleFactor; Collada: its <unit>; BVH: guessed from the height, see docs/characters.md)
  std::optional<double> metres_per_unit;
  std::string mapping_file;  // a JSON mapping file (docs/characters.md) added to the name tables
  std::optional<double> mass;  // kg, the body's mass (default: the adult-male preset's, scaled)
};

struct Character {
  std::string source;
  CharacterFormat format = CharacterFormat::kBvh;
  Rig rig;                          // in metres, in the file's frame
  double metres_per_unit = 1.0;     // the file's unit
  std::string unit_reason;          // where the unit came from
  JointMapping mapping;
  std::vector<std::vector<std::string>> bvh_channels;  // BVH: the file's channels per rig joint
  std::vector<int> gltf_nodes;                          // glTF: the node of each rig joint
  std::string source_bytes;                             // glTF: the file, to add the animation to
  // FBX, Collada: the file's skinned meshes (metres, the rig's frame, at its rest pose, weights on
  // the rig's joints), written into FBX, Collada and glTF outputs
  std::vector<ExportMesh> meshes;
  // measured
  BodyDescription body;             // the body the motions are generated for
  Skeleton skeleton;                // BuildSkeleton(body)
  Quat file_from_imhap = Quat::Identity();  // turns imhap's world into the file's (its up and facing)
  double floor_height = 0.0;        // m, the file's floor under imhap's y = 0 (its rest feet's height)
  std::vector<std::string> notes;   // what was estimated rather than measured
};

// Reads a character's skeleton (.bvh .glb .gltf .fbx .dae .x3d), maps its joints, measures its
// body. Errors name the file and what is wrong: an unreadable file, a missing required joint
// (naming it and the names looked for), a bad mapping file, proportions no body can have.
Expected<Character> LoadCharacter(const std::string& path, const CharacterReadOptions& options = {});

// The same from a file's bytes; `path`'s extension says the format (and names it in errors).
Expected<Character> LoadCharacterFromBytes(std::string_view bytes, const std::string& path,
                                           const CharacterReadOptions& options = {});

// The character format of a path by its extension; the error lists the supported ones.
Expected<CharacterFormat> CharacterFormatOf(std::string_view path);

// The name tables (H-Anim 2.0 and 1.1, Mixamo, CMU-style BVH, Blender metarig/Rigify, Unreal,
// VRM/Unity): the best-matching table's mapping of `rig`'s joints, or the empty mapping.
JointMapping MapJointsByName(const Rig& rig);

// The names of the built-in tables, in the order they are tried.
std::vector<std::string> MappingTableNames();

// A motion generated for character.skeleton, moved onto the character: its rig, every frame's
// local transforms, the clip's tracks. `root_motion` kHips or kInPlace (a character keeps its
// own joints: no root bone is added).
Expected<Export> RetargetClip(const Clip& clip, const Character& character,
                              RootMotion root_motion = RootMotion::kHips);

// The bytes of a retargeted motion in `format`: for a character read from that format, the
// character's own file animated (glTF: the source file with the animation added first; BVH: its
// hierarchy, channels and unit); otherwise the character's rig and meshes in the format's writer,
// turned Y up when the file was not (a Z-up BVH). `options.scene_meshes` (imhap's world) are
// put where the character stands in them.
Expected<std::string> SerializeCharacterClip(const Character& character, const Export& retargeted, ClipFormat format,
                                             const ClipWriteOptions& options = {});

// What `imhap inspect` prints: joints, mapping, measured lengths, what is missing (JSON text).
std::string CharacterReportJson(const Character& character);

// A character file's joints and mapping when LoadCharacter fails on a missing joint, for
// `imhap inspect` to show what was found: the rig and the best mapping, or the read error.
struct CharacterScan {
  std::string source;
  Rig rig;
  JointMapping mapping;
  std::vector<std::string> missing;  // required H-Anim joints with no match
};
Expected<CharacterScan> ScanCharacter(const std::string& path, const CharacterReadOptions& options = {});

}  // namespace imhap
