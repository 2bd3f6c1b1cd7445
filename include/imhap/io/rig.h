// Rigs and their animation: the one form every interchange writer (glTF, FBX, Collada, X3D, BVH)
// takes and every character reader gives.
//
// A Rig is a joint hierarchy with rest transforms, as an interchange file stores it: each joint
// has a rest translation and a rest rotation relative to its parent (imhap's own rig has every
// rest rotation at identity; a character read from a file may have any). An Export is a rig plus
// one animation of it: per frame, every joint's local transform, which *replaces* the rest
// transform (it is not applied on top of it), plus imhap's own tracks (foot contacts, keyframes,
// motions, centre of mass) and, optionally, a simple visible body (one capsule per segment).
//
// Frames and units: the file frame is imhap's world (Y up, the character starting to face +Z,
// +X its left); lengths in metres; rotations as unit quaternions. Writers convert to a file's own
// units and axes at the file boundary and say so in the file.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "imhap/core/clip.h"
#include "imhap/core/expected.h"

namespace imhap {

struct RigJoint {
  std::string name;
  int parent = -1;                        // index into Rig::joints; -1 for a root
  Vec3 rest_translation = Vec3::Zero();   // m, the joint's origin in its parent's frame (root: world)
  Quat rest_rotation = Quat::Identity();  // the joint's rest orientation in its parent's frame
  bool end_site = false;                  // a tip with no animation of its own (a BVH End Site)
  int hanim = -1;                         // the H-Anim LOA 1 joint (Index(Joint)) it is, -1 if none
};

struct Rig {
  std::string name;
  std::vector<RigJoint> joints;  // parents before children

