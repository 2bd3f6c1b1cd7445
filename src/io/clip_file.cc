#include "imhap/io/clip_file.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>

#include "imhap/io/clip_json.h"
#include "imhap/io/collada.h"
#include "imhap/io/fbx.h"
#include "imhap/io/gltf.h"

namespace imhap {
namespace {

bool EndsWithNoCase(std::string_view s, std::string_view suffix) {
  if (s.size() < suffix.size()) return false;
  for (std::size_t i = 0; i < suffix.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i]) return false;
  }
  return true;
}

struct FormatEntry {
  ClipFormat format;
  std::string_view extension;
};
constexpr std::array<FormatEntry, 7> kFormats = {{{ClipFormat::kJson, "json"},
                                                  {ClipFormat::kBvh, "bvh"},
                                                  {ClipFormat::kGlb, "glb"},
                                                  {ClipFormat::kGltf, "gltf"},
                                                  {ClipFormat::kFbx, "fbx"},
                                                  {ClipFormat::kCollada, "dae"},
                                                  {ClipFormat::kX3d, "x3d"}}};

// --- Euler angles in any channel order ------------------------------------------------------

Quat AxisRotation(int axis, double angle) {
  return Quat(Eigen::AngleAxisd(angle, Vec3::Unit(axis)));
}

double Unwrap(double angle, double previous) {
  return angle + 2.0 * kPi * std::round((previous - angle) / (2.0 * kPi));
}

// Angles (a, b, c) with q = R_axes[0](a) * R_axes[1](b) * R_axes[2](c), the solution nearest
// `previous` (each angle unwrapped by whole turns; of the two Euler solutions the closer one).
Vec3 EulerNear(const Quat& q, const std::array<int, 3>& axes, const Vec3& previous) {
  const Eigen::Matrix3d m = q.normalized().toRotationMatrix();
  const Vec3 e = m.eulerAngles(axes[0], axes[1], axes[2]);
  // the other solution of the same rotation: (a + pi, pi - b, c + pi) for three different axes
  // (Tait-Bryan), (a + pi, -b, c + pi) for a repeated first and last axis (proper Euler); keep
  // the candidates that reproduce q
  const bool proper = axes[0] == axes[2];
  const std::array<Vec3, 3> candidates = {e, Vec3(e[0] + kPi, (proper ? 0.0 : kPi) - e[1], e[2] + kPi),
                                          Vec3(e[0] - kPi, (proper ? 0.0 : -kPi) - e[1], e[2] - kPi)};
  Vec3 best = e;
  double best_distance = std::numeric_limits<double>::infinity();
  for (const Vec3& c : candidates) {
    const Quat back = AxisRotation(axes[0], c[0]) * AxisRotation(axes[1], c[1]) * AxisRotation(axes[2], c[2]);
    if (back.angularDistance(q) > 1e-6) continue;
    const Vec3 u(Unwrap(c[0], previous[0]), Unwrap(c[1], previous[1]), Unwrap(c[2], previous[2]));
    const double distance = (u - previous).squaredNorm();
    if (distance < best_distance) best_distance = distance, best = u;
  }
  return best;
}

void AppendNumber(std::string* out, double v, int decimals) {
  char buffer[48];
  const double tiny = 0.5 * std::pow(10.0, -decimals);
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, std::abs(v) < tiny ? 0.0 : v);
  *out += buffer;
}

// decimals that keep 1e-8 m for a length unit
int LengthDecimals(double metres_per_unit) {
  return std::clamp(int(std::ceil(8.0 + std::log10(metres_per_unit))), 2, 12);
}

struct BvhChannels {
  std::vector<std::string> names;
  std::array<int, 3> position_index{-1, -1, -1};  // channel slot of X, Y, Z position, -1 if none
  std::array<int, 3> rotation_axes{};             // axes of the rotation channels in order
  std::array<int, 3> rotation_slot{};             // their slots
  int rotation_count = 0;
};

