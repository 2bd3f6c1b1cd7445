#include "imhap/io/character.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include <pugixml.hpp>


#include "imhap/core/format.h"
#include "imhap/core/kinematics.h"
#include "imhap/core/leg_ik.h"
#include "imhap/io/atomic_file.h"
#include "imhap/io/bvh.h"
#include "imhap/io/fbx_read.h"
#include "imhap/io/gltf.h"
#include "imhap/io/x3d.h"
#include "json_util.h"

namespace imhap {
namespace {

using detail::Json;

// --- names ----------------------------------------------------------------------------------

// a name as the tables compare it: the part after any namespace ("mixamorig:Hips", "Armature|
// Hips"), without a "DEF-"/"ORG-" Rigify prefix, lower case, without '_', '.', '-' and spaces
std::string NormalizedName(std::string_view name) {
  std::size_t start = 0;
  for (std::size_t i = 0; i < name.size(); ++i)
    if (name[i] == ':' || name[i] == '|') start = i + 1;
  std::string_view rest = name.substr(start);
  for (std::string_view prefix : {"DEF-", "ORG-", "MCH-"})
    if (rest.substr(0, prefix.size()) == prefix) rest.remove_prefix(prefix.size());
  // "mixamorig_Hips", "mixamorig1_Hips"
  if (rest.size() > 9 && rest.substr(0, 9) == "mixamorig") {
    std::size_t i = 9;
    while (i < rest.size() && std::isdigit(static_cast<unsigned char>(rest[i]))) ++i;
    if (i < rest.size() && rest[i] == '_') rest.remove_prefix(i + 1);
  }
  std::string out;
  for (char c : rest) {
    if (c == '_' || c == '.' || c == '-' || c == ' ') continue;
    out += char(std::tolower(static_cast<unsigned char>(c)));
  }
  return out;
}

// a point of the mapping: a Joint index, or kJointCount + the tip's index in kMappedTips
constexpr int TipPoint(int tip) { return kJointCount + tip; }
std::string PointName(int point) {
  if (point < kJointCount) return std::string(kJointNames[point]);
  return std::string(kSiteNames[Index(kMappedTips[point - kJointCount])]);
}
int PointOfName(std::string_view name) {
  if (auto j = FindJoint(name)) return Index(*j);
  for (int t = 0; t < kMappedTipCount; ++t)
    if (kSiteNames[Index(kMappedTips[t])] == name) return TipPoint(t);
  return -1;
}

struct NameTable {
  std::string_view name;
  // point name -> names in files, most likely first; "L"/"R" sides written out
  std::vector<std::pair<std::string_view, std::vector<std::string_view>>> entries;
};

// left-side names; the right side swaps Left/Right, l/r, .L/.R as each table spells it
const std::vector<NameTable>& Tables() {
  static const std::vector<NameTable> tables = {
      {"H-Anim",
       {{"humanoid_root", {"humanoid_root", "HumanoidRoot"}}, {"sacroiliac", {"sacroiliac"}},
        {"l_hip", {"l_hip"}}, {"l_knee", {"l_knee"}}, {"l_talocrural", {"l_talocrural", "l_ankle"}},
        {"l_metatarsophalangeal", {"l_metatarsophalangeal", "l_midtarsal"}},
        {"r_hip", {"r_hip"}}, {"r_knee", {"r_knee"}}, {"r_talocrural", {"r_talocrural", "r_ankle"}},
        {"r_metatarsophalangeal", {"r_metatarsophalangeal", "r_midtarsal"}},
        {"vl5", {"vl5"}}, {"skullbase", {"skullbase"}},
        {"l_shoulder", {"l_shoulder"}}, {"l_elbow", {"l_elbow"}}, {"l_radiocarpal", {"l_radiocarpal", "l_wrist"}},
        {"r_shoulder", {"r_shoulder"}}, {"r_elbow", {"r_elbow"}}, {"r_radiocarpal", {"r_radiocarpal", "r_wrist"}},
        {"skull_tip", {"skull_tip", "skullbase_end"}}, {"l_toe_tip", {"l_toe_tip", "l_metatarsophalangeal_end"}},
        {"r_toe_tip", {"r_toe_tip", "r_metatarsophalangeal_end"}}, {"l_hand_tip", {"l_hand_tip", "l_radiocarpal_end"}},
        {"r_hand_tip", {"r_hand_tip", "r_radiocarpal_end"}}}},
      {"Mixamo",
       {{"humanoid_root", {"Hips"}}, {"vl5", {"Spine"}}, {"skullbase", {"Head"}},
        {"l_hip", {"LeftUpLeg"}}, {"l_knee", {"LeftLeg"}}, {"l_talocrural", {"LeftFoot"}},
        {"l_metatarsophalangeal", {"LeftToeBase"}}, {"r_hip", {"RightUpLeg"}}, {"r_knee", {"RightLeg"}},
        {"r_talocrural", {"RightFoot"}}, {"r_metatarsophalangeal", {"RightToeBase"}},
        {"l_shoulder", {"LeftArm"}}, {"l_elbow", {"LeftForeArm"}}, {"l_radiocarpal", {"LeftHand"}},
        {"r_shoulder", {"RightArm"}}, {"r_elbow", {"RightForeArm"}}, {"r_radiocarpal", {"RightHand"}},
        {"skull_tip", {"HeadTop_End", "Head_end"}}, {"l_toe_tip", {"LeftToe_End", "LeftToeBase_end"}},
        {"r_toe_tip", {"RightToe_End", "RightToeBase_end"}}, {"l_hand_tip", {"LeftHandMiddle4"}},
        {"r_hand_tip", {"RightHandMiddle4"}}}},
      // the CMU motion-capture skeletons as BVH (LHipJoint, LowerBack, Neck1 ...)
      {"CMU BVH",
       {{"humanoid_root", {"Hips"}}, {"vl5", {"Spine", "LowerBack"}}, {"skullbase", {"Head"}},
        {"l_hip", {"LeftUpLeg"}}, {"l_knee", {"LeftLeg"}}, {"l_talocrural", {"LeftFoot"}},
        {"l_metatarsophalangeal", {"LeftToeBase"}}, {"r_hip", {"RightUpLeg"}}, {"r_knee", {"RightLeg"}},
        {"r_talocrural", {"RightFoot"}}, {"r_metatarsophalangeal", {"RightToeBase"}},
        {"l_shoulder", {"LeftArm"}}, {"l_elbow", {"LeftForeArm"}}, {"l_radiocarpal", {"LeftHand"}},
        {"r_shoulder", {"RightArm"}}, {"r_elbow", {"RightForeArm"}}, {"r_radiocarpal", {"RightHand"}},
        {"skull_tip", {"Head_end"}}, {"l_toe_tip", {"LeftToeBase_end"}}, {"r_toe_tip", {"RightToeBase_end"}}}},
      // Blender's human metarig and Rigify's deform bones (spine, spine.001 ... thigh.L)
      {"Blender rig",
       {{"humanoid_root", {"spine", "pelvis", "hips"}}, {"vl5", {"spine.001"}},
        {"skullbase", {"spine.006", "head"}}, {"l_hip", {"thigh.L"}}, {"l_knee", {"shin.L"}},
        {"l_talocrural", {"foot.L"}}, {"l_metatarsophalangeal", {"toe.L"}}, {"r_hip", {"thigh.R"}},
        {"r_knee", {"shin.R"}}, {"r_talocrural", {"foot.R"}}, {"r_metatarsophalangeal", {"toe.R"}},
        {"l_shoulder", {"upper_arm.L"}}, {"l_elbow", {"forearm.L"}}, {"l_radiocarpal", {"hand.L"}},
        {"r_shoulder", {"upper_arm.R"}}, {"r_elbow", {"forearm.R"}}, {"r_radiocarpal", {"hand.R"}}}},
      // Unreal Engine's mannequin
      {"Unreal",
       {{"humanoid_root", {"pelvis"}}, {"vl5", {"spine_01"}}, {"skullbase", {"head"}},
        {"l_hip", {"thigh_l"}}, {"l_knee", {"calf_l"}}, {"l_talocrural", {"foot_l"}},
        {"l_metatarsophalangeal", {"ball_l"}}, {"r_hip", {"thigh_r"}}, {"r_knee", {"calf_r"}},
        {"r_talocrural", {"foot_r"}}, {"r_metatarsophalangeal", {"ball_r"}},
        {"l_shoulder", {"upperarm_l"}}, {"l_elbow", {"lowerarm_l"}}, {"l_radiocarpal", {"hand_l"}},
        {"r_shoulder", {"upperarm_r"}}, {"r_elbow", {"lowerarm_r"}}, {"r_radiocarpal", {"hand_r"}}}},
      // VRM and Unity's humanoid avatar
      {"VRM",
       {{"humanoid_root", {"hips"}}, {"vl5", {"spine"}}, {"skullbase", {"head"}},
        {"l_hip", {"leftUpperLeg"}}, {"l_knee", {"leftLowerLeg"}}, {"l_talocrural", {"leftFoot"}},
        {"l_metatarsophalangeal", {"leftToes"}}, {"r_hip", {"rightUpperLeg"}}, {"r_knee", {"rightLowerLeg"}},
        {"r_talocrural", {"rightFoot"}}, {"r_metatarsophalangeal", {"rightToes"}},
        {"l_shoulder", {"leftUpperArm"}}, {"l_elbow", {"leftLowerArm"}}, {"l_radiocarpal", {"leftHand"}},
        {"r_shoulder", {"rightUpperArm"}}, {"r_elbow", {"rightLowerArm"}}, {"r_radiocarpal", {"rightHand"}}}},
  };
  return tables;
}

JointMapping MapWithTable(const Rig& rig, const NameTable& table) {
  std::map<std::string, int> by_name;
  for (int i = 0; i < rig.size(); ++i) by_name.emplace(NormalizedName(rig.joints[i].name), i);
  JointMapping m;
  m.table = std::string(table.name);
  for (const auto& [point_name, names] : table.entries) {
    const int point = PointOfName(point_name);
    for (std::string_view candidate : names) {
      auto it = by_name.find(NormalizedName(candidate));
      if (it != by_name.end()) {
        m.joints[point] = it->second;
        break;
      }
    }
  }
  return m;
}

int MappedJointCount(const JointMapping& m) {
  int n = 0;
  for (int j = 0; j < kJointCount; ++j) n += m.joints[j] >= 0;
  return n;
}

// the names a table looks for, for an error message
std::string NamesLookedFor(int point) {
  std::vector<std::string> names;
  for (const NameTable& table : Tables())
    for (const auto& [point_name, candidates] : table.entries)
      if (PointOfName(point_name) == point)
        for (std::string_view c : candidates)
          if (std::find(names.begin(), names.end(), std::string(c)) == names.end()) names.emplace_back(c);
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// A mapping file: {"joints": {"l_hip": "Thigh_Left", ...}} (H-Anim joint or tip name -> file joint)
Status ApplyMappingFile(const std::string& path, const Rig& rig, JointMapping* mapping) {
  auto text = ReadFile(path);
  if (!text) return text.error();
  auto json = detail::ParseJson(*text, path);
  if (!json) return json.error();
  if (!json->is_object() || !json->contains("joints") || !(*json)["joints"].is_object()) {
    return detail::FieldError(path, "joints", "expected an object {\"<H-Anim joint>\": \"<joint in the file>\"}");
  }
  for (const auto& [key, value] : (*json)["joints"].items()) {
    const int point = PointOfName(key);
    if (point < 0) {
      std::string choices;
      for (int p = 0; p < kMappedPointCount; ++p) choices += (p ? ", " : "") + PointName(p);
      return detail::FieldError(path, "joints." + key, "unknown H-Anim joint (choices: " + choices + ")");
    }
    if (value.is_null()) {
      mapping->joints[point] = -1;
      continue;
    }
    if (!value.is_string()) return detail::FieldError(path, "joints." + key, "expected a joint name (a string) or null");
    const int joint = rig.Find(value.get<std::string>());
    if (joint < 0) {
      return detail::FieldError(path, "joints." + key,
                                "no joint named '" + value.get<std::string>() + "' in the character");
    }
    mapping->joints[point] = joint;
  }
  for (const auto& [key, value] : json->items()) {
    if (key != "joints" && key != "description") {
      return detail::FieldError(path, key, "unknown field (fields: joints, description)");
    }
  }
  mapping->table += " + " + std::filesystem::path(path).filename().string();
  return Status::Ok();
}

// --- reading rigs ---------------------------------------------------------------------------

struct ReadRig {
  CharacterFormat format = CharacterFormat::kBvh;
  Rig rig;  // in the file's units
  double metres_per_unit = 1.0;
  bool unit_known = false;
  std::string unit_reason;
  std::vector<std::vector<std::string>> bvh_channels;
  std::vector<int> gltf_nodes;
  std::vector<ExportMesh> meshes;  // FBX, Collada: the skinned meshes, in the file's units, at rest
  std::vector<std::string> notes;  // what was left out of the file
};

// --- a character's skeleton and skinned meshes (FBX, Collada) --------------------------------

using Affine = Eigen::Affine3d;

// the rotation (polar decomposition: scale and shear taken off) and the translation of a matrix
Affine RigidPart(const Affine& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m.linear(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
  if (r.determinant() < 0) r = -r;
  Affine out = Affine::Identity();
  out.linear() = r;
  out.translation() = m.translation();
  return out;
}

Affine RigidOf(const Vec3& position, const Quat& orientation) {
  Affine out = Affine::Identity();
  out.linear() = orientation.normalized().toRotationMatrix();
  out.translation() = position;
  return out;
}

// The joints that are the character's skeleton: the bones (FBX LimbNodes, Collada JOINT nodes)
// and what hangs under a bone, but not meshes, cameras or lights (`drop`); the nodes above the
// top bone (Blender's "Armature" object) are folded into it. A file that marks no bone: every
// node but the dropped ones.
std::vector<bool> SkeletonJoints(const Rig& rig, const std::vector<bool>& bone, const std::vector<bool>& drop) {
  const int n = rig.size();
  const bool any = std::find(bone.begin(), bone.end(), true) != bone.end();
  std::vector<bool> under_bone(std::size_t(n), false), keep(std::size_t(n), false);
  for (int i = 0; i < n; ++i) {
    const int parent = rig.joints[i].parent;
    under_bone[i] = bone[i] || (parent >= 0 && under_bone[parent]);
    keep[i] = !drop[i] && (!any || under_bone[i]);
  }
  return keep;
}

// The rig of the kept joints, each under its nearest kept ancestor, with the rest transforms
// that keep every kept joint's world transform; index_of[old] = new index, or the nearest kept
// ancestor's, or -1.
Rig KeepJoints(const Rig& rig, const std::vector<bool>& keep, std::vector<int>* index_of) {
  const RigWorld world = RigWorldTransforms(rig, RestFrame(rig));
  Rig out;
  out.name = rig.name;
  index_of->assign(rig.joints.size(), -1);
  std::vector<int> kept_ancestor(rig.joints.size(), -1);  // nearest kept ancestor-or-self (old index)
  for (int i = 0; i < rig.size(); ++i) {
    const int parent = rig.joints[i].parent;
    const int above = parent >= 0 ? kept_ancestor[parent] : -1;
    if (!keep[i]) {
      kept_ancestor[i] = above;
      (*index_of)[i] = above >= 0 ? (*index_of)[above] : -1;
      continue;
    }
    RigJoint joint = rig.joints[i];
    if (above < 0) {
      joint.parent = -1;
      joint.rest_translation = world.positions[i];
      joint.rest_rotation = world.orientations[i];
    } else {
      const Quat inverse = world.orientations[above].conjugate();
      joint.parent = (*index_of)[above];
      joint.rest_translation = inverse * (world.positions[i] - world.positions[above]);
      joint.rest_rotation = (inverse * world.orientations[i]).normalized();
    }
    kept_ancestor[i] = i;
    (*index_of)[i] = out.size();
    out.joints.push_back(std::move(joint));
  }
  return out;
}

// One cluster of a skin: its joint, and the matrix that takes a bind-pose vertex to where the
// joint's rest pose puts it (rest * bind^-1, both rigid).
struct SkinInfluence {
  int joint = -1;
  Affine bind_to_rest = Affine::Identity();
};

// A skinned mesh from bind-pose vertices and per-vertex (influence, weight) lists: at the rig's
// rest pose, weights normalised and merged per joint. Vertices without a weight follow `fallback`.
ExportMesh SkinnedMesh(const std::string& name, const std::vector<Vec3>& bind, std::vector<std::array<int, 3>> triangles,
                       const std::vector<std::vector<std::pair<int, double>>>& weights,
                       const std::vector<SkinInfluence>& influences, int fallback) {
  ExportMesh mesh;
  mesh.name = name;
  mesh.triangles = std::move(triangles);
  mesh.positions.resize(bind.size());
  mesh.weights.resize(bind.size());
  for (std::size_t v = 0; v < bind.size(); ++v) {
    double sum = 0.0;
    Vec3 rest = Vec3::Zero();
    std::vector<VertexWeight>& out = mesh.weights[v];
    for (const auto& [influence, weight] : weights[v]) {
      if (influence < 0 || influence >= int(influences.size()) || !(weight > 0.0) || !std::isfinite(weight)) continue;
      const SkinInfluence& inf = influences[std::size_t(influence)];
      if (inf.joint < 0) continue;
      sum += weight;
      rest += weight * (inf.bind_to_rest * bind[v]);
      auto it = std::find_if(out.begin(), out.end(), [&](const VertexWeight& w) { return w.joint == inf.joint; });
      if (it == out.end()) {
        out.push_back({inf.joint, weight});
      } else {
        it->weight += weight;
      }
    }
    if (!(sum > 0.0) || !rest.allFinite()) {
      mesh.positions[v] = bind[v].allFinite() ? bind[v] : Vec3::Zero();
      out = {VertexWeight{std::max(fallback, 0), 1.0}};
      continue;
    }
    mesh.positions[v] = rest / sum;
    for (VertexWeight& w : out) w.weight /= sum;
  }
  return mesh;
}

// the meshes' weights moved to the kept joints (KeepJoints' index_of), merged per joint
void RemapMeshJoints(std::vector<ExportMesh>* meshes, const std::vector<int>& index_of) {
  for (ExportMesh& mesh : *meshes) {
    for (auto& list : mesh.weights) {
      std::vector<VertexWeight> merged;
      for (const VertexWeight& w : list) {
        const int joint = w.joint >= 0 && w.joint < int(index_of.size()) ? std::max(index_of[std::size_t(w.joint)], 0) : 0;
        auto it = std::find_if(merged.begin(), merged.end(), [&](const VertexWeight& m) { return m.joint == joint; });
        if (it == merged.end()) {
          merged.push_back({joint, w.weight});
        } else {
          it->weight += w.weight;
        }
      }
      list = std::move(merged);
    }
  }
}

// polygons (FBX PolygonVertexIndex: each polygon's last index as -(index + 1)) as triangle fans
std::vector<std::array<int, 3>> FanTriangles(const std::vector<double>& polygon_vertex_index, int vertices) {
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> polygon;
  for (double value : polygon_vertex_index) {
    const long long raw = std::llround(value);
    const bool last = raw < 0;
    const long long index = last ? -(raw + 1) : raw;  // (cannot overflow, unlike -raw - 1)
    if (index >= 0 && index < vertices) polygon.push_back(int(index));
    if (!last) continue;
    for (std::size_t k = 2; k < polygon.size(); ++k) triangles.push_back({polygon[0], polygon[k - 1], polygon[k]});
    polygon.clear();
  }
  return triangles;
}

constexpr std::size_t kMaxMeshVertices = 1000000;

// FBX: the skinned meshes (a Geometry with a Skin deformer, its Clusters' Indexes, Weights,
// Transform and TransformLink), in the file's units and axes (before yup_from_file)
void ReadFbxMeshes(const FbxDocument& doc, const FbxCharacter& fbx, const std::string& path, ReadRig* out) {
  const FbxRecord* objects = doc.Top("Objects");
  const FbxRecord* connections = doc.Top("Connections");
  if (!objects || !connections) return;
  std::map<std::int64_t, const FbxRecord*> geometries, skins, clusters;
  for (const FbxRecord& r : objects->children) {
    if (r.properties.size() < 3 || r.properties[0].type != 'L') continue;
    const std::int64_t id = r.properties[0].integer;
    const std::string_view type = r.properties[2].text;
    if (r.name == "Geometry" && type == "Mesh") geometries[id] = &r;
    if (r.name == "Deformer" && type == "Skin") skins[id] = &r;
    if (r.name == "Deformer" && type == "Cluster") clusters[id] = &r;
  }
  if (geometries.empty() || skins.empty()) return;
  std::map<std::int64_t, int> joint_of_model;
  for (std::size_t i = 0; i < fbx.model_ids.size(); ++i) joint_of_model[fbx.model_ids[i]] = int(i);
  std::map<std::int64_t, std::int64_t> skin_geometry, geometry_model, cluster_skin, cluster_bone;
  for (const FbxRecord& c : connections->children) {
    if (c.name != "C" || c.properties.size() < 3 || c.properties[0].text != "OO") continue;
    const std::int64_t child = c.properties[1].integer, parent = c.properties[2].integer;
    if (skins.count(child) && geometries.count(parent)) skin_geometry[child] = parent;
    if (geometries.count(child) && joint_of_model.count(parent)) geometry_model[child] = parent;
    if (clusters.count(child) && skins.count(parent)) cluster_skin[child] = parent;
    if (joint_of_model.count(child) && clusters.count(parent)) cluster_bone[parent] = child;
  }
  const RigWorld world = RigWorldTransforms(fbx.rig, RestFrame(fbx.rig));
  auto numbers = [&](const FbxRecord& r, std::string_view name) -> std::vector<double> {
    const FbxRecord* child = r.Child(name);
    if (!child || child->properties.empty() || !child->properties[0].is_array()) return {};
    auto values = FbxArrayNumbers(child->properties[0], path);
    return values ? *values : std::vector<double>{};
  };
  auto matrix = [&](const FbxRecord& r, std::string_view name, Affine* m) {
    const std::vector<double> v = numbers(r, name);
    if (v.size() != 16) return false;
    Eigen::Matrix4d full;
    for (int k = 0; k < 16; ++k) full(k % 4, k / 4) = v[std::size_t(k)];  // column-major
    if (!full.allFinite()) return false;
    *m = Affine(full);
    return true;
  };
  for (const auto& [skin_id, geometry_id] : skin_geometry) {
    const FbxRecord& geometry = *geometries[geometry_id];
    const auto model = geometry_model.find(geometry_id);
    const std::string name = model != geometry_model.end() ? fbx.rig.joints[joint_of_model[model->second]].name : "mesh";
    const std::vector<double> coordinates = numbers(geometry, "Vertices");
    const std::size_t count = coordinates.size() / 3;
    if (count == 0) continue;
    if (count > kMaxMeshVertices) {
      out->notes.push_back("mesh '" + name + "' has " + std::to_string(count) + " vertices, more than " +
                           std::to_string(kMaxMeshVertices) + ": left out");
      continue;
    }
    std::vector<Vec3> local(count);
    for (std::size_t v = 0; v < count; ++v) local[v] = Vec3(coordinates[3 * v], coordinates[3 * v + 1], coordinates[3 * v + 2]);
    std::vector<Vec3> bind = local;
    bool bind_known = false;
    std::vector<SkinInfluence> influences;
    std::vector<std::vector<std::pair<int, double>>> weights(count);
    for (const auto& [cluster_id, owner] : cluster_skin) {
      if (owner != skin_id || !cluster_bone.count(cluster_id)) continue;
      const FbxRecord& cluster = *clusters[cluster_id];
      Affine transform, link;
      if (!matrix(cluster, "Transform", &transform) || !matrix(cluster, "TransformLink", &link) ||
          !(std::abs(link.linear().determinant()) > 1e-12)) {
        continue;
      }
      const std::vector<double> indexes = numbers(cluster, "Indexes"), values = numbers(cluster, "Weights");
      const int joint = joint_of_model[cluster_bone[cluster_id]];
      // the vertex at bind: TransformLink * Transform * v; at rest: the joint's rest * TransformLink^-1 of that
      const Affine to_bind = link * transform;
      SkinInfluence influence{joint, RigidOf(world.positions[joint], world.orientations[joint]) * RigidPart(link).inverse()};
      const int index = int(influences.size());
      influences.push_back(influence);
      for (std::size_t k = 0; k < indexes.size() && k < values.size(); ++k) {
        const long long v = std::llround(indexes[k]);
        if (v < 0 || v >= (long long)count) continue;
        weights[std::size_t(v)].push_back({index, values[k]});
        if (!bind_known) bind[std::size_t(v)] = to_bind * local[std::size_t(v)];
      }
      if (!bind_known) {
        // every vertex in bind space (the skin's clusters agree on where the mesh was bound)
        for (std::size_t v = 0; v < count; ++v) bind[v] = to_bind * local[v];
        bind_known = true;
      }
    }
    if (influences.empty()) continue;
    auto triangles = FanTriangles(numbers(geometry, "PolygonVertexIndex"), int(count));
    if (triangles.empty()) continue;
    out->meshes.push_back(SkinnedMesh(name, bind, std::move(triangles), weights, influences, -1));
  }
}

bool HasExtension(const std::string& path, std::string_view ext) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e == ext;
}

Expected<ReadRig> ReadBvhRig(std::string_view text, const std::string& path) {
  auto bvh = ParseBvh(text, path);
  if (!bvh) return bvh.error();
  ReadRig out;
  out.format = CharacterFormat::kBvh;
  for (const BvhJoint& j : bvh->joints) {
    RigJoint joint;
    joint.name = j.name;
    joint.parent = j.parent;
    joint.rest_translation = j.offset;
    joint.end_site = j.end_site;
    out.rig.joints.push_back(joint);
    out.bvh_channels.push_back(j.channels);
  }
  out.rig.name = std::filesystem::path(path).stem().string();
  return out;
}

// FBX: imhap's own binary FBX reader (rest transforms with the SDK's formula, units stated)
Expected<ReadRig> ReadFbxRig(std::string_view bytes, const std::string& path) {
  auto fbx = ReadFbxCharacter(bytes, path);
  if (!fbx) return fbx.error();
  ReadRig out;
  out.format = CharacterFormat::kFbx;
  if (auto doc = ParseFbx(bytes, path)) ReadFbxMeshes(*doc, *fbx, path, &out);
  // the skeleton: the LimbNodes and what hangs under them, not the meshes; an armature Null
  // above them is folded into the top bone
  {
    const std::size_t n = fbx->rig.joints.size();
    std::vector<bool> bone(n), drop(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::string& type = fbx->model_types[i];
      bone[i] = type == "LimbNode" || type == "Limb" || type == "Root";
      drop[i] = type == "Mesh" || type == "Camera" || type == "Light";
    }
    std::vector<int> index_of;
    fbx->rig = KeepJoints(fbx->rig, SkeletonJoints(fbx->rig, bone, drop), &index_of);
    if (fbx->rig.joints.empty()) return MakeError(ErrorCode::kParse, path + ": the file has no skeleton (only meshes)");
    RemapMeshJoints(&out.meshes, index_of);
    for (ExportMesh& mesh : out.meshes)
      for (Vec3& p : mesh.positions) p = fbx->yup_from_file * p;
  }
  out.rig = std::move(fbx->rig);
  out.rig.name = std::filesystem::path(path).stem().string();
  // Y up: the file's axes turned onto imhap's at the roots
  for (RigJoint& joint : out.rig.joints) {
    if (joint.parent >= 0) continue;
    joint.rest_translation = fbx->yup_from_file * joint.rest_translation;
    joint.rest_rotation = (fbx->yup_from_file * joint.rest_rotation).normalized();
  }
  out.metres_per_unit = fbx->metres_per_unit;
  out.unit_known = fbx->unit_known;
  out.unit_reason = fbx->unit_reason;
  return out;
}

// --- Collada (our own reader: Assimp 5.2 aborts on some malformed files) --------------------

// numbers of an element's text; false unless exactly `count` finite ones
bool ParseNumbers(const char* text, int count, double* out) {
  int n = 0;
  const char* p = text;
  while (*p) {
    while (*p && std::isspace(static_cast<unsigned char>(*p))) ++p;
    if (!*p) break;
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end == p || !std::isfinite(v) || n >= count) return false;
    out[n++] = v;
    p = end;
  }
  return n == count;
}

// numbers of an element's text, at most `limit` of them (non-numbers end the list)
std::vector<double> AllNumbers(const char* text, std::size_t limit) {
  std::vector<double> out;
  const char* p = text;
  while (*p && out.size() < limit) {
    while (*p && std::isspace(static_cast<unsigned char>(*p))) ++p;
    if (!*p) break;
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end == p) break;
    out.push_back(v);
    p = end;
  }
  return out;
}

// Collada, once the nodes are read: the skinned meshes (every <instance_controller>'s skin: the
// bind shape matrix, the joints and their inverse bind matrices, the vertex weights and the
// geometry's triangles or polygons), the skeleton (the JOINT nodes and what hangs under them; an
// "Armature" node above them folded in; mesh, camera and light nodes left out) and the file's
// <up_axis> turned to Y up (Blender writes Z_UP).
Status FinishColladaRig(const pugi::xml_node& collada, const std::vector<pugi::xml_node>& node_of, const std::string& path,
                        ReadRig* out) {
  const Rig& rig = out->rig;
  const int n = rig.size();
  const RigWorld world = RigWorldTransforms(rig, RestFrame(rig));
  // elements by id, for the "#id" references
  std::map<std::string, pugi::xml_node> by_id;
  for (const char* library : {"library_controllers", "library_geometries"}) {
    for (pugi::xml_node lib : collada.children(library)) {
      for (pugi::xml_node item : lib.children()) {
        if (const char* id = item.attribute("id").value(); *id) by_id.emplace(id, item);
        // sources and vertices inside
        for (pugi::xml_node inner : item.first_child().children()) {
          if (const char* id = inner.attribute("id").value(); *id) by_id.emplace(id, inner);
          for (pugi::xml_node array : inner.children())
            if (const char* id = array.attribute("id").value(); *id) by_id.emplace(id, array);
        }
      }
    }
  }
  auto ref = [&](const char* url) -> pugi::xml_node {
    if (!url || url[0] != '#') return {};
    auto it = by_id.find(url + 1);
    return it == by_id.end() ? pugi::xml_node() : it->second;
  };
  auto source_values = [&](const pugi::xml_node& source, std::size_t limit) {
    pugi::xml_node array = source.child("float_array");
    return array ? AllNumbers(array.child_value(), limit) : std::vector<double>{};
  };
  auto matrix_of = [](const std::vector<double>& v, std::size_t at) {
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m(r, c) = v[at + std::size_t(4 * r + c)];  // row-major
    return Affine(m);
  };
  // joint names in a skin: node sids (Name_array) or ids (IDREF_array)
  std::map<std::string, int> by_sid, by_node_id, by_name;
  for (int i = 0; i < n; ++i) {
    by_sid.emplace(node_of[i].attribute("sid").value(), i);
    by_node_id.emplace(node_of[i].attribute("id").value(), i);
    by_name.emplace(rig.joints[i].name, i);
  }
  std::vector<bool> bone(static_cast<std::size_t>(n)), drop(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const pugi::xml_node node = node_of[i];
    bone[i] = std::string_view(node.attribute("type").value()) == "JOINT";
    const bool instance = node.child("instance_geometry") || node.child("instance_controller") ||
                          node.child("instance_camera") || node.child("instance_light");
    drop[i] = instance && !bone[i];
    for (pugi::xml_node instance_controller : node.children("instance_controller")) {
      const pugi::xml_node controller = ref(instance_controller.attribute("url").value());
      const pugi::xml_node skin = controller.child("skin");
      const pugi::xml_node geometry = ref(skin.attribute("source").value());
      const pugi::xml_node mesh = geometry.child("mesh");
      if (!skin || !mesh) continue;
      const std::string name = rig.joints[i].name;
      // the positions
      pugi::xml_node position_source;
      for (pugi::xml_node input : mesh.child("vertices").children("input"))
        if (std::string_view(input.attribute("semantic").value()) == "POSITION") position_source = ref(input.attribute("source").value());
      const std::vector<double> coordinates = source_values(position_source, 3 * kMaxMeshVertices + 3);
      const std::size_t count = coordinates.size() / 3;
      if (count == 0) continue;
      if (count > kMaxMeshVertices) {
        out->notes.push_back("mesh '" + name + "' has more than " + std::to_string(kMaxMeshVertices) + " vertices: left out");
        continue;
      }
      // the triangles: <triangles>, <polylist> (fans) and <polygons>
      std::vector<std::array<int, 3>> triangles;
      for (pugi::xml_node primitive : mesh.children()) {
        const std::string_view kind = primitive.name();
        if (kind != "triangles" && kind != "polylist" && kind != "polygons") continue;
        int stride = 1, vertex_offset = -1;
        bool offsets_ok = true;
        for (pugi::xml_node input : primitive.children("input")) {
          const int offset = input.attribute("offset").as_int(0);
          if (offset < 0 || offset > 64) offsets_ok = false;
          stride = std::max(stride, offset + 1);
          if (std::string_view(input.attribute("semantic").value()) == "VERTEX") vertex_offset = offset;
        }
        if (vertex_offset < 0 || !offsets_ok) continue;
        std::vector<int> sizes;
        if (kind == "polylist") {
          for (double v : AllNumbers(primitive.child("vcount").child_value(), 4 * kMaxMeshVertices)) {
            sizes.push_back(v >= 0.0 && v <= 65536.0 ? int(v) : 0);  // (0 ends the list)
          }
        }
        auto add_polygons = [&](const std::vector<double>& p, const std::vector<int>& polygon_sizes) {
          std::size_t at = 0;
          for (std::size_t k = 0;; ++k) {
            const int size = polygon_sizes.empty() ? 3 : k < polygon_sizes.size() ? polygon_sizes[k] : 0;
            if (size <= 0 || at + std::size_t(size) * std::size_t(stride) > p.size()) break;
            std::vector<int> polygon;
            for (int c = 0; c < size; ++c) {
              const long long v = std::llround(p[at + std::size_t(c * stride + vertex_offset)]);
              if (v >= 0 && v < (long long)count) polygon.push_back(int(v));
            }
            at += std::size_t(size) * std::size_t(stride);
            for (std::size_t c = 2; c < polygon.size(); ++c) triangles.push_back({polygon[0], polygon[c - 1], polygon[c]});
            if (triangles.size() > 4 * kMaxMeshVertices) break;
          }
        };
        for (pugi::xml_node p : primitive.children("p")) {
          const std::vector<double> indices = AllNumbers(p.child_value(), 16 * kMaxMeshVertices);
          if (kind == "polygons") {
            add_polygons(indices, {int(indices.size() / std::size_t(stride))});
          } else {
            add_polygons(indices, sizes);
          }
        }
      }
      if (triangles.empty()) continue;
      // the skin
      const std::vector<double> shape = AllNumbers(skin.child("bind_shape_matrix").child_value(), 16);
      const Affine bind_shape = shape.size() == 16 ? matrix_of(shape, 0) : Affine::Identity();
      pugi::xml_node names_source, inverse_source;
      for (pugi::xml_node input : skin.child("joints").children("input")) {
        const std::string_view semantic = input.attribute("semantic").value();
        if (semantic == "JOINT") names_source = ref(input.attribute("source").value());
        if (semantic == "INV_BIND_MATRIX") inverse_source = ref(input.attribute("source").value());
      }
      std::vector<std::string> joint_names;
      {
        pugi::xml_node names = names_source.child("Name_array");
        const bool idrefs = !names;
        if (idrefs) names = names_source.child("IDREF_array");
        std::istringstream words(names.child_value());
        for (std::string word; words >> word && joint_names.size() <= std::size_t(n) + 1024;) joint_names.push_back(word);
      }
      const std::vector<double> inverse_binds = source_values(inverse_source, 16 * joint_names.size());
      std::vector<SkinInfluence> influences(joint_names.size());
      for (std::size_t k = 0; k < joint_names.size(); ++k) {
        int joint = -1;
        for (const auto* table : {&by_sid, &by_node_id, &by_name}) {
          auto it = table->find(joint_names[k]);
          if (it != table->end()) {
            joint = it->second;
            break;
          }
        }
        if (joint < 0) continue;
        influences[k].joint = joint;
        if (inverse_binds.size() >= 16 * (k + 1)) {
          const Affine inverse_bind = matrix_of(inverse_binds, 16 * k);
          const Affine bind_joint = inverse_bind.inverse();
          if (inverse_bind.matrix().allFinite() && bind_joint.matrix().allFinite() &&
              std::abs(inverse_bind.linear().determinant()) > 1e-12) {
            influences[k].bind_to_rest = RigidOf(world.positions[joint], world.orientations[joint]) * RigidPart(bind_joint).inverse();
          }
        }
      }
      const pugi::xml_node vertex_weights = skin.child("vertex_weights");
      int weight_stride = 1, joint_offset = -1, weight_offset = -1;
      pugi::xml_node weight_source;
      bool weight_offsets_ok = true;
      for (pugi::xml_node input : vertex_weights.children("input")) {
        const int offset = input.attribute("offset").as_int(0);
        if (offset < 0 || offset > 64) weight_offsets_ok = false;
        weight_stride = std::max(weight_stride, offset + 1);
        const std::string_view semantic = input.attribute("semantic").value();
        if (semantic == "JOINT") joint_offset = offset;
        if (semantic == "WEIGHT") weight_offset = offset, weight_source = ref(input.attribute("source").value());
      }
      if (joint_offset < 0 || weight_offset < 0 || !weight_offsets_ok) continue;
      const std::vector<double> weight_values = source_values(weight_source, 16 * kMaxMeshVertices);
      const std::vector<double> vcount = AllNumbers(vertex_weights.child("vcount").child_value(), count);
      const std::vector<double> v = AllNumbers(vertex_weights.child("v").child_value(), 64 * kMaxMeshVertices);
      std::vector<std::vector<std::pair<int, double>>> weights(count);
      std::size_t at = 0;
      for (std::size_t vertex = 0; vertex < vcount.size(); ++vertex) {
        const long long influences_here = std::llround(vcount[vertex]);
        for (long long k = 0; k < influences_here; ++k, at += std::size_t(weight_stride)) {
          if (at + std::size_t(weight_stride) > v.size()) break;
          const long long joint = std::llround(v[at + std::size_t(joint_offset)]);
          const long long w = std::llround(v[at + std::size_t(weight_offset)]);
          if (joint < 0 || joint > 1'000'000 || w < 0 || w >= (long long)weight_values.size()) continue;
          weights[vertex].push_back({int(joint), weight_values[std::size_t(w)]});
        }
      }
      std::vector<Vec3> bind(count);
      for (std::size_t k = 0; k < count; ++k)
        bind[k] = bind_shape * Vec3(coordinates[3 * k], coordinates[3 * k + 1], coordinates[3 * k + 2]);
      int fallback = -1;
      for (const SkinInfluence& influence : influences) fallback = fallback < 0 ? influence.joint : fallback;
      out->meshes.push_back(SkinnedMesh(name, bind, std::move(triangles), weights, influences, fallback));
    }
  }
  std::vector<int> index_of;
  out->rig = KeepJoints(out->rig, SkeletonJoints(out->rig, bone, drop), &index_of);
  if (out->rig.joints.empty()) return MakeError(ErrorCode::kParse, path + ": the visual scene has only meshes, no skeleton");
  RemapMeshJoints(&out->meshes, index_of);
  // the file's up axis turned to Y up: Z_UP (x, y, z) is Y up (x, z, -y); X_UP is (-y, x, z)
  const std::string_view up = collada.child("asset").child_value("up_axis");
  Quat yup = Quat::Identity();
  if (up == "Z_UP") yup = Quat(Eigen::AngleAxisd(-kPi / 2, Vec3::UnitX()));
  if (up == "X_UP") yup = Quat(Eigen::AngleAxisd(kPi / 2, Vec3::UnitZ()));
  if (up == "Z_UP" || up == "X_UP") {
    for (RigJoint& joint : out->rig.joints) {
      if (joint.parent >= 0) continue;
      joint.rest_translation = yup * joint.rest_translation;
      joint.rest_rotation = (yup * joint.rest_rotation).normalized();
    }
    for (ExportMesh& mesh : out->meshes)
      for (Vec3& p : mesh.positions) p = yup * p;
    out->unit_reason += std::string(", ") + std::string(up) + " turned to Y up";
  }
  return Status::Ok();
}

Expected<ReadRig> ReadColladaRig(std::string_view bytes, const std::string& path) {
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_buffer(bytes.data(), bytes.size(), pugi::parse_default, pugi::encoding_utf8);
  if (!parsed) {
    return MakeError(ErrorCode::kParse, path + ": " + TextPosition(bytes, std::size_t(parsed.offset)) + ": " +
                                            parsed.description());
  }
  auto where = [&](const pugi::xml_node& node) { return path + ": " + TextPosition(bytes, std::size_t(node.offset_debug())); };
  const pugi::xml_node collada = doc.child("COLLADA");
  if (!collada) return MakeError(ErrorCode::kParse, path + ": not a Collada document (no <COLLADA> element)");
  ReadRig out;
  out.format = CharacterFormat::kCollada;
  out.rig.name = std::filesystem::path(path).stem().string();
  out.unit_known = true;
  out.metres_per_unit = 1.0;
  out.unit_reason = "the file's <unit> (none: metres)";
  if (const pugi::xml_node unit = collada.child("asset").child("unit")) {
    const double meter = unit.attribute("meter").as_double(0.0);
    if (!(meter > 0.0 && std::isfinite(meter))) {
      return MakeError(ErrorCode::kParse, where(unit) + ": <unit meter=\"" + unit.attribute("meter").value() +
                                              "\">: expected a positive number of metres");
    }
    out.metres_per_unit = meter;
    out.unit_reason = "the file's <unit meter=\"" + std::string(unit.attribute("meter").value()) + "\">";
  }
  // the visual scene the <scene> instances, else the first
  const pugi::xml_node library = collada.child("library_visual_scenes");
  pugi::xml_node scene;
  std::string url = collada.child("scene").child("instance_visual_scene").attribute("url").value();
  if (!url.empty() && url[0] == '#') url.erase(0, 1);
  for (pugi::xml_node s : library.children("visual_scene"))
    if (url.empty() || url == s.attribute("id").value()) {
      scene = s;
      break;
    }
  if (!scene) return MakeError(ErrorCode::kParse, path + ": no <visual_scene> with the skeleton");
  std::vector<Eigen::Affine3d> world;
  std::vector<pugi::xml_node> node_of;  // per rig joint
  struct Pending {
    pugi::xml_node node;
    int parent;
    int depth;
  };
  std::vector<Pending> stack;
  for (pugi::xml_node n = scene.last_child(); n; n = n.previous_sibling())
    if (std::string_view(n.name()) == "node") stack.push_back({n, -1, 0});
  while (!stack.empty()) {
    const Pending item = stack.back();
    stack.pop_back();
    if (item.depth > 256) return MakeError(ErrorCode::kParse, where(item.node) + ": nodes nested deeper than 256");
    if (out.rig.size() >= 100000) return MakeError(ErrorCode::kParse, where(item.node) + ": more than 100000 nodes");
    Eigen::Affine3d local = Eigen::Affine3d::Identity();
    for (pugi::xml_node t : item.node.children()) {
      const std::string_view kind = t.name();
      double v[16];
      if (kind == "matrix") {
        if (!ParseNumbers(t.child_value(), 16, v)) return MakeError(ErrorCode::kParse, where(t) + ": <matrix>: expected 16 numbers");
        Eigen::Matrix4d m;
        for (int r = 0; r < 4; ++r)
          for (int c = 0; c < 4; ++c) m(r, c) = v[4 * r + c];  // row-major text
        local = local * Eigen::Affine3d(m);
      } else if (kind == "translate") {
        if (!ParseNumbers(t.child_value(), 3, v)) return MakeError(ErrorCode::kParse, where(t) + ": <translate>: expected 3 numbers");
        local = local * Eigen::Translation3d(v[0], v[1], v[2]);
      } else if (kind == "rotate") {
        if (!ParseNumbers(t.child_value(), 4, v)) return MakeError(ErrorCode::kParse, where(t) + ": <rotate>: expected 4 numbers");
        const Vec3 axis(v[0], v[1], v[2]);
        if (axis.norm() > 1e-12) local = local * Eigen::AngleAxisd(DegreesToRadians(v[3]), axis.normalized());
      } else if (kind == "scale") {
        if (!ParseNumbers(t.child_value(), 3, v)) return MakeError(ErrorCode::kParse, where(t) + ": <scale>: expected 3 numbers");
        local = local * Eigen::Scaling(v[0], v[1], v[2]);
      } else if (kind == "lookat" || kind == "skew") {
        return MakeError(ErrorCode::kParse, where(t) + ": <" + std::string(kind) + "> transforms are not supported");
      }
    }
    RigJoint joint;
    for (const char* attribute : {"name", "id", "sid"}) {
      joint.name = item.node.attribute(attribute).value();
      if (!joint.name.empty()) break;
    }
    if (joint.name.empty()) joint.name = "node_" + std::to_string(out.rig.size());
    joint.parent = item.parent;
    const int index = out.rig.size();
    out.rig.joints.push_back(joint);
    node_of.push_back(item.node);
    world.push_back(item.parent < 0 ? local : Eigen::Affine3d(world[item.parent] * local));
    std::vector<pugi::xml_node> children;
    for (pugi::xml_node c : item.node.children("node")) children.push_back(c);
    for (auto it = children.rbegin(); it != children.rend(); ++it) stack.push_back({*it, index, item.depth + 1});
  }
  if (out.rig.joints.empty()) return MakeError(ErrorCode::kParse, path + ": the visual scene has no nodes");
  // rest transforms from the world matrices: scales folded into the offsets
  std::vector<Vec3> positions(out.rig.size());
  std::vector<Quat> orientations(out.rig.size());
  for (int i = 0; i < out.rig.size(); ++i) {
    positions[i] = world[i].translation();
    const Eigen::Matrix3d linear = world[i].linear();
    if (!linear.allFinite() || std::abs(linear.determinant()) < 1e-12) {
      return MakeError(ErrorCode::kParse, path + ": node '" + out.rig.joints[i].name + "' has a degenerate transform");
    }
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(linear, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d rotation = svd.matrixU() * svd.matrixV().transpose();
    if (rotation.determinant() < 0) {
      return MakeError(ErrorCode::kParse, path + ": node '" + out.rig.joints[i].name + "' is mirrored (a negative scale)");
    }
    orientations[i] = Quat(rotation).normalized();
  }
  for (int i = 0; i < out.rig.size(); ++i) {
    RigJoint& joint = out.rig.joints[i];
    if (joint.parent < 0) {
      joint.rest_translation = positions[i];
      joint.rest_rotation = orientations[i];
    } else {
      const Quat inv = orientations[joint.parent].conjugate();
      joint.rest_translation = inv * (positions[i] - positions[joint.parent]);
      joint.rest_rotation = (inv * orientations[i]).normalized();
    }
  }
  if (Status finished = FinishColladaRig(collada, node_of, path, &out); !finished) return finished.error();
  return out;
}

Expected<ReadRig> ReadAnyRig(std::string_view bytes, const std::string& path) {
  if (HasExtension(path, ".dae")) {
    if (Status limits = CheckXmlLimits(bytes, path); !limits) return limits.error();  // before pugixml's DOM
  }
  if (HasExtension(path, ".bvh")) return ReadBvhRig(bytes, path);
  if (HasExtension(path, ".glb") || HasExtension(path, ".gltf")) {
    auto character = ReadGltfCharacter(bytes, path);
    if (!character) return character.error();
    ReadRig out;
    out.format = CharacterFormat::kGltf;
    out.rig = std::move(character->rig);
    out.gltf_nodes = std::move(character->nodes);
    out.meshes = std::move(character->meshes);
    out.unit_known = true;
    out.unit_reason = "glTF is in metres";
    return out;
  }
  if (HasExtension(path, ".fbx")) return ReadFbxRig(bytes, path);
  if (HasExtension(path, ".dae")) return ReadColladaRig(bytes, path);
  if (HasExtension(path, ".x3d")) {
    auto x3d = ParseX3d(bytes, path);
    if (!x3d) return x3d.error();
    ReadRig out;
    out.format = CharacterFormat::kX3d;
    out.rig = std::move(x3d->rig);
    out.unit_known = true;
    out.unit_reason = "X3D is in metres";
    return out;
  }
  return MakeError(ErrorCode::kInvalidArgument,
                   path + ": unsupported character format (supported: .bvh, .glb, .gltf, .fbx, .dae, .x3d)");
}

// rest world positions of a rig
std::vector<Vec3> RestPositions(const Rig& rig) { return RigWorldTransforms(rig, RestFrame(rig)).positions; }

// the file's unit: given, known from the file, or (BVH) from the rest height
Status ResolveUnit(ReadRig* read, const CharacterReadOptions& options, const std::string& path) {
  if (options.metres_per_unit) {
    if (!(*options.metres_per_unit > 0.0 && std::isfinite(*options.metres_per_unit))) {
      return MakeError(ErrorCode::kOutOfRange, "--character-units " + FormatNumber(*options.metres_per_unit) +
                                                   ": expected a positive number of metres per unit");
    }
    read->metres_per_unit = *options.metres_per_unit;
    read->unit_reason = "given (" + FormatNumber(read->metres_per_unit) + " m per unit)";
    return Status::Ok();
  }
  if (read->unit_known) return Status::Ok();
  // the rest height along the file's longest extent (a Z-up file stands along z)
  const std::vector<Vec3> rest = RestPositions(read->rig);
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec3& p : rest) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double height = rest.empty() ? 0.0 : (hi - lo).maxCoeff();
  struct Guess { double lo, hi, unit; const char* name; };
  for (const Guess& g : {Guess{0.4, 3.0, 1.0, "metres"}, Guess{40.0, 300.0, 0.01, "centimetres"},
                         Guess{400.0, 3000.0, 0.001, "millimetres"}}) {
    if (height >= g.lo && height <= g.hi) {
      read->metres_per_unit = g.unit;
      read->unit_reason = std::string("guessed from the rest height of ") + FormatNumber(height) +
                          " units: " + g.name;
      return Status::Ok();
    }
  }
  return MakeError(ErrorCode::kInvalidArgument,
                   path + ": cannot tell the length unit from the rest height of " + FormatNumber(height) +
                       " units (metres 0.4-3, centimetres 40-300, millimetres 400-3000): give --character-units");
}

// --- measuring ------------------------------------------------------------------------------

// the mapped point that continues each H-Anim joint's bone in imhap's rest skeleton, -1 for none
int BoneNext(int joint) {
  switch (Joint(joint)) {
    case Joint::kLHip: return Index(Joint::kLKnee);
    case Joint::kLKnee: return Index(Joint::kLTalocrural);
    case Joint::kLTalocrural: return Index(Joint::kLMetatarsophalangeal);
    case Joint::kLMetatarsophalangeal: return TipPoint(1);
    case Joint::kRHip: return Index(Joint::kRKnee);
    case Joint::kRKnee: return Index(Joint::kRTalocrural);
    case Joint::kRTalocrural: return Index(Joint::kRMetatarsophalangeal);
    case Joint::kRMetatarsophalangeal: return TipPoint(2);
    case Joint::kVl5: return Index(Joint::kSkullbase);
    case Joint::kSkullbase: return TipPoint(0);
    case Joint::kLShoulder: return Index(Joint::kLElbow);
    case Joint::kLElbow: return Index(Joint::kLRadiocarpal);
    case Joint::kLRadiocarpal: return TipPoint(3);
    case Joint::kRShoulder: return Index(Joint::kRElbow);
    case Joint::kRElbow: return Index(Joint::kRRadiocarpal);
    case Joint::kRRadiocarpal: return TipPoint(4);
    default: return -1;
  }
}

// the joint each tip is on
int TipJoint(int tip) { return Index(kSiteJoints[Index(kMappedTips[tip])]); }

// a tip not named by the tables: the mapped joint's only child, when that child is a leaf
void FindTips(const Rig& rig, JointMapping* m) {
  std::vector<std::vector<int>> children(rig.size());
  for (int i = 0; i < rig.size(); ++i)
    if (rig.joints[i].parent >= 0) children[rig.joints[i].parent].push_back(i);
  for (int t = 0; t < kMappedTipCount; ++t) {
    if (m->joints[TipPoint(t)] >= 0) continue;
    const int joint = m->joints[TipJoint(t)];
    if (joint < 0 || children[joint].size() != 1) continue;
    const int child = children[joint][0];
    if (children[child].empty()) m->joints[TipPoint(t)] = child;
  }
}

// the unit axis nearest v when within 10 degrees of it, else v
Vec3 SnapToAxis(const Vec3& v) {
  int axis = 0;
  v.cwiseAbs().maxCoeff(&axis);
  Vec3 snapped = Vec3::Zero();
  snapped[axis] = v[axis] > 0 ? 1.0 : -1.0;
  return snapped.dot(v) > std::cos(DegreesToRadians(10.0)) ? snapped : v;
}

Status Measure(Character* c, const std::vector<Vec3>& rest_file, const CharacterReadOptions& options) {
  const JointMapping& m = c->mapping;
  auto file_point = [&](int point) { return rest_file[m.joints[point]]; };
  auto has = [&](int point) { return m.joints[point] >= 0; };
  const int lhip = Index(Joint::kLHip), rhip = Index(Joint::kRHip);
  // the file's up: from the hips toward the head (or the knees up), snapped to an axis; its left:
  // right hip to left hip, level
  const Vec3 hip_mid_file = 0.5 * (file_point(lhip) + file_point(rhip));
  Vec3 up = has(Index(Joint::kSkullbase)) ? Vec3(file_point(Index(Joint::kSkullbase)) - hip_mid_file)
                                          : Vec3(hip_mid_file - 0.5 * (file_point(Index(Joint::kLTalocrural)) +
                                                                       file_point(Index(Joint::kRTalocrural))));
  if (up.norm() < 1e-9) return MakeError(ErrorCode::kInfeasible, c->source + ": the head and the hips are at one point");
  up = SnapToAxis(up.normalized());
  Vec3 left = file_point(lhip) - file_point(rhip);
  left -= left.dot(up) * up;
  if (left.norm() < 1e-9) {
    return MakeError(ErrorCode::kInfeasible, c->source + ": the left and right hips (" + c->rig.joints[m.joints[lhip]].name +
                                                 ", " + c->rig.joints[m.joints[rhip]].name + ") are at one place");
  }
  left = SnapToAxis(left.normalized());
  left = (left - left.dot(up) * up).normalized();
  const Vec3 forward = left.cross(up);
  Eigen::Matrix3d file_from_imhap;
  file_from_imhap.col(0) = left;
  file_from_imhap.col(1) = up;
  file_from_imhap.col(2) = forward;
  c->file_from_imhap = Quat(file_from_imhap).normalized();
  const Quat imhap_from_file = c->file_from_imhap.conjugate();
  std::array<Vec3, kMappedPointCount> q{};
  for (int p = 0; p < kMappedPointCount; ++p)
    if (has(p)) q[p] = imhap_from_file * file_point(p);

  // start from the default body at the character's height, then measure what the file has
  const Vec3 hip_mid = 0.5 * (q[lhip] + q[rhip]);
  auto side_mean = [&](Joint l, Joint r, Joint l2, Joint r2) {
    double sum = 0.0;
    int n = 0;
    for (auto [a, b] : {std::pair{l, l2}, std::pair{r, r2}}) {
      if (has(Index(a)) && has(Index(b))) sum += (q[Index(a)] - q[Index(b)]).norm(), ++n;
    }
    return n ? std::optional<double>(sum / n) : std::nullopt;
  };
  const double feet_low = std::min(q[Index(Joint::kLTalocrural)].y(), q[Index(Joint::kRTalocrural)].y());
  double top = has(TipPoint(0)) ? q[TipPoint(0)].y() : has(Index(Joint::kSkullbase)) ? q[Index(Joint::kSkullbase)].y() : hip_mid.y();
  auto preset = MakePresetBody("adult-male");
  if (!preset) return preset.error();
  const Skeleton preset_sk = *BuildSkeleton(*preset);
  // the rough stature for the defaults: the head's top, or the skull base / hips by the
  // preset's proportions, above the ankles' floor (the ankle height taken from the preset)
  const double preset_ankle = preset_sk.root_rest_position.y() + RestOffsetFromRoot(preset_sk, Index(Joint::kLTalocrural)).y();
  double rough = top - feet_low + preset_ankle;
  if (!has(TipPoint(0))) {
    const int ref = has(Index(Joint::kSkullbase)) ? Index(Joint::kSkullbase) : Index(Joint::kLHip);
    const double ref_height = preset_sk.root_rest_position.y() + RestOffsetFromRoot(preset_sk, ref).y();
    rough *= preset_sk.stature / ref_height;
    c->notes.push_back(std::string("no joint at the top of the head: the skull's length is the default body's, scaled"));
  }
  if (!(rough >= kMinStature && rough <= kMaxStature)) {
    return MakeError(ErrorCode::kOutOfRange, c->source + ": the character is " + FormatNumber(rough) +
                                                 " m tall (" + c->unit_reason + "), outside [" +
                                                 FormatNumber(kMinStature) + ", " + FormatNumber(kMaxStature) +
                                                 "] m: give --character-units");
  }
  auto body = MakePresetBody("adult-male", rough, options.mass);
  if (!body) return MakeError(body.error().code, c->source + ": " + body.error().message);
  BodyDescription& b = *body;
  b.name = "character " + std::filesystem::path(c->source).filename().string();
  b.description = "measured from " + c->source + " (" + c->mapping.table + " names)";
  auto set = [&](Joint j, std::optional<double> length) {
    if (length && *length > 1e-4) b.segments[Index(j)].length = *length;
  };
  auto set_both = [&](Joint l, Joint r, std::optional<double> length) {
    if (length && *length > 1e-4) b.segments[Index(l)].length = *length, b.segments[Index(r)].length = *length;
  };
  b.segments[Index(Joint::kSacroiliac)].length = 0.5 * (q[lhip] - q[rhip]).norm();
  set_both(Joint::kLHip, Joint::kRHip, side_mean(Joint::kLHip, Joint::kRHip, Joint::kLKnee, Joint::kRKnee));
  set_both(Joint::kLKnee, Joint::kRKnee,
           side_mean(Joint::kLKnee, Joint::kRKnee, Joint::kLTalocrural, Joint::kRTalocrural));
  // the foot: ankle to ball, its direction in the sagittal plane
  {
    Vec3 sum = Vec3::Zero();
    int n = 0;
    for (auto [ankle, ball] : {std::pair{Joint::kLTalocrural, Joint::kLMetatarsophalangeal},
                               std::pair{Joint::kRTalocrural, Joint::kRMetatarsophalangeal}}) {
      if (has(Index(ankle)) && has(Index(ball))) sum += q[Index(ball)] - q[Index(ankle)], ++n;
    }
    if (n && sum.norm() > 1e-4) {
      const Vec3 foot = sum / n;
      const Vec3 sagittal(0.0, foot.y(), foot.z());
      if (sagittal.norm() > 1e-4 && sagittal.z() > 0.0) {
        b.hindfoot_direction = sagittal.normalized();
        set_both(Joint::kLTalocrural, Joint::kRTalocrural, foot.norm());
      }
    } else {
      c->notes.push_back("no ball-of-foot joint: the foot is the default body's, scaled");
    }
  }
  // toe, hand and skull tips
  auto tip_length = [&](int tip_l, int tip_r) {
    double sum = 0.0;
    int n = 0;
    for (int t : {tip_l, tip_r}) {
      if (t >= 0 && has(TipPoint(t)) && has(TipJoint(t))) sum += (q[TipPoint(t)] - q[TipJoint(t)]).norm(), ++n;
    }
    return n ? std::optional<double>(sum / n) : std::nullopt;
  };
  set_both(Joint::kLMetatarsophalangeal, Joint::kRMetatarsophalangeal, tip_length(1, 2));
  set_both(Joint::kLRadiocarpal, Joint::kRRadiocarpal, tip_length(3, 4));
  set(Joint::kSkullbase, tip_length(0, -1));
  // the trunk: hips to vl5 (sacrum), vl5 to the skull base (l5)
  const double fraction = b.sacroiliac_fraction;
  if (has(Index(Joint::kSkullbase))) {
    const double neck = q[Index(Joint::kSkullbase)].y() - hip_mid.y();
    double vl5 = has(Index(Joint::kVl5)) ? q[Index(Joint::kVl5)].y() - hip_mid.y() : -1.0;
    if (!(vl5 > 0.01 && vl5 < neck - 0.05)) {
      // no usable vl5: split the trunk as the default body does
      const double s = b.segments[Index(Joint::kHumanoidRoot)].length, l = b.segments[Index(Joint::kVl5)].length;
      vl5 = neck * (1.0 - fraction) * s / ((1.0 - fraction) * s + l);
      if (has(Index(Joint::kVl5))) {
        c->notes.push_back("the vl5 joint (" + c->rig.joints[m.joints[Index(Joint::kVl5)]].name +
                           ") is not between the hips and the skull base: the trunk is split as the default body's");
      } else {
        c->notes.push_back("no vl5 joint: the trunk is split as the default body's");
      }
    }
    b.segments[Index(Joint::kHumanoidRoot)].length = vl5 / (1.0 - fraction);
    b.segments[Index(Joint::kVl5)].length = neck - vl5;
  } else {
    c->notes.push_back("no skull base joint: the trunk and head are the default body's, scaled");
  }
  // shoulders and arms
  if (has(Index(Joint::kLShoulder)) && has(Index(Joint::kRShoulder))) {
    const Vec3 ls = q[Index(Joint::kLShoulder)], rs = q[Index(Joint::kRShoulder)];
    b.shoulder_half_width = 0.5 * std::abs(ls.x() - rs.x());
    const double vl5_y = hip_mid.y() + (1.0 - fraction) * b.segments[Index(Joint::kHumanoidRoot)].length;
    const double above = 0.5 * (ls.y() + rs.y()) - vl5_y;
    if (above > 0.0) b.shoulder_fraction = std::min(above / b.segments[Index(Joint::kVl5)].length, 1.2);
  } else {
    c->notes.push_back("no shoulder joints: the arms are the default body's, scaled, and stay as they are");
  }
  set_both(Joint::kLShoulder, Joint::kRShoulder, side_mean(Joint::kLShoulder, Joint::kRShoulder, Joint::kLElbow, Joint::kRElbow));
  set_both(Joint::kLElbow, Joint::kRElbow,
           side_mean(Joint::kLElbow, Joint::kRElbow, Joint::kLRadiocarpal, Joint::kRRadiocarpal));
  auto skeleton = BuildSkeleton(b);
  if (!skeleton) return MakeError(skeleton.error().code, c->source + ": " + skeleton.error().message);
  c->body = b;
  c->skeleton = *skeleton;
  // the file's floor: where its rest feet stand (the balls, else the ankles at imhap's height)
  // when that is within 0.15 m above its origin; else its origin
  double floor = 0.0;
  if (has(Index(Joint::kLMetatarsophalangeal)) && has(Index(Joint::kRMetatarsophalangeal))) {
    floor = std::min(q[Index(Joint::kLMetatarsophalangeal)].y(), q[Index(Joint::kRMetatarsophalangeal)].y());
  } else {
    const double ankle = c->skeleton.root_rest_position.y() + RestOffsetFromRoot(c->skeleton, Index(Joint::kLTalocrural)).y();
    floor = feet_low - ankle;
  }
  c->floor_height = floor >= 0.0 && floor <= 0.15 ? floor : 0.0;
  return Status::Ok();
}

Expected<ReadRig> ReadRigFile(const std::string& path) {
  if (auto supported = CharacterFormatOf(path); !supported) return supported.error();
  auto bytes = ReadFile(path, kMaxCharacterFileBytes, "a character file");
  if (!bytes) return bytes.error();
  return ReadAnyRig(*bytes, path);
}

}  // namespace