  int size() const { return int(joints.size()); }
  // index of the joint named `name`, -1 if none
  int Find(std::string_view name) const;
  // index of the rig joint that is H-Anim joint `joint`, -1 if none
  int FindHAnim(Joint joint) const;
};

// One frame of an animation: every joint's local transform (end sites keep their rest values).
struct RigFrame {
  std::vector<Vec3> translations;  // m, per joint, in the parent's frame
  std::vector<Quat> rotations;     // per joint, relative to the parent's frame
};

// A capsule fixed to a joint, for a visible body: every point within `radius` of the segment a-b.
struct SegmentShape {
  int joint = 0;           // rig joint index the capsule moves with
  std::string segment;     // H-Anim segment name ("l_thigh")
  Vec3 a = Vec3::Zero();   // m, axis ends in the joint's frame
  Vec3 b = Vec3::Zero();
  double radius = 0.0;     // m
};

// A per-frame on/off track, e.g. a foot contact ("l_heel": 1 while the heel is planted).
struct FlagTrack {
  std::string name;
  std::vector<std::uint8_t> values;  // one per frame, 0 or 1
};

struct ExportKeyframe {
  int frame = 0;
  std::string name;     // "K2"
  std::string motion;   // "stand-up"
};

struct ExportMotion {
  std::string motion;   // "walk"
  int first_frame = 0;
  int last_frame = 0;   // inclusive
};

// A triangle mesh carried into an export: a character's own skinned mesh (read from its file), or
// a static piece of the scene (a chair, a box; `--with-scene`). Positions are in the file frame
// (metres) with the rig at its rest pose; a skinned mesh is bound at that rest pose.
struct VertexWeight {
  int joint = 0;        // rig joint index
  double weight = 0.0;  // the vertex's weights sum to 1
};
struct ExportMesh {
  std::string name;
  std::vector<Vec3> positions;                  // m
  std::vector<std::array<int, 3>> triangles;    // vertex indices, counter-clockwise seen from outside
  std::vector<std::vector<VertexWeight>> weights;  // per vertex; empty: a static mesh
  Vec3 color = Vec3(0.7, 0.7, 0.7);             // diffuse colour, 0..1
  bool skinned() const { return !weights.empty(); }
};

// A static box as an ExportMesh: 24 vertices (flat faces), 12 triangles; `size` the full extents
// along the box's own axes, turned by `rotation` and centred on `center`.
ExportMesh BoxMesh(const std::string& name, const Vec3& center, const Vec3& size, const Quat& rotation,
                   const Vec3& color = Vec3(0.7, 0.7, 0.7));

struct Scene;
// The static meshes `--with-scene` adds to glTF, FBX and Collada exports, in imhap's world: each
// chair as its seat block from the floor to the seat (named "<chair>_seat") and its backrest
// ("<chair>_back", when it has one), each obstacle of the scene as its box (named after it).
// The chairs are the scene's when `scene` is given (a plan), else the clip's ("chair", "chair_2"
// ...: a clip's chairs have no backrest).
std::vector<ExportMesh> SceneMeshes(const Clip& clip, const Scene* scene = nullptr);

struct Export;
// Turns a whole export by `rotation` about the origin (the roots' rest and animated transforms,
// the meshes, the CoM): e.g. a Z-up rig made Y up.
void RotateExport(Export* ex, const Quat& rotation);

// How the character's travel over the ground is carried (docs/formats.md, "Root motion").
enum class RootMotion {
  kHips,        // on the hips (humanoid_root), the default: the root joint carries the world path
  kGroundRoot,  // on an added root bone "root" on the ground under the hips, facing the hips'
                // heading; humanoid_root is its child and keeps only height, sway and tilt
  kInPlace,     // none: the hips' horizontal position stays at the origin (heading is kept)
};

// "hips", "ground", "in-place"; the error names the value and the choices.
Expected<RootMotion> ParseRootMotion(std::string_view text);
std::string_view RootMotionName(RootMotion root_motion);

struct Export {
  Rig rig;
  double fps = 60.0;
  std::vector<RigFrame> frames;          // frames[i] is at time i / fps
  std::vector<Vec3> com;                 // m, world, per frame (may be empty)
  std::vector<FlagTrack> contacts;       // one per contact site, per frame
  std::vector<ExportKeyframe> keyframes;
  std::vector<ExportMotion> motions;
  std::vector<SegmentShape> shapes;      // empty: no visible body
  std::vector<ExportMesh> meshes;        // a character's own meshes and the scene's (glTF, FBX, Collada)
  RootMotion root_motion = RootMotion::kHips;
  std::string generator = "imhap";       // "imhap 0.1.0", for the files' asset/creator fields
  double stature = 0.0;                  // m, the body's rest height (0 if unknown)

  int frame_count() const { return int(frames.size()); }
  double duration() const { return frames.empty() ? 0.0 : (frames.size() - 1) / fps; }
};

struct ExportOptions {
  RootMotion root_motion = RootMotion::kHips;
  bool end_sites = true;  // add the tips (toe, hand, skull top) as end-site joints
  bool shapes = true;     // add the capsule body (collision.h's model)
};

// imhap's own rig for a clip: the 18 LOA 1 joints named as in H-Anim 2.0 (kJointNames), rest
// rotations at identity and rest translations the skeleton's offsets (the root's: its rest
// position), then the end sites "l_toe_tip", "r_toe_tip", "l_hand_tip", "r_hand_tip",
// "skull_tip" (named after their sites); with RootMotion::kGroundRoot a joint "root" first.
// Frames: the clip's local rotations; translations the offsets, the root's its world position
// (or as the root-motion option moves it). Contacts, keyframes, motions, CoM and the capsule
// shapes come from the clip.
Export MakeExport(const Clip& clip, const ExportOptions& options = {});

// The rest pose as a frame (every joint at its rest transform).
RigFrame RestFrame(const Rig& rig);

// World position and orientation of every joint in a frame: world_from_joint =
// world_from_parent * T(translation) * R(rotation).
struct RigWorld {
  std::vector<Vec3> positions;
  std::vector<Quat> orientations;
};
RigWorld RigWorldTransforms(const Rig& rig, const RigFrame& frame);

}  // namespace imhap