BvhChannels ChannelsOf(const std::vector<std::string>& names) {
  BvhChannels c;
  c.names = names;
  for (int i = 0; i < int(names.size()); ++i) {
    const std::string& n = names[i];
    if (n.size() < 2) continue;
    const int axis = n[0] == 'X' ? 0 : n[0] == 'Y' ? 1 : n[0] == 'Z' ? 2 : -1;
    if (axis < 0) continue;
    if (n.substr(1) == "position") {
      c.position_index[axis] = i;
    } else if (n.substr(1) == "rotation" && c.rotation_count < 3) {
      c.rotation_axes[c.rotation_count] = axis;
      c.rotation_slot[c.rotation_count] = i;
      ++c.rotation_count;
    }
  }
  return c;
}

}  // namespace

Expected<ClipFormat> ClipFormatOf(std::string_view path) {
  for (const FormatEntry& f : kFormats) {
    if (EndsWithNoCase(path, "." + std::string(f.extension))) return f.format;
  }
  return MakeError(ErrorCode::kInvalidArgument, "-o " + std::string(path) +
                                                    ": unsupported output format (supported: .bvh, .json, .glb, "
                                                    ".gltf, .fbx, .dae, .x3d)");
}

std::string_view ClipFormatName(ClipFormat format) {
  for (const FormatEntry& f : kFormats) {
    if (f.format == format) return f.extension;
  }
  return "json";
}

Expected<std::string> ExportToBvh(const Export& ex, const BvhLayout& layout) {
  const Rig& rig = ex.rig;
  const int n = rig.size();
  const double scale = 1.0 / layout.metres_per_unit;
  const int decimals = LengthDecimals(layout.metres_per_unit);
  std::vector<BvhChannels> channels(n);
  std::vector<std::vector<int>> children(n);
  for (int i = 0; i < n; ++i) {
    const RigJoint& joint = rig.joints[i];
    if (joint.parent >= 0) children[joint.parent].push_back(i);
    if (joint.end_site) continue;
    if (i < int(layout.channels.size()) && !layout.channels[i].empty()) {
      channels[i] = ChannelsOf(layout.channels[i]);
    } else if (joint.parent < 0) {
      channels[i] = ChannelsOf({"Xposition", "Yposition", "Zposition", "Yrotation", "Xrotation", "Zrotation"});
    } else if (std::any_of(ex.frames.begin(), ex.frames.end(), [&](const RigFrame& f) {
                 return (f.translations[i] - joint.rest_translation).norm() > 1e-9;
               })) {
      // a joint the motion moves (the hips under a ground root bone)
      channels[i] = ChannelsOf({"Xposition", "Yposition", "Zposition", "Xrotation", "Zrotation", "Yrotation"});
    } else {
      channels[i] = ChannelsOf({"Xrotation", "Zrotation", "Yrotation"});
    }
  }
  // what the frames move must have channels
  for (int i = 0; i < n; ++i) {
    if (rig.joints[i].end_site) continue;
    const BvhChannels& c = channels[i];
    const bool has_position = c.position_index[0] >= 0 && c.position_index[1] >= 0 && c.position_index[2] >= 0;
    for (const RigFrame& frame : ex.frames) {
      if (c.rotation_count < 3 && frame.rotations[i].angularDistance(Quat::Identity()) > 1e-9) {
        return MakeError(ErrorCode::kInvalidArgument, "BVH: joint '" + rig.joints[i].name + "' has " +
                                                          std::to_string(c.rotation_count) +
                                                          " rotation channels, and the motion turns it");
      }
      if (!has_position && (frame.translations[i] - rig.joints[i].rest_translation).norm() > 1e-9) {
        return MakeError(ErrorCode::kInvalidArgument, "BVH: joint '" + rig.joints[i].name +
                                                          "' has no position channels, and the motion moves it");
      }
    }
  }

  // the hierarchy, depth first; the MOTION lines follow the same order
  std::string out = "HIERARCHY\n";
  std::vector<int> order;
  auto write = [&](auto&& self, int joint, int depth) -> void {
    const std::string indent(depth, '\t');
    const RigJoint& j = rig.joints[joint];
    if (j.end_site) {
      out += indent + "End Site\n" + indent + "{\n" + indent + "\tOFFSET ";
    } else {
      out += indent + (j.parent < 0 ? "ROOT " : "JOINT ") + j.name + "\n" + indent + "{\n" + indent + "\tOFFSET ";
      order.push_back(joint);
    }
    for (int a = 0; a < 3; ++a) {
      if (a) out += ' ';
      AppendNumber(&out, j.rest_translation[a] * scale, decimals);
    }
    out += "\n";
    if (!j.end_site) {
      out += indent + "\tCHANNELS " + std::to_string(channels[joint].names.size());
      for (const std::string& c : channels[joint].names) out += " " + c;
      out += "\n";
    }
    for (int child : children[joint]) self(self, child, depth + 1);
    out += indent + "}\n";
  };
  for (int i = 0; i < n; ++i) {
    if (rig.joints[i].parent < 0) write(write, i, 0);
  }
  out += "MOTION\nFrames: " + std::to_string(ex.frames.size()) + "\n";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "Frame Time: %.8f\n", 1.0 / ex.fps);
  out += buffer;
  std::vector<Vec3> previous(n, Vec3::Zero());
  std::vector<double> values;
  for (const RigFrame& frame : ex.frames) {
    bool first = true;
    for (int joint : order) {
      const BvhChannels& c = channels[joint];
      values.assign(c.names.size(), 0.0);
      const Vec3 moved = frame.translations[joint] - rig.joints[joint].rest_translation;
      for (int a = 0; a < 3; ++a) {
        if (c.position_index[a] >= 0) values[c.position_index[a]] = moved[a] * scale;
      }
      if (c.rotation_count == 3) {
        const Vec3 e = EulerNear(frame.rotations[joint], c.rotation_axes, previous[joint]);
        previous[joint] = e;
        for (int k = 0; k < 3; ++k) values[c.rotation_slot[k]] = RadiansToDegrees(e[k]);
      }
      for (std::size_t k = 0; k < values.size(); ++k) {
        if (!first) out += ' ';
        first = false;
        const bool position = c.names[k][1] == 'p';
        AppendNumber(&out, values[k], position ? decimals : 6);
      }
    }
    out += '\n';
  }
  return out;
}

