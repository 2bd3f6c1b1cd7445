// Writing a clip in any of imhap's output formats, chosen by the file name's extension.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "imhap/core/clip.h"
#include "imhap/core/expected.h"
#include "imhap/io/bvh.h"
#include "imhap/io/rig.h"
#include "imhap/io/x3d.h"

namespace imhap {

enum class ClipFormat { kJson, kBvh, kGlb, kGltf, kFbx, kCollada, kX3d };

// The format of an output path by its extension (.json .bvh .glb .gltf .fbx .dae .x3d, any case);
// the error names the path and the supported extensions.
Expected<ClipFormat> ClipFormatOf(std::string_view path);

// "json", "bvh", "glb", "gltf", "fbx", "dae", "x3d"
std::string_view ClipFormatName(ClipFormat format);

struct ClipWriteOptions {
  BvhUnits bvh_units = BvhUnits::kCentimetres;
  RootMotion root_motion = RootMotion::kHips;  // every format but JSON, which keeps world positions
  HAnimVersion hanim_version = HAnimVersion::k20;  // X3D's joint and segment names
  // static meshes of the scene (chairs, boxes; `--with-scene`) in imhap's world, added to glTF,
  // FBX and Collada outputs (SceneMeshes in rig.h)
  std::vector<ExportMesh> scene_meshes;
};

// The bytes of `clip` in `format`. Deterministic.
Expected<std::string> SerializeClip(const Clip& clip, ClipFormat format, const ClipWriteOptions& options = {});

// The bytes of an export (a rig and its animation, e.g. a character's) in `format`; JSON is not
// one of them (a JSON clip is imhap's own skeleton). BVH keeps the rig's joints, with 6 channels
// on the roots and 3 rotation channels (Z, X, Y order) on the others.
Expected<std::string> SerializeExport(const Export& ex, ClipFormat format, const ClipWriteOptions& options = {});

// How ExportToBvh lays a rig out.
struct BvhLayout {
  double metres_per_unit = 0.01;  // the file's length unit: 0.01 for centimetres
  // channel names per rig joint ("Xposition" ... "Zrotation"), e.g. as a character's own BVH file
  // has them; empty (or an empty list for a joint) gives the default: 6 channels on roots
  // (Xposition Yposition Zposition Yrotation Xrotation Zrotation) and 3 on the others
  // (Xrotation Zrotation Yrotation), as ClipToBvh writes
  std::vector<std::vector<std::string>> channels;
};

// BVH of any rig: the hierarchy depth first, the rest translations as OFFSETs, end sites as End
// Site blocks; each frame's local rotations as Euler angles in the joint's channel order
// (unwrapped for continuity), a root's position channels as its translation minus its OFFSET.
// BVH has no rest rotations: a rig with some is written with its frames' full local rotations,
// which animates it exactly, but its zero pose is then not the rig's rest pose. Fails when a
// joint that the frames rotate has fewer than three rotation channels, or a joint whose
// translation the frames change has no position channels.
Expected<std::string> ExportToBvh(const Export& ex, const BvhLayout& layout = {});

}  // namespace imhap