std::vector<std::string> MappingTableNames() {
  std::vector<std::string> names;
  for (const NameTable& t : Tables()) names.emplace_back(t.name);
  return names;
}

JointMapping MapJointsByName(const Rig& rig) {
  JointMapping best;
  int best_count = 0;
  for (const NameTable& table : Tables()) {
    JointMapping m = MapWithTable(rig, table);
    const int count = MappedJointCount(m);
    if (count > best_count) best = m, best_count = count;
  }
  // a CMU file and a Mixamo file share most names: LHipJoint or LowerBack says CMU
  if (best.table == "Mixamo") {
    for (const RigJoint& j : rig.joints) {
      const std::string n = NormalizedName(j.name);
      if (n == "lhipjoint" || n == "lowerback") {
        best = MapWithTable(rig, Tables()[2]);
        break;
      }
    }
  }
  FindTips(rig, &best);
  return best;
}

Expected<CharacterFormat> CharacterFormatOf(std::string_view path) {
  const std::string p(path);
  if (HasExtension(p, ".bvh")) return CharacterFormat::kBvh;
  if (HasExtension(p, ".glb") || HasExtension(p, ".gltf")) return CharacterFormat::kGltf;
  if (HasExtension(p, ".fbx")) return CharacterFormat::kFbx;
  if (HasExtension(p, ".dae")) return CharacterFormat::kCollada;
  if (HasExtension(p, ".x3d")) return CharacterFormat::kX3d;
  return MakeError(ErrorCode::kInvalidArgument,
                   p + ": unsupported character format (supported: .bvh, .glb, .gltf, .fbx, .dae, .x3d)");
}

