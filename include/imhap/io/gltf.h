// glTF 2.0 (.gltf and .glb) writing, and reading a character's skeleton from a glTF file.
// See docs/formats/gltf.md.
//
// glTF's frame is imhap's world (Y up, metres, the character facing +Z, +X its left), so nothing
// is converted: a file's node translations are metres and its rotations are imhap's.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "imhap/core/expected.h"
#include "imhap/io/rig.h"

namespace imhap {

struct GltfWriteOptions {
  bool binary = true;                  // .glb; false: .gltf JSON with the buffers embedded as data URIs
  std::string animation_name = "imhap";  // the name of the animation written (or added)
  int capsule_segments = 10;           // vertices around each capsule of the body mesh, 3..64
  int capsule_rings = 3;               // rings per hemisphere (the last is the equator), 1..16
};

// Serialises an export as glTF 2.0: one node per rig joint (end sites included) with its rest
// transform, a skin over them with the rest pose as bind pose, the shapes as one skinned mesh
// (rigid weights; none when `ex.shapes` is empty), one animation (LINEAR; a rotation channel per
// joint that is not an end site, a translation channel per joint whose translation leaves its rest
// value) and imhap's tracks (frame rate, contacts, keyframes, motions, CoM) in the animation's
// `extras`. Deterministic bytes. Fails on an export that is not consistent (frame sizes, parents,
// fps, a non-finite value).
Expected<std::string> ExportToGltf(const Export& ex, const GltfWriteOptions& options = {});

// A character's skeleton found in a glTF file.
struct GltfCharacter {
  Rig rig;                  // the joints of the first skin (or the node tree), rest transforms in the world frame
  std::vector<int> nodes;   // glTF node index of each rig joint (nodes[i] is rig joint i)
  // the meshes skinned with the first skin, at the rig's rest pose, weights on the rig's joints
  // (for writing the character in other formats; its own glTF keeps them as they are)
  std::vector<ExportMesh> meshes;
};

// Reads the skeleton of a .gltf or .glb file's bytes. The joints are the first skin's (without a
// skin: every node of the default scene), parents before children, named after their nodes
// ("node_<index>" when unnamed). Rest transforms are in the world frame: the nodes above the top
// joint (an "Armature" node) are folded into the root's rest transform, nodes between two joints
// into the child's, and uniform node scales into the translations below them (a non-uniform or
// negative scale is refused, naming the node). A joint is an end site when its node carries
// `"extras": {"end_site": true}` (as ExportToGltf writes them). `hanim` is left at -1.
// `source` is the file's path: errors name it, and external buffers (relative URIs) are read from
// its folder. Never crashes on malformed input: errors say what tinygltf or the check reported.
Expected<GltfCharacter> ReadGltfCharacter(std::string_view bytes, const std::string& source);

// The source file's bytes with `ex`'s animation added (one more animation, named
// `options.animation_name`; meshes, skins, materials, images and the other animations kept).
// `ex.rig` must be the character's rig and `nodes` its glTF nodes (from ReadGltfCharacter): its
// joints' world transforms are written as the nodes' local transforms under the file's own node
// tree (undoing what ReadGltfCharacter folded in). The data goes to buffer 0 for .glb output (the
// BIN chunk) and to a new embedded buffer for .gltf output; every buffer of a .gltf output is
// embedded as a data URI. Written as .glb when `options.binary`.
Expected<std::string> AddAnimationToGltf(std::string_view source_bytes, const std::string& source,
                                         const std::vector<int>& nodes, const Export& ex,
                                         const GltfWriteOptions& options = {});

}  // namespace imhap
