// Collada 1.4.1 writer: the rig as JOINT nodes with rest matrices, one matrix animation per
// animated joint, and (when the export has shapes) a skinned capsule body so that DCC tools
// build an armature with a visible, rigidly weighted mesh. See docs/formats/collada.md.
#include "imhap/io/collada.h"

#include <pugixml.hpp>

#include <charconv>
#include <cmath>
#include <set>
#include <string>
#include <unordered_map>
#include <string_view>
#include <vector>

namespace imhap {
namespace {

using Matrix4 = Eigen::Matrix4d;

// the dates every file states: fixed, so that the same input gives the same bytes
constexpr const char* kFixedDate = "2000-01-01T00:00:00Z";

Matrix4 RigidTransform(const Vec3& translation, const Quat& rotation) {
  Matrix4 m = Matrix4::Identity();
  m.topLeftCorner<3, 3>() = rotation.normalized().toRotationMatrix();
  m.topRightCorner<3, 1>() = translation;
  return m;
}

// shortest text that keeps 9 significant digits (a float's precision); no locale, no "-0"
void AppendNumber(std::string* out, double v) {
  if (!std::isfinite(v) || std::abs(v) < 1e-12) v = 0.0;
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::general, 9);
  out->append(buffer, result.ptr);
}

// Collada lists a matrix row by row (of the matrix that multiplies column vectors)
void AppendMatrix(std::string* out, const Matrix4& m) {
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      if (r || c) *out += ' ';
      AppendNumber(out, m(r, c));
    }
  }
}

std::string MatrixText(const Matrix4& m) {
  std::string text;
  AppendMatrix(&text, m);
  return text;
}

// an xs:NCName from a joint name: letters, digits, '_' and '.', not starting with a digit or
// '.'; '-' is left out so that the ids this writer derives ("<id>-anim") cannot collide
std::string IdFrom(std::string_view name) {
  std::string id;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.';
    id += ok ? c : '_';
  }
  if (id.empty() || (id[0] >= '0' && id[0] <= '9') || id[0] == '.') id = "_" + id;
  return id;
}

void SetText(pugi::xml_node node, const std::string& text) { node.append_child(pugi::node_pcdata).set_value(text.c_str()); }

pugi::xml_node Child(pugi::xml_node parent, const char* name) { return parent.append_child(name); }

void Attr(pugi::xml_node node, const char* name, const std::string& value) { node.append_attribute(name) = value.c_str(); }

// <source> with a float_array and an accessor of `stride` floats per element named by `params`
void FloatSource(pugi::xml_node parent, const std::string& id, const std::string& values, std::size_t count,
                 int stride, const std::vector<std::pair<const char*, const char*>>& params) {
  pugi::xml_node source = Child(parent, "source");
  Attr(source, "id", id);
  pugi::xml_node array = Child(source, "float_array");
  Attr(array, "id", id + "-array");
  Attr(array, "count", std::to_string(count * stride));
  SetText(array, values);
  pugi::xml_node accessor = Child(Child(source, "technique_common"), "accessor");
  Attr(accessor, "source", "#" + id + "-array");
  Attr(accessor, "count", std::to_string(count));
  Attr(accessor, "stride", std::to_string(stride));
  for (const auto& [name, type] : params) {
    pugi::xml_node param = Child(accessor, "param");
    Attr(param, "name", name);
    Attr(param, "type", type);
  }
}

void NameSource(pugi::xml_node parent, const std::string& id, const std::string& values, std::size_t count,
                const char* param_name) {
  pugi::xml_node source = Child(parent, "source");
  Attr(source, "id", id);
  pugi::xml_node array = Child(source, "Name_array");
  Attr(array, "id", id + "-array");
  Attr(array, "count", std::to_string(count));
  SetText(array, values);
  pugi::xml_node accessor = Child(Child(source, "technique_common"), "accessor");
  Attr(accessor, "source", "#" + id + "-array");
  Attr(accessor, "count", std::to_string(count));
  Attr(accessor, "stride", "1");
  pugi::xml_node param = Child(accessor, "param");
  Attr(param, "name", param_name);
  Attr(param, "type", "name");
}

void Input(pugi::xml_node parent, const char* semantic, const std::string& source, int offset = -1) {
  pugi::xml_node input = Child(parent, "input");
  Attr(input, "semantic", semantic);
  Attr(input, "source", "#" + source);
  if (offset >= 0) Attr(input, "offset", std::to_string(offset));
}