Expected<CharacterScan> ScanCharacter(const std::string& path, const CharacterReadOptions& options) {
  auto read = ReadRigFile(path);
  if (!read) return read.error();
  CharacterScan scan;
  scan.source = path;
  scan.rig = std::move(read->rig);
  scan.mapping = MapJointsByName(scan.rig);
  if (!options.mapping_file.empty()) {
    if (Status s = ApplyMappingFile(options.mapping_file, scan.rig, &scan.mapping); !s) return s.error();
    FindTips(scan.rig, &scan.mapping);
  }
  for (Joint j : kRequiredJoints)
    if (scan.mapping[j] < 0) scan.missing.emplace_back(kJointNames[Index(j)]);
  return scan;
}

Expected<Character> LoadCharacter(const std::string& path, const CharacterReadOptions& options) {
  if (auto supported = CharacterFormatOf(path); !supported) return supported.error();
  auto bytes = ReadFile(path, kMaxCharacterFileBytes, "a character file");
  if (!bytes) return bytes.error();
  return LoadCharacterFromBytes(*bytes, path, options);
}

Expected<Character> LoadCharacterFromBytes(std::string_view bytes, const std::string& path,
                                           const CharacterReadOptions& options) {
  auto read = ReadAnyRig(bytes, path);
  if (!read) return read.error();
  if (Status unit = ResolveUnit(&*read, options, path); !unit) return unit.error();
  Character c;
  c.source = path;
  c.format = read->format;
  c.metres_per_unit = read->metres_per_unit;
  c.unit_reason = read->unit_reason;
  c.rig = std::move(read->rig);
  for (RigJoint& joint : c.rig.joints) joint.rest_translation *= c.metres_per_unit;
  c.bvh_channels = std::move(read->bvh_channels);
  c.gltf_nodes = std::move(read->gltf_nodes);
  c.meshes = std::move(read->meshes);
  for (ExportMesh& mesh : c.meshes)
    for (Vec3& p : mesh.positions) p *= c.metres_per_unit;
  c.notes = std::move(read->notes);
  if (c.format == CharacterFormat::kGltf) c.source_bytes = std::string(bytes);
  c.mapping = MapJointsByName(c.rig);
  if (!options.mapping_file.empty()) {
    if (Status s = ApplyMappingFile(options.mapping_file, c.rig, &c.mapping); !s) return s.error();
    FindTips(c.rig, &c.mapping);
  }
  for (Joint j : kRequiredJoints) {
    if (c.mapping[j] < 0) {
      const int point = Index(j);
      return MakeError(ErrorCode::kNotFound,
                       path + ": no joint for H-Anim " + std::string(kJointNames[point]) + " (looked for " +
                           NamesLookedFor(point) + (c.mapping.table.empty() ? "" : "; best table: " + c.mapping.table) +
                           "): name it in a mapping file (--character-map, docs/characters.md)");
    }
  }
  // one rig joint is one H-Anim joint
  for (int p = 0; p < kMappedPointCount; ++p) {
    for (int q = p + 1; q < kMappedPointCount; ++q) {
      if (c.mapping.joints[p] >= 0 && c.mapping.joints[p] == c.mapping.joints[q]) {
        return MakeError(ErrorCode::kInvalidArgument, path + ": joint '" + c.rig.joints[c.mapping.joints[p]].name +
                                                          "' is mapped to both " + PointName(p) + " and " + PointName(q));
      }
    }
  }
  for (int j = 0; j < kJointCount; ++j)
    if (c.mapping.joints[j] >= 0) c.rig.joints[c.mapping.joints[j]].hanim = j;
  const std::vector<Vec3> rest = RestPositions(c.rig);
  if (Status s = Measure(&c, rest, options); !s) return s.error();
  return c;
}

