// BVH (Biovision hierarchy) writing and reading.
//
// Written files: joints named as in H-Anim 2.0, the root with 6 channels (Xposition Yposition
// Zposition Yrotation Xrotation Zrotation: heading, then pitch, then roll) and every other joint
// with 3 (Xrotation Zrotation Yrotation: flexion first, so that it may pass 90 degrees), each
// rotation the product of the channels in their order, in degrees; Y up, the character facing +Z;
// lengths in centimetres (default) or metres; End Sites at the toe tips, hand tips and skull top.
// The root's OFFSET is zero and its position channels are world positions.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "imhap/core/clip.h"
#include "imhap/core/expected.h"

namespace imhap {

enum class BvhUnits { kCentimetres, kMetres };

struct BvhWriteOptions {
  BvhUnits units = BvhUnits::kCentimetres;
};

// Serialises the clip as BVH text. Deterministic.
std::string ClipToBvh(const Clip& clip, const BvhWriteOptions& options = {});

// A parsed BVH file, in the file's own units.
struct BvhJoint {
  std::string name;   // "End Site" joints are named "<parent>_end"
  int parent = -1;
  Vec3 offset = Vec3::Zero();
  std::vector<std::string> channels;  // e.g. "Xposition", "Zrotation"
  int first_channel = 0;              // index of its first value in a frame
  bool end_site = false;
};

struct BvhMotion {
  std::vector<BvhJoint> joints;      // parents before children
  double frame_time = 0.0;           // s
  int channel_count = 0;
  std::vector<std::vector<double>> frames;  // frame -> channel values
};

// Parses BVH text; errors give "source:line: what was expected".
Expected<BvhMotion> ParseBvh(std::string_view text, const std::string& source);

// World positions of every joint (End Sites included) at a frame, in the file's units:
// world_from_joint = world_from_parent * T(offset + position channels) * R(rotation channels in
// their listed order).
std::vector<Vec3> BvhWorldPositions(const BvhMotion& motion, int frame);

}  // namespace imhap