// a low-poly capsule around a-b (joint frame): rings of kSides points from the pole past a to
// the pole past b; appends positions (transformed by `world_from_joint`) and CCW triangles
constexpr int kSides = 8;
constexpr int kCapRings = 2;  // rings per hemisphere between the pole and the equator

void AppendCapsule(const SegmentShape& shape, const Matrix4& world_from_joint, std::vector<Vec3>* positions,
                   std::vector<int>* triangles) {
  Vec3 axis = shape.b - shape.a;
  const double length = axis.norm();
  axis = length > 1e-12 ? Vec3(axis / length) : Vec3::UnitY();
  // any unit vector across the axis, then the third by the cross product
  Vec3 u = std::abs(axis.x()) < 0.9 ? axis.cross(Vec3::UnitX()) : axis.cross(Vec3::UnitY());
  u.normalize();
  const Vec3 v = axis.cross(u);
  const int first = int(positions->size());
  auto add = [&](const Vec3& p) { positions->push_back((world_from_joint * p.homogeneous()).head<3>()); };
  // south pole, rings (south cap, equator at a, equator at b, north cap), north pole
  add(shape.a - shape.radius * axis);
  std::vector<std::pair<Vec3, double>> rings;  // (centre, latitude)
  for (int k = 1; k <= kCapRings; ++k) rings.emplace_back(shape.a, -kPi / 2 + k * (kPi / 2) / kCapRings);
  for (int k = 0; k < kCapRings; ++k) rings.emplace_back(shape.b, k * (kPi / 2) / kCapRings);
  for (const auto& [centre, latitude] : rings) {
    for (int s = 0; s < kSides; ++s) {
      const double a = 2 * kPi * s / kSides;
      const Vec3 radial = std::cos(a) * u + std::sin(a) * v;
      add(centre + shape.radius * (std::cos(latitude) * radial + std::sin(latitude) * axis));
    }
  }
  add(shape.b + shape.radius * axis);
  const int ring_count = int(rings.size());
  const int south = first, north = first + 1 + ring_count * kSides;
  auto ring = [&](int r, int s) { return first + 1 + r * kSides + (s % kSides); };
  for (int s = 0; s < kSides; ++s) {
    // u, v, axis are right-handed: going round the ring from u to v is counter-clockwise seen
    // from the north pole
    triangles->insert(triangles->end(), {south, ring(0, s + 1), ring(0, s)});
    for (int r = 0; r + 1 < ring_count; ++r) {
      triangles->insert(triangles->end(), {ring(r, s), ring(r, s + 1), ring(r + 1, s + 1)});
      triangles->insert(triangles->end(), {ring(r, s), ring(r + 1, s + 1), ring(r + 1, s)});
    }
    triangles->insert(triangles->end(), {ring(ring_count - 1, s), ring(ring_count - 1, s + 1), north});
  }
}

class StringWriter : public pugi::xml_writer {
 public:
  explicit StringWriter(std::string* out) : out_(out) {}
  void write(const void* data, size_t size) override { out_->append(static_cast<const char*>(data), size); }

 private:
  std::string* out_;
};

}  // namespace