// --- retargeting ----------------------------------------------------------------------------

Expected<Export> RetargetClip(const Clip& clip, const Character& c, RootMotion root_motion) {
  if (root_motion == RootMotion::kGroundRoot) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "--root-motion ground adds a root bone, and a character keeps its own skeleton: use hips or in-place");
  }
  const Rig& rig = c.rig;
  const int n = rig.size();
  const JointMapping& m = c.mapping;
  const Skeleton& sk = clip.skeleton;
  const Quat file_from = c.file_from_imhap;
  const Quat imhap_from = file_from.conjugate();
  const RigWorld rest_world = RigWorldTransforms(rig, RestFrame(rig));

  // imhap's rest points (rest frames are parallel to the world)
  ModelPose rest_model;
  ForwardKinematics(sk, Pose::Rest(sk), &rest_model);
  auto imhap_rest_point = [&](int point) {
    return point < kJointCount ? rest_model.joint_positions[point]
                               : rest_model.site_positions[Index(kMappedTips[point - kJointCount])];
  };
  // per H-Anim joint, the rotation that turns the character's rest bone onto imhap's
  std::array<Quat, kJointCount> swing;
  swing.fill(Quat::Identity());
  for (int j = 0; j < kJointCount; ++j) {
    if (kJointParents[j] >= 0) swing[j] = swing[kJointParents[j]];
    const int next = BoneNext(j);
    if (next < 0 || m.joints[j] < 0 || m.joints[next] < 0) continue;
    const Vec3 theirs = imhap_from * (rest_world.positions[m.joints[next]] - rest_world.positions[m.joints[j]]);
    const Vec3 ours = imhap_rest_point(next) - imhap_rest_point(j);
    if (theirs.norm() < 1e-6 || ours.norm() < 1e-6) continue;
    swing[j] = Quat::FromTwoVectors(theirs, ours).normalized();
  }
  // a mapped joint's world orientation = file_from * R_imhap * fixed[c]
  std::vector<int> hanim_of(n, -1);
  std::vector<Quat> fixed(n, Quat::Identity());
  for (int j = 0; j < kJointCount; ++j) {
    const int joint = m.joints[j];
    if (joint < 0) continue;
    hanim_of[joint] = j;
    fixed[joint] = (swing[j] * imhap_from * rest_world.orientations[joint]).normalized();
  }

  Export out;
  out.rig = rig;
  out.meshes = c.meshes;
  out.fps = clip.fps;
  out.root_motion = root_motion;
  out.generator = "imhap 0.1.0";
  out.stature = sk.stature;
  {
    // the clip's own tracks
    ExportOptions options;
    options.shapes = false;
    Export own = MakeExport(clip, options);
    out.contacts = std::move(own.contacts);
    out.keyframes = std::move(own.keyframes);
    out.motions = std::move(own.motions);
  }
  // the hips carry the motion; joints above them (an armature) stay at rest
  const int root = m[Joint::kHumanoidRoot];
  Vec3 root_position = Vec3::Zero();
  bool root_placed = false;
  const Vec3 floor_lift(0.0, c.floor_height, 0.0);
  std::vector<Quat> world(n);
  std::vector<Vec3> pos(n);
  std::vector<Quat> target(n);
  std::vector<bool> is_target(n, false);
  auto solve_world = [&]() {
    for (int i = 0; i < n; ++i) {
      const int parent = rig.joints[i].parent;
      const Quat parent_world = parent < 0 ? Quat::Identity() : world[parent];
      world[i] = is_target[i] ? target[i] : (parent_world * rig.joints[i].rest_rotation).normalized();
      pos[i] = i == root && root_placed ? root_position
               : parent < 0                 ? rig.joints[i].rest_translation
                                            : pos[parent] + parent_world * rig.joints[i].rest_translation;
    }
  };
  const int lhip = m[Joint::kLHip], rhip = m[Joint::kRHip];
  out.frames.reserve(clip.frames.size());
  for (const ClipFrame& frame : clip.frames) {
    const ModelPose& model = frame.model;
    const Vec3 r = frame.pose.root_translation;
    const Vec3 shift = root_motion == RootMotion::kInPlace ? Vec3(r.x(), 0.0, r.z()) : Vec3::Zero();
    auto to_file = [&](const Vec3& p) -> Vec3 { return file_from * (p - shift + floor_lift); };
    std::fill(is_target.begin(), is_target.end(), false);
    for (int i = 0; i < n; ++i) {
      if (hanim_of[i] < 0) continue;
      target[i] = (file_from * model.joint_orientations[hanim_of[i]] * fixed[i]).normalized();
      is_target[i] = true;
    }
    // the hips at rest first; then moved so that the hip joints' midpoint is imhap's
    root_placed = false;
    solve_world();
    const Vec3 hips_now = 0.5 * (pos[lhip] + pos[rhip]);
    const Vec3 hips_want = to_file(0.5 * (model.joint_positions[Index(Joint::kLHip)] + model.joint_positions[Index(Joint::kRHip)]));
    root_position = pos[root] + (hips_want - hips_now);
    root_placed = true;
    auto solve = [&]() { solve_world(); };
    solve();
    // each leg: the knee in the plane of hip, ankle target and imhap's knee; the ankle on its target
    for (Side side : {Side::kLeft, Side::kRight}) {
      const int hip = m[HipJoint(side)], knee = m[KneeJoint(side)], ankle = m[AnkleJoint(side)];
      const Vec3 ankle_want = to_file(model.joint_positions[Index(AnkleJoint(side))]);
      const Vec3 knee_pole = to_file(model.joint_positions[Index(KneeJoint(side))]);
      const Vec3 h = pos[hip];
      const double a = (pos[knee] - h).norm(), b = (pos[ankle] - pos[knee]).norm();
      Vec3 to_ankle = ankle_want - h;
      const double d_raw = to_ankle.norm();
      if (a < 1e-9 || b < 1e-9 || d_raw < 1e-9) continue;
      const Vec3 u = to_ankle / d_raw;
      const double d = std::clamp(d_raw, std::abs(a - b) + 1e-9, a + b - 1e-12);
      const double along = (a * a - b * b + d * d) / (2.0 * d);
      const double height = std::sqrt(std::max(0.0, a * a - along * along));
      Vec3 v = (knee_pole - h) - (knee_pole - h).dot(u) * u;
      if (v.norm() < 1e-9) v = world[hip] * Vec3::UnitZ() - (world[hip] * Vec3::UnitZ()).dot(u) * u;
      v.normalize();
      const Vec3 knee_want = h + along * u + height * v;
      const Quat turn_thigh = Quat::FromTwoVectors(pos[knee] - h, knee_want - h);
      target[hip] = (turn_thigh * world[hip]).normalized();
      is_target[hip] = true;
      solve();
      const Quat turn_shank = Quat::FromTwoVectors(pos[ankle] - pos[knee], ankle_want - pos[knee]);
      target[knee] = (turn_shank * world[knee]).normalized();
      is_target[knee] = true;
      solve();
    }
    RigFrame f;
    f.translations.resize(n);
    f.rotations.resize(n);
    for (int i = 0; i < n; ++i) {
      const int parent = rig.joints[i].parent;
      f.translations[i] = rig.joints[i].rest_translation;
      if (parent < 0) {
        f.translations[i] = pos[i];
        f.rotations[i] = world[i];
      } else {
        f.rotations[i] = (world[parent].conjugate() * world[i]).normalized();
        if (i == root) f.translations[i] = world[parent].conjugate() * (pos[i] - pos[parent]);
      }
    }
    out.frames.push_back(std::move(f));
    out.com.push_back(to_file(frame.com));
  }
  return out;
}