Expected<std::string> SerializeExport(const Export& ex, ClipFormat format, const ClipWriteOptions& options) {
  switch (format) {
    case ClipFormat::kJson:
      return MakeError(ErrorCode::kInvalidArgument,
                       "JSON clips are imhap's own skeleton: write a character's motion as .bvh, .glb, .gltf, .fbx, "
                       ".dae or .x3d");
    case ClipFormat::kBvh:
      return ExportToBvh(ex, BvhLayout{options.bvh_units == BvhUnits::kCentimetres ? 0.01 : 1.0, {}});
    case ClipFormat::kGlb:
    case ClipFormat::kGltf:
      return ExportToGltf(ex, GltfWriteOptions{format == ClipFormat::kGlb});
    case ClipFormat::kFbx:
      return ExportToFbx(ex);
    case ClipFormat::kCollada:
      return ExportToCollada(ex);
    case ClipFormat::kX3d:
      return ExportToX3d(ex, X3dWriteOptions{options.hanim_version});
  }
  return MakeError(ErrorCode::kInvalidArgument, "unknown output format");
}

Expected<std::string> SerializeClip(const Clip& clip, ClipFormat format, const ClipWriteOptions& options) {
  if (format == ClipFormat::kJson) return ClipToJson(clip);
  if (format == ClipFormat::kBvh && options.root_motion == RootMotion::kHips) {
    return ClipToBvh(clip, BvhWriteOptions{options.bvh_units});
  }
  ExportOptions export_options;
  export_options.root_motion = options.root_motion;
  // (a BVH has no visible body)
  export_options.shapes = format != ClipFormat::kBvh;
  Export ex = MakeExport(clip, export_options);
  ex.meshes.insert(ex.meshes.end(), options.scene_meshes.begin(), options.scene_meshes.end());
  return SerializeExport(ex, format, options);
}

}  // namespace imhap