std::string ExportToCollada(const Export& ex) {
  const Rig& rig = ex.rig;
  const int n = rig.size();
  const int frames = ex.frame_count();

  // ids: one per joint, unique; everything else derives from them with a '-' suffix
  std::vector<std::string> ids(n);
  std::set<std::string> used = {"imhap_scene", "body"};
  for (int j = 0; j < n; ++j) {
    std::string id = IdFrom(rig.joints[j].name);
    for (int k = 2; used.count(id); ++k) id = IdFrom(rig.joints[j].name) + "_" + std::to_string(k);
    used.insert(id);
    ids[j] = id;
  }

  pugi::xml_document doc;
  pugi::xml_node declaration = doc.append_child(pugi::node_declaration);
  declaration.append_attribute("version") = "1.0";
  declaration.append_attribute("encoding") = "utf-8";
  pugi::xml_node collada = Child(doc, "COLLADA");
  Attr(collada, "xmlns", "http://www.collada.org/2005/11/COLLADASchema");
  Attr(collada, "version", "1.4.1");

  // asset: who wrote it, fixed dates, metres, Y up
  pugi::xml_node asset = Child(collada, "asset");
  pugi::xml_node contributor = Child(asset, "contributor");
  SetText(Child(contributor, "authoring_tool"), ex.generator);
  SetText(Child(asset, "created"), kFixedDate);
  SetText(Child(asset, "modified"), kFixedDate);
  pugi::xml_node unit = Child(asset, "unit");
  Attr(unit, "name", "meter");
  Attr(unit, "meter", "1");
  SetText(Child(asset, "up_axis"), "Y_UP");

  // rest transforms: local, and world (for the skin's bind matrices and the mesh)
  std::vector<Matrix4> rest_world(n);
  for (int j = 0; j < n; ++j) {
    const RigJoint& joint = rig.joints[j];
    const Matrix4 local = RigidTransform(joint.rest_translation, joint.rest_rotation);
    rest_world[j] = joint.parent < 0 ? local : Matrix4(rest_world[joint.parent] * local);
  }

  // the visible body: one mesh of every capsule, each vertex bound to its joint with weight 1;
  // then the export's own meshes (a character's skinned ones, the scene's static ones)
  struct MeshOut {
    std::string id, name;
    std::vector<Vec3> positions;
    std::vector<int> triangles;
    std::vector<std::vector<VertexWeight>> weights;  // empty: static
    Vec3 color;
  };
  std::vector<MeshOut> meshes;
  {
    MeshOut body{"body", "body", {}, {}, {}, Vec3(0.8, 0.62, 0.5)};
    std::vector<int> vertex_joint;
    for (const SegmentShape& shape : ex.shapes) {
      if (shape.joint < 0 || shape.joint >= n || !(shape.radius > 0.0)) continue;
      AppendCapsule(shape, rest_world[shape.joint], &body.positions, &body.triangles);
      vertex_joint.resize(body.positions.size(), shape.joint);
    }
    for (int joint : vertex_joint) body.weights.push_back({VertexWeight{joint, 1.0}});
    if (!body.positions.empty()) meshes.push_back(std::move(body));
  }
  for (const ExportMesh& m : ex.meshes) {
    if (m.positions.empty() || m.triangles.empty()) continue;
    MeshOut out;
    std::string id = IdFrom(m.name.empty() ? std::string("mesh") : m.name);
    for (int k = 2; used.count(id); ++k) id = IdFrom(m.name.empty() ? std::string("mesh") : m.name) + "_" + std::to_string(k);
    used.insert(id);
    out.id = id;
    out.name = m.name.empty() ? id : m.name;
    out.positions = m.positions;
    const int count = int(m.positions.size());
    for (const auto& t : m.triangles) {
      if (t[0] < 0 || t[1] < 0 || t[2] < 0 || t[0] >= count || t[1] >= count || t[2] >= count) continue;
      out.triangles.insert(out.triangles.end(), {t[0], t[1], t[2]});
    }
    if (m.skinned()) {
      out.weights.resize(m.positions.size());
      for (int v = 0; v < count && v < int(m.weights.size()); ++v)
        for (const VertexWeight& w : m.weights[v])
          if (w.joint >= 0 && w.joint < n && w.weight > 0.0) out.weights[v].push_back(w);
    }
    out.color = m.color;
    meshes.push_back(std::move(out));
  }
  pugi::xml_node library_effects, library_materials, library_geometries, library_controllers;
  if (!meshes.empty()) {
    library_effects = Child(collada, "library_effects");
    library_materials = Child(collada, "library_materials");
    library_geometries = Child(collada, "library_geometries");
  }
  for (const MeshOut& m : meshes) {
    pugi::xml_node effect = Child(library_effects, "effect");
    Attr(effect, "id", m.id + "-effect");
    pugi::xml_node technique = Child(Child(effect, "profile_COMMON"), "technique");
    Attr(technique, "sid", "common");
    pugi::xml_node color = Child(Child(Child(technique, "lambert"), "diffuse"), "color");
    Attr(color, "sid", "diffuse");
    std::string rgb;
    for (int k = 0; k < 3; ++k) AppendNumber(&rgb, m.color[k]), rgb += ' ';
    SetText(color, rgb + "1");
    pugi::xml_node material = Child(library_materials, "material");
    Attr(material, "id", m.id + "-material");
    Attr(material, "name", m.name);
    Attr(Child(material, "instance_effect"), "url", "#" + m.id + "-effect");

    pugi::xml_node geometry = Child(library_geometries, "geometry");
    Attr(geometry, "id", m.id + "-mesh");
    Attr(geometry, "name", m.name);
    pugi::xml_node mesh = Child(geometry, "mesh");
    std::string text;
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
      if (i) text += ' ';
      AppendNumber(&text, m.positions[i].x());
      text += ' ';
      AppendNumber(&text, m.positions[i].y());
      text += ' ';
      AppendNumber(&text, m.positions[i].z());
    }
    FloatSource(mesh, m.id + "-mesh-positions", text, m.positions.size(), 3, {{"X", "float"}, {"Y", "float"}, {"Z", "float"}});
    pugi::xml_node vertices = Child(mesh, "vertices");
    Attr(vertices, "id", m.id + "-mesh-vertices");
    Input(vertices, "POSITION", m.id + "-mesh-positions");
    pugi::xml_node tris = Child(mesh, "triangles");
    Attr(tris, "material", m.id + "-material");
    Attr(tris, "count", std::to_string(m.triangles.size() / 3));
    Input(tris, "VERTEX", m.id + "-mesh-vertices", 0);
    text.clear();
    for (std::size_t i = 0; i < m.triangles.size(); ++i) {
      if (i) text += ' ';
      text += std::to_string(m.triangles[i]);
    }
    SetText(Child(tris, "p"), text);
    if (m.weights.empty()) continue;

    if (!library_controllers) library_controllers = Child(collada, "library_controllers");
    pugi::xml_node controller = Child(library_controllers, "controller");
    Attr(controller, "id", m.id + "-skin");
    Attr(controller, "name", m.name);
    pugi::xml_node skin = Child(controller, "skin");
    Attr(skin, "source", "#" + m.id + "-mesh");
    SetText(Child(skin, "bind_shape_matrix"), MatrixText(Matrix4::Identity()));
    std::string names, inverse_binds;
    for (int j = 0; j < n; ++j) {
      if (j) {
        names += ' ';
        inverse_binds += ' ';
      }
      names += ids[j];
      AppendMatrix(&inverse_binds, rest_world[j].inverse());
    }
    NameSource(skin, m.id + "-skin-joints", names, n, "JOINT");
    FloatSource(skin, m.id + "-skin-bind-poses", inverse_binds, n, 16, {{"TRANSFORM", "float4x4"}});
    // the distinct weights, in order of first use
    std::vector<double> weight_values;
    std::unordered_map<double, std::size_t> index_of_weight;  // (every weight is > 0: no -0 or NaN keys)
    std::string vcount, v, weight_text;
    for (std::size_t i = 0; i < m.weights.size(); ++i) {
      if (i) vcount += ' ';
      vcount += std::to_string(m.weights[i].size());
      for (const VertexWeight& w : m.weights[i]) {
        auto [it, added] = index_of_weight.try_emplace(w.weight, weight_values.size());
        if (added) weight_values.push_back(w.weight);
        const std::size_t index = it->second;
        if (!v.empty()) v += ' ';
        v += std::to_string(w.joint) + " " + std::to_string(index);
      }
    }
    for (std::size_t i = 0; i < weight_values.size(); ++i) {
      if (i) weight_text += ' ';
      AppendNumber(&weight_text, weight_values[i]);
    }
    FloatSource(skin, m.id + "-skin-weights", weight_text, weight_values.size(), 1, {{"WEIGHT", "float"}});
    pugi::xml_node joints = Child(skin, "joints");
    Input(joints, "JOINT", m.id + "-skin-joints");
    Input(joints, "INV_BIND_MATRIX", m.id + "-skin-bind-poses");
    pugi::xml_node weights = Child(skin, "vertex_weights");
    Attr(weights, "count", std::to_string(m.weights.size()));
    Input(weights, "JOINT", m.id + "-skin-joints", 0);
    Input(weights, "WEIGHT", m.id + "-skin-weights", 1);
    SetText(Child(weights, "vcount"), vcount);
    SetText(Child(weights, "v"), v);
  }

  // the animation: per animated joint its local matrix at every frame, sampled at i / fps
  if (frames > 0) {
    pugi::xml_node animations = Child(collada, "library_animations");
    std::string times;
    for (int i = 0; i < frames; ++i) {
      if (i) times += ' ';
      AppendNumber(&times, i / ex.fps);
    }
    std::string interpolation;
    for (int i = 0; i < frames; ++i) interpolation += i ? " LINEAR" : "LINEAR";
    for (int j = 0; j < n; ++j) {
      if (rig.joints[j].end_site) continue;
      const std::string id = ids[j] + "-anim";
      pugi::xml_node animation = Child(animations, "animation");
      Attr(animation, "id", id);
      Attr(animation, "name", rig.joints[j].name);
      FloatSource(animation, id + "-input", times, frames, 1, {{"TIME", "float"}});
      std::string matrices;
      matrices.reserve(std::size_t(frames) * 16 * 12);
      for (int i = 0; i < frames; ++i) {
        if (i) matrices += '\n';
        AppendMatrix(&matrices, RigidTransform(ex.frames[i].translations[j], ex.frames[i].rotations[j]));
      }
      FloatSource(animation, id + "-output", matrices, frames, 16, {{"TRANSFORM", "float4x4"}});
      NameSource(animation, id + "-interpolation", interpolation, frames, "INTERPOLATION");
      pugi::xml_node sampler = Child(animation, "sampler");
      Attr(sampler, "id", id + "-sampler");
      Input(sampler, "INPUT", id + "-input");
      Input(sampler, "OUTPUT", id + "-output");
      Input(sampler, "INTERPOLATION", id + "-interpolation");
      pugi::xml_node channel = Child(animation, "channel");
      Attr(channel, "source", "#" + id + "-sampler");
      Attr(channel, "target", ids[j] + "/transform");
    }
  }

  // the joint tree, each node at its rest matrix
  pugi::xml_node scene = Child(Child(collada, "library_visual_scenes"), "visual_scene");
  Attr(scene, "id", "imhap_scene");
  Attr(scene, "name", rig.name.empty() ? std::string("imhap") : rig.name);
  std::vector<pugi::xml_node> nodes(n);
  for (int j = 0; j < n; ++j) {
    const RigJoint& joint = rig.joints[j];
    pugi::xml_node parent = joint.parent < 0 ? scene : nodes[joint.parent];
    pugi::xml_node node = Child(parent, "node");
    Attr(node, "id", ids[j]);
    Attr(node, "sid", ids[j]);
    Attr(node, "name", joint.name);
    Attr(node, "type", "JOINT");
    pugi::xml_node matrix = Child(node, "matrix");
    Attr(matrix, "sid", "transform");
    SetText(matrix, MatrixText(RigidTransform(joint.rest_translation, joint.rest_rotation)));
    nodes[j] = node;
  }
  for (const MeshOut& m : meshes) {
    pugi::xml_node body = Child(scene, "node");
    Attr(body, "id", m.id);
    Attr(body, "name", m.name);
    Attr(body, "type", "NODE");
    pugi::xml_node instance;
    if (m.weights.empty()) {
      instance = Child(body, "instance_geometry");
      Attr(instance, "url", "#" + m.id + "-mesh");
    } else {
      instance = Child(body, "instance_controller");
      Attr(instance, "url", "#" + m.id + "-skin");
      for (int j = 0; j < n; ++j) {
        if (rig.joints[j].parent < 0) SetText(Child(instance, "skeleton"), "#" + ids[j]);
      }
    }
    pugi::xml_node material = Child(Child(Child(instance, "bind_material"), "technique_common"), "instance_material");
    Attr(material, "symbol", m.id + "-material");
    Attr(material, "target", "#" + m.id + "-material");
  }
  Attr(Child(Child(collada, "scene"), "instance_visual_scene"), "url", "#imhap_scene");

  // imhap's own tracks, for a reader that knows them (other readers skip <extra>)
  pugi::xml_node technique = Child(Child(collada, "extra"), "technique");
  Attr(technique, "profile", "imhap");
  std::string fps;
  AppendNumber(&fps, ex.fps);
  SetText(Child(technique, "fps"), fps);
  SetText(Child(technique, "root_motion"), std::string(RootMotionName(ex.root_motion)));
  for (const ExportMotion& motion : ex.motions) {
    pugi::xml_node node = Child(technique, "motion");
    Attr(node, "name", motion.motion);
    Attr(node, "first_frame", std::to_string(motion.first_frame));
    Attr(node, "last_frame", std::to_string(motion.last_frame));
  }
  for (const ExportKeyframe& key : ex.keyframes) {
    pugi::xml_node node = Child(technique, "keyframe");
    Attr(node, "frame", std::to_string(key.frame));
    Attr(node, "name", key.name);
    Attr(node, "motion", key.motion);
  }
  for (const FlagTrack& track : ex.contacts) {
    pugi::xml_node node = Child(technique, "contact");
    Attr(node, "site", track.name);
    std::string values;
    for (std::size_t i = 0; i < track.values.size(); ++i) {
      if (i) values += ' ';
      values += track.values[i] ? '1' : '0';
    }
    SetText(node, values);
  }

  std::string out;
  StringWriter writer(&out);
  doc.save(writer, "  ", pugi::format_indent, pugi::encoding_utf8);
  return out;
}

}  // namespace imhap