Expected<std::string> SerializeCharacterClip(const Character& c, const Export& retargeted, ClipFormat format,
                                             const ClipWriteOptions& options) {
  if (format == ClipFormat::kBvh && c.format == CharacterFormat::kBvh) {
    return ExportToBvh(retargeted, BvhLayout{c.metres_per_unit, c.bvh_channels});
  }
  Export ex = retargeted;
  // the scene where the character stands in it: imhap's world in the file's frame, on its floor
  for (ExportMesh mesh : options.scene_meshes) {
    for (Vec3& p : mesh.positions) p = c.file_from_imhap * (p + Vec3(0.0, c.floor_height, 0.0));
    ex.meshes.push_back(std::move(mesh));
  }
  if ((format == ClipFormat::kGlb || format == ClipFormat::kGltf) && c.format == CharacterFormat::kGltf) {
    return AddAnimationToGltf(c.source_bytes, c.source, c.gltf_nodes, ex, GltfWriteOptions{format == ClipFormat::kGlb});
  }
  // every other output is Y up: a file that stands along another axis (a Z-up BVH) is turned
  const Vec3 up = c.file_from_imhap * Vec3::UnitY();
  if ((up - Vec3::UnitY()).norm() > 1e-9) RotateExport(&ex, Quat::FromTwoVectors(up, Vec3::UnitY()));
  return SerializeExport(ex, format, options);
}

std::string CharacterReportJson(const Character& c) {
  Json j;
  j["file"] = c.source;
  j["joints"] = c.rig.size();
  j["unit_m"] = c.metres_per_unit;
  j["unit_reason"] = c.unit_reason;
  j["mapping_table"] = c.mapping.table;
  Json mapping = Json::object();
  for (int p = 0; p < kMappedPointCount; ++p)
    mapping[PointName(p)] = c.mapping.joints[p] >= 0 ? Json(c.rig.joints[c.mapping.joints[p]].name) : Json(nullptr);
  j["mapping"] = mapping;
  Json unmapped = Json::array();
  for (int i = 0; i < c.rig.size(); ++i) {
    if (std::find(c.mapping.joints.begin(), c.mapping.joints.end(), i) == c.mapping.joints.end())
      unmapped.push_back(c.rig.joints[i].name);
  }
  j["unmapped_joints"] = unmapped;
  Json lengths = Json::object();
  for (int s = 0; s < kJointCount; ++s) lengths[std::string(kSegmentNames[s])] = c.body.segments[s].length;
  j["segment_lengths_m"] = lengths;
  j["stature_m"] = c.skeleton.stature;
  j["mass_kg"] = c.skeleton.total_mass;
  const Vec3 forward = c.file_from_imhap * Vec3::UnitZ(), up = c.file_from_imhap * Vec3::UnitY();
  j["facing"] = {forward.x(), forward.y(), forward.z()};
  j["up"] = {up.x(), up.y(), up.z()};
  j["floor_height_m"] = c.floor_height;
  j["notes"] = c.notes;
  return j.dump(2);
}

}  // namespace imhap
