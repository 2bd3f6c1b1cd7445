#include "imhap/io/gltf.h"
#include "imhap/io/limits.h"

// Debian's libtinygltf is built with its defaults (stb_image and stb_image_write enabled, file
// system callbacks on), which is what the header declares without any TINYGLTF_* macro.
#include <tiny_gltf.h>

#include <Eigen/SVD>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <utility>

namespace imhap {
namespace {

static_assert(std::endian::native == std::endian::little, "glTF buffers are little-endian");

using tinygltf::Value;

// --- transforms ---------------------------------------------------------------------------

// A similarity transform x -> t + s * (q * x): a glTF node's TRS with a uniform scale.
struct Xform {
  Vec3 t = Vec3::Zero();
  Quat q = Quat::Identity();
  double s = 1.0;
};

Xform operator*(const Xform& a, const Xform& b) {
  return {a.t + a.s * (a.q * b.t), (a.q * b.q).normalized(), a.s * b.s};
}

// b such that a * b = c
Xform Relative(const Xform& a, const Xform& c) {
  const Quat inverse = a.q.conjugate();
  return {inverse * (c.t - a.t) / a.s, (inverse * c.q).normalized(), c.s / a.s};
}

Xform Rigid(const Xform& x) { return {x.t, x.q, 1.0}; }

bool Finite(const Vec3& v) { return v.allFinite(); }
bool Finite(const Quat& q) { return q.coeffs().allFinite(); }

std::string Number(double v) {
  std::ostringstream out;
  out.precision(9);
  out << v;
  return out.str();
}

std::string NodeLabel(const tinygltf::Model& model, int node) {
  const std::string& name = model.nodes[std::size_t(node)].name;
  return name.empty() ? "node " + std::to_string(node) : "node " + std::to_string(node) + " '" + name + "'";
}

// --- writing ------------------------------------------------------------------------------

// Appends data to one buffer of a model as buffer views and accessors.
class BufferWriter {
 public:
  BufferWriter(tinygltf::Model* model, int buffer) : model_(model), buffer_(buffer) {}

  int View(const void* data, std::size_t bytes, int target) {
    std::vector<unsigned char>& out = model_->buffers[std::size_t(buffer_)].data;
    while (out.size() % 4 != 0) out.push_back(0);
    tinygltf::BufferView view;
    view.buffer = buffer_;
    view.byteOffset = out.size();
    view.byteLength = bytes;
    view.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    out.insert(out.end(), p, p + bytes);
    model_->bufferViews.push_back(std::move(view));
    return int(model_->bufferViews.size()) - 1;
  }

  // `values` holds `components` floats per element; min and max are set when asked (from the
  // float values themselves, as the validator compares them)
  int Floats(const std::vector<float>& values, int type, int components, bool min_max, int target = 0) {
    tinygltf::Accessor accessor;
    accessor.bufferView = View(values.data(), values.size() * sizeof(float), target);
    accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    accessor.count = values.size() / std::size_t(components);
    accessor.type = type;
    if (min_max && !values.empty()) {
      accessor.minValues.assign(std::size_t(components), std::numeric_limits<double>::infinity());
      accessor.maxValues.assign(std::size_t(components), -std::numeric_limits<double>::infinity());
      for (std::size_t i = 0; i < values.size(); ++i) {
        const std::size_t c = i % std::size_t(components);
        accessor.minValues[c] = std::min(accessor.minValues[c], double(values[i]));
        accessor.maxValues[c] = std::max(accessor.maxValues[c], double(values[i]));
      }
    }
    return Add(std::move(accessor));
  }

  template <class T>
  int Integers(const std::vector<T>& values, int component_type, int type, int components, int target) {
    tinygltf::Accessor accessor;
    accessor.bufferView = View(values.data(), values.size() * sizeof(T), target);
    accessor.componentType = component_type;
    accessor.count = values.size() / std::size_t(components);
    accessor.type = type;
    return Add(std::move(accessor));
  }

 private:
  int Add(tinygltf::Accessor accessor) {
    model_->accessors.push_back(std::move(accessor));
    return int(model_->accessors.size()) - 1;
  }

  tinygltf::Model* model_;
  int buffer_;
};

// One animated node: its local rotation and/or translation per frame (an empty vector: none).
struct NodeTrack {
  int node = 0;
  std::vector<Quat> rotations;
  std::vector<Vec3> translations;
};

// Adds one LINEAR animation of `frames` frames at `fps`, the key times i / fps.
// `first`: before the model's other animations (the one viewers play and Blender makes active)
Status AppendAnimation(tinygltf::Model* model, BufferWriter* writer, const std::string& name, double fps,
                       int frames, const std::vector<NodeTrack>& tracks, Value extras, bool first = false) {
  std::vector<float> times(static_cast<std::size_t>(frames));
  for (int i = 0; i < frames; ++i) {
    times[std::size_t(i)] = float(i / fps);
    if (i > 0 && !(times[std::size_t(i)] > times[std::size_t(i) - 1])) {
      return MakeError(ErrorCode::kOutOfRange, "glTF: key times " + std::to_string(i - 1) + " and " + std::to_string(i) +
                                                   " are the same in single precision at " + Number(fps) + " fps");
    }
  }
  tinygltf::Animation animation;
  animation.name = name;
  const int input = writer->Floats(times, TINYGLTF_TYPE_SCALAR, 1, true);
  auto add_channel = [&](int node, const char* path, int output) {
    tinygltf::AnimationSampler sampler;
    sampler.input = input;
    sampler.output = output;
    sampler.interpolation = "LINEAR";
    animation.samplers.push_back(std::move(sampler));
    tinygltf::AnimationChannel channel;
    channel.sampler = int(animation.samplers.size()) - 1;
    channel.target_node = node;
    channel.target_path = path;
    animation.channels.push_back(std::move(channel));
  };
  for (const NodeTrack& track : tracks) {
    if (!track.rotations.empty()) {
      std::vector<float> values;
      values.reserve(track.rotations.size() * 4);
      Quat previous = Quat::Identity();
      for (std::size_t i = 0; i < track.rotations.size(); ++i) {
        Quat q = track.rotations[i].normalized();
        if (i > 0 && q.dot(previous) < 0.0) q.coeffs() = -q.coeffs();  // the shorter way from the last key
        previous = q;
        values.insert(values.end(), {float(q.x()), float(q.y()), float(q.z()), float(q.w())});
      }
      add_channel(track.node, "rotation", writer->Floats(values, TINYGLTF_TYPE_VEC4, 4, false));
    }
    if (!track.translations.empty()) {
      std::vector<float> values;
      values.reserve(track.translations.size() * 3);
      for (const Vec3& t : track.translations) values.insert(values.end(), {float(t.x()), float(t.y()), float(t.z())});
      add_channel(track.node, "translation", writer->Floats(values, TINYGLTF_TYPE_VEC3, 3, false));
    }
  }
  if (animation.channels.empty()) return Status::Ok();  // nothing moves: no animation (glTF needs a channel)
  animation.extras = std::move(extras);
  if (first) {
    model->animations.insert(model->animations.begin(), std::move(animation));
  } else {
    model->animations.push_back(std::move(animation));
  }
  return Status::Ok();
}

// rounded to a micrometre (or a microsecond), so that the JSON stays short
double Micro(double v) {
  const double r = std::round(v * 1e6) / 1e6;
  return r == 0.0 ? 0.0 : r;
}

Value Vec3Value(const Vec3& v) {
  return Value(Value::Array{Value(Micro(v.x())), Value(Micro(v.y())), Value(Micro(v.z()))});
}

// imhap's tracks, as documented in docs/formats/gltf.md
Value ExportExtras(const Export& ex) {
  Value::Object o;
  o["fps"] = Value(ex.fps);
  o["frame_count"] = Value(ex.frame_count());
  o["duration"] = Value(ex.duration());
  o["root_motion"] = Value(std::string(RootMotionName(ex.root_motion)));
  if (ex.stature > 0.0) o["stature"] = Value(ex.stature);
  if (!ex.generator.empty()) o["generator"] = Value(ex.generator);
  Value::Object contacts;
  for (const FlagTrack& track : ex.contacts) {
    Value::Array intervals;
    for (std::size_t i = 0; i < track.values.size();) {
      if (!track.values[i]) {
        ++i;
        continue;
      }
      std::size_t last = i;
      while (last + 1 < track.values.size() && track.values[last + 1]) ++last;
      intervals.push_back(Value(Value::Array{Value(int(i)), Value(int(last))}));
      i = last + 1;
    }
    contacts[track.name] = Value(std::move(intervals));
  }
  o["contacts"] = Value(std::move(contacts));
  Value::Array keyframes;
  for (const ExportKeyframe& key : ex.keyframes) {
    Value::Object k;
    k["frame"] = Value(key.frame);
    k["time"] = Value(Micro(key.frame / ex.fps));
    k["name"] = Value(key.name);
    k["motion"] = Value(key.motion);
    keyframes.push_back(Value(std::move(k)));
  }
  o["keyframes"] = Value(std::move(keyframes));
  Value::Array motions;
  for (const ExportMotion& motion : ex.motions) {
    Value::Object m;
    m["motion"] = Value(motion.motion);
    m["first_frame"] = Value(motion.first_frame);
    m["last_frame"] = Value(motion.last_frame);
    motions.push_back(Value(std::move(m)));
  }
  o["motions"] = Value(std::move(motions));
  if (!ex.com.empty()) {
    Value::Array com;
    com.reserve(ex.com.size());
    for (const Vec3& c : ex.com) com.push_back(Vec3Value(c));
    o["com"] = Value(std::move(com));
  }
  return Value(std::move(o));
}

// An export's consistency: what the writers index without checking.
Status CheckExport(const Export& ex, bool shapes) {
  auto fail = [](const std::string& what) { return MakeError(ErrorCode::kInvalidArgument, "glTF: " + what); };
  const int n = ex.rig.size();
  if (n == 0) return fail("the rig has no joints");
  for (int i = 0; i < n; ++i) {
    const RigJoint& joint = ex.rig.joints[std::size_t(i)];
    if (joint.parent < -1 || joint.parent >= i) {
      return fail("joint " + std::to_string(i) + " '" + joint.name + "': parent " + std::to_string(joint.parent) +
                  " is not an earlier joint");
    }
    if (!Finite(joint.rest_translation) || !Finite(joint.rest_rotation) || joint.rest_rotation.norm() < 1e-9) {
      return fail("joint '" + joint.name + "': the rest transform is not finite");
    }
  }
  if (!(ex.fps > 0.0) || !std::isfinite(ex.fps)) return fail("fps " + Number(ex.fps) + ": expected > 0");
  for (int f = 0; f < ex.frame_count(); ++f) {
    const RigFrame& frame = ex.frames[std::size_t(f)];
    if (int(frame.translations.size()) != n || int(frame.rotations.size()) != n) {
      return fail("frame " + std::to_string(f) + " has " + std::to_string(frame.translations.size()) +
                  " translations and " + std::to_string(frame.rotations.size()) + " rotations for " +
                  std::to_string(n) + " joints");
    }
    for (int i = 0; i < n; ++i) {
      if (!Finite(frame.translations[std::size_t(i)]) || !Finite(frame.rotations[std::size_t(i)]) ||
          frame.rotations[std::size_t(i)].norm() < 1e-9) {
        return fail("frame " + std::to_string(f) + ", joint '" + ex.rig.joints[std::size_t(i)].name +
                    "': the transform is not finite (or the rotation is zero)");
      }
    }
  }
  for (const FlagTrack& track : ex.contacts) {
    if (int(track.values.size()) != ex.frame_count()) {
      return fail("contact track '" + track.name + "' has " + std::to_string(track.values.size()) + " values for " +
                  std::to_string(ex.frame_count()) + " frames");
    }
  }
  if (!ex.com.empty() && int(ex.com.size()) != ex.frame_count()) {
    return fail("com has " + std::to_string(ex.com.size()) + " values for " + std::to_string(ex.frame_count()) + " frames");
  }
  if (shapes) {
    for (const SegmentShape& shape : ex.shapes) {
      if (shape.joint < 0 || shape.joint >= n) {
        return fail("shape '" + shape.segment + "': joint " + std::to_string(shape.joint) + " is not in the rig");
      }
      if (!Finite(shape.a) || !Finite(shape.b) || !(shape.radius > 0.0) || !std::isfinite(shape.radius)) {
        return fail("shape '" + shape.segment + "': the axis or the radius is not finite and positive");
      }
    }
  }
  return Status::Ok();
}

// The body mesh: one capsule per shape, posed at rest, every vertex bound to its shape's joint.
struct MeshData {
  std::vector<float> positions, normals, weights;
  std::vector<std::uint16_t> joints;  // 4 per vertex
  std::vector<std::uint32_t> indices;
};

void AddCapsule(const Xform& joint_rest, const SegmentShape& shape, int joint, int segments, int rings, MeshData* mesh) {
  const Vec3 a = joint_rest.t + joint_rest.q * shape.a;
  const Vec3 b = joint_rest.t + joint_rest.q * shape.b;
  const double length = (b - a).norm();
  const Vec3 axis = length > 1e-9 ? Vec3((b - a) / length) : Vec3::UnitY();
  const Vec3 u = axis.unitOrthogonal();
  const Vec3 v = axis.cross(u);
  const std::uint32_t first = std::uint32_t(mesh->positions.size() / 3);
  auto vertex = [&](const Vec3& centre, const Vec3& normal) {
    const Vec3 p = centre + shape.radius * normal;
    mesh->positions.insert(mesh->positions.end(), {float(p.x()), float(p.y()), float(p.z())});
    const Vec3 n = normal.normalized();
    mesh->normals.insert(mesh->normals.end(), {float(n.x()), float(n.y()), float(n.z())});
    mesh->joints.insert(mesh->joints.end(), {std::uint16_t(joint), 0, 0, 0});
    mesh->weights.insert(mesh->weights.end(), {1.0f, 0.0f, 0.0f, 0.0f});
  };
  // latitude rings from a's pole to b's pole: a's hemisphere up to its equator, then b's from its
  // equator (one equator only for a sphere)
  struct Ring {
    double latitude;
    const Vec3* centre;
  };
  std::vector<Ring> ring_list;
  const double step = (kPi / 2) / rings;
  for (int k = rings - 1; k >= 0; --k) ring_list.push_back({-k * step, &a});
  for (int k = length > 1e-9 ? 0 : 1; k < rings; ++k) ring_list.push_back({k * step, &b});
  vertex(a, -axis);
  for (const Ring& ring : ring_list) {
    for (int j = 0; j < segments; ++j) {
      const double theta = 2.0 * kPi * j / segments;
      const Vec3 radial = std::cos(theta) * u + std::sin(theta) * v;
      vertex(*ring.centre, std::cos(ring.latitude) * radial + std::sin(ring.latitude) * axis);
    }
  }
  vertex(b, axis);
  const std::uint32_t s = std::uint32_t(segments);
  const std::uint32_t ring_count = std::uint32_t(ring_list.size());
  auto at = [&](std::uint32_t ring, std::uint32_t j) { return first + 1 + ring * s + j % s; };
  const std::uint32_t top = first + 1 + ring_count * s;
  for (std::uint32_t j = 0; j < s; ++j) {  // counter-clockwise seen from outside
    mesh->indices.insert(mesh->indices.end(), {first, at(0, j + 1), at(0, j)});
    for (std::uint32_t r = 0; r + 1 < ring_count; ++r) {
      mesh->indices.insert(mesh->indices.end(), {at(r, j), at(r, j + 1), at(r + 1, j + 1)});
      mesh->indices.insert(mesh->indices.end(), {at(r, j), at(r + 1, j + 1), at(r + 1, j)});
    }
    mesh->indices.insert(mesh->indices.end(), {top, at(ring_count - 1, j), at(ring_count - 1, j + 1)});
  }
}

// An export's meshes (ExportMesh) as glTF meshes, each on a node at the scene's root: a skinned
// one with the skin `skin` (its four largest weights, renormalised; rig joint j is skin joint j),
// a static one (the scene's boxes) without. Skinned meshes are left out when `skin` < 0.
void AddExportMeshes(tinygltf::Model* model, BufferWriter* writer, const std::vector<ExportMesh>& meshes, int skin,
                     int joints, tinygltf::Scene* scene) {
  for (const ExportMesh& in : meshes) {
    if (in.skinned() && skin < 0) continue;
    const int count = int(in.positions.size());
    std::vector<float> positions, normals, weights;
    std::vector<std::uint16_t> joint_indices;
    std::vector<std::uint32_t> indices;
    std::vector<Vec3> smooth(in.positions.size(), Vec3::Zero());
    for (const auto& t : in.triangles) {
      if (t[0] < 0 || t[1] < 0 || t[2] < 0 || t[0] >= count || t[1] >= count || t[2] >= count) continue;
      const Vec3 face = (in.positions[t[1]] - in.positions[t[0]]).cross(in.positions[t[2]] - in.positions[t[0]]);
      for (int k : t) smooth[k] += face, indices.push_back(std::uint32_t(k));
    }
    if (indices.empty()) continue;
    for (int v = 0; v < count; ++v) {
      const Vec3& p = in.positions[v];
      const Vec3 normal = smooth[v].norm() > 1e-20 ? Vec3(smooth[v].normalized()) : Vec3(Vec3::UnitY());
      positions.insert(positions.end(), {float(p.x()), float(p.y()), float(p.z())});
      normals.insert(normals.end(), {float(normal.x()), float(normal.y()), float(normal.z())});
      if (!in.skinned()) continue;
      std::vector<VertexWeight> w;
      if (v < int(in.weights.size()))
        for (const VertexWeight& x : in.weights[v])
          if (x.joint >= 0 && x.joint < joints && x.weight > 0.0) w.push_back(x);
      std::stable_sort(w.begin(), w.end(), [](const VertexWeight& a, const VertexWeight& b) { return a.weight > b.weight; });
      if (w.size() > 4) w.resize(4);
      double sum = 0.0;
      for (const VertexWeight& x : w) sum += x.weight;
      if (w.empty() || !(sum > 0.0)) w = {VertexWeight{0, 1.0}}, sum = 1.0;
      float written = 0.0f;
      for (std::size_t k = 0; k < 4; ++k) {
        const bool has = k < w.size();
        joint_indices.push_back(std::uint16_t(has ? w[k].joint : 0));
        // the last weight takes what rounding left, so that the four sum to 1 in float
        const float value = !has ? 0.0f : k + 1 == w.size() ? 1.0f - written : float(w[k].weight / sum);
        written += value;
        weights.push_back(value);
      }
    }
    tinygltf::Primitive primitive;
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    primitive.attributes["POSITION"] = writer->Floats(positions, TINYGLTF_TYPE_VEC3, 3, true, TINYGLTF_TARGET_ARRAY_BUFFER);
    primitive.attributes["NORMAL"] = writer->Floats(normals, TINYGLTF_TYPE_VEC3, 3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
    if (in.skinned()) {
      if (joints <= 256) {
        const std::vector<std::uint8_t> small(joint_indices.begin(), joint_indices.end());
        primitive.attributes["JOINTS_0"] = writer->Integers(small, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_VEC4,
                                                            4, TINYGLTF_TARGET_ARRAY_BUFFER);
      } else {
        primitive.attributes["JOINTS_0"] = writer->Integers(joint_indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                                            TINYGLTF_TYPE_VEC4, 4, TINYGLTF_TARGET_ARRAY_BUFFER);
      }
      primitive.attributes["WEIGHTS_0"] = writer->Floats(weights, TINYGLTF_TYPE_VEC4, 4, false, TINYGLTF_TARGET_ARRAY_BUFFER);
    }
    if (count <= 65535) {
      const std::vector<std::uint16_t> small(indices.begin(), indices.end());
      primitive.indices = writer->Integers(small, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR, 1,
                                           TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    } else {
      primitive.indices = writer->Integers(indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, 1,
                                           TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    }
    tinygltf::Material material;
    material.name = in.name;
    material.pbrMetallicRoughness.baseColorFactor = {in.color.x(), in.color.y(), in.color.z(), 1.0};
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 0.8;
    model->materials.push_back(std::move(material));
    primitive.material = int(model->materials.size()) - 1;
    tinygltf::Mesh mesh;
    mesh.name = in.name;
    mesh.primitives.push_back(std::move(primitive));
    model->meshes.push_back(std::move(mesh));
    tinygltf::Node node;
    node.name = in.name;
    node.mesh = int(model->meshes.size()) - 1;
    if (in.skinned()) node.skin = skin;
    model->nodes.push_back(std::move(node));
    scene->nodes.push_back(int(model->nodes.size()) - 1);
  }
}

std::vector<double> Translation(const Vec3& t) { return {t.x(), t.y(), t.z()}; }
std::vector<double> Rotation(const Quat& q) { return {q.x(), q.y(), q.z(), q.w()}; }

Status CheckOptions(const GltfWriteOptions& options) {
  if (options.capsule_segments < 3 || options.capsule_segments > 64) {
    return MakeError(ErrorCode::kOutOfRange,
                     "glTF: capsule_segments " + std::to_string(options.capsule_segments) + ": expected 3..64");
  }
  if (options.capsule_rings < 1 || options.capsule_rings > 16) {
    return MakeError(ErrorCode::kOutOfRange, "glTF: capsule_rings " + std::to_string(options.capsule_rings) + ": expected 1..16");
  }
  return Status::Ok();
}

std::string Base64(const std::vector<unsigned char>& data) {
  static constexpr char kDigits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((data.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < data.size(); i += 3) {
    const std::uint32_t n = std::uint32_t(data[i]) << 16 | (i + 1 < data.size() ? std::uint32_t(data[i + 1]) << 8 : 0u) |
                            (i + 2 < data.size() ? std::uint32_t(data[i + 2]) : 0u);
    out += kDigits[(n >> 18) & 63];
    out += kDigits[(n >> 12) & 63];
    out += i + 1 < data.size() ? kDigits[(n >> 6) & 63] : '=';
    out += i + 2 < data.size() ? kDigits[n & 63] : '=';
  }
  return out;
}

// images as they were read: a URI to a file stays that URI, an embedded (data URI) image is
// embedded again from its original bytes, an image in a buffer view stays there (tinygltf does
// not call this for those)
bool WriteImageAsRead(const std::string*, const std::string*, const tinygltf::Image* image, bool, std::string* out_uri,
                      void*) {
  if (!image->uri.empty() && image->uri.rfind("data:", 0) != 0) return false;
  if (image->image.empty()) return false;
  *out_uri = "data:" + (image->mimeType.empty() ? std::string("application/octet-stream") : image->mimeType) +
             ";base64," + Base64(image->image);
  return true;
}

Expected<std::string> Serialise(tinygltf::Model* model, bool binary) {
  tinygltf::TinyGLTF gltf;
  gltf.SetImageWriter(&WriteImageAsRead, nullptr);
  std::ostringstream out;
  try {
    if (!gltf.WriteGltfSceneToStream(model, out, !binary, binary)) {
      return MakeError(ErrorCode::kIo, "glTF: tinygltf could not write the model");
    }
  } catch (const std::exception& e) {
    return MakeError(ErrorCode::kIo, std::string("glTF: tinygltf could not write the model: ") + e.what());
  }
  return out.str();
}

// --- reading ------------------------------------------------------------------------------

// Keeps an image's encoded bytes (without decoding them) when they come from a URI, so that
// AddAnimationToGltf can write them back; images in buffer views stay there untouched.
bool KeepImageBytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int, const unsigned char* bytes,
                    int size, void*) {
  if (image->bufferView < 0 && bytes != nullptr && size > 0) image->image.assign(bytes, bytes + size);
  return true;
}

// File access for external buffers and images: regular files only (not /dev/zero or a FIFO, which
// would never end), of at most kMaxGltfBufferBytes together (the bytes read so far are counted in
// the callbacks' user data); tinygltf never writes.
struct ExternalBudget {
  std::uint64_t read = 0;
};

bool RegularFileExists(const std::string& path, void*) {
  std::error_code error;
  return std::filesystem::is_regular_file(path, error);
}

std::string SamePath(const std::string& path, void*) { return path; }

bool ReadRegularFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user_data) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    if (err) *err += "'" + path + "' is not a regular file. ";
    return false;
  }
  const std::uintmax_t size = std::filesystem::file_size(path, error);
  if (error) {
    if (err) *err += "'" + path + "' cannot be read. ";
    return false;
  }
  auto* budget = static_cast<ExternalBudget*>(user_data);
  if (budget && (size > kMaxGltfBufferBytes || budget->read + size > kMaxGltfBufferBytes)) {
    if (err) {
      *err += "'" + path + "' (" + ByteCount(size) + ") would make the external files read more than the " +
              ByteCount(kMaxGltfBufferBytes) + " imhap reads for a glTF file (its limit). ";
    }
    return false;
  }
  if (budget) budget->read += size;
  std::ifstream in(path, std::ios::binary);
  out->resize(std::size_t(size));
  if (!in || !in.read(reinterpret_cast<char*>(out->data()), std::streamsize(size))) {
    if (err) *err += "'" + path + "' cannot be read. ";
    return false;
  }
  return true;
}

bool RefuseToWrite(std::string* err, const std::string& path, const std::vector<unsigned char>&, void*) {
  if (err) *err += "'" + path + "': not written (imhap writes no files through tinygltf). ";
  return false;
}

std::string Tidy(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  while (!text.empty() && text.back() == ' ') text.pop_back();
  std::string out;
  for (char c : text) {
    if (c == ' ' && !out.empty() && out.back() == ' ') continue;
    out += c;
  }
  return out;
}

std::uint32_t ReadU32(const unsigned char* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

// The buffers' byteLengths, checked before tinygltf allocates them (it reads an external buffer
// whole and copies the BIN chunk once per buffer that names it): together at most
// kMaxGltfBufferBytes. Long strings (data URIs) are dropped while parsing, so that this costs
// little memory; JSON errors are left to tinygltf.
Status CheckBuffers(std::string_view json, const std::string& source) {
  const auto keep = [](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    return !(event == nlohmann::json::parse_event_t::value && parsed.is_string() && parsed.get_ref<const std::string&>().size() > 256);
  };
  const nlohmann::json j = nlohmann::json::parse(json.begin(), json.end(), keep, /*allow_exceptions=*/false);
  if (!j.is_object()) return Status::Ok();
  const auto buffers = j.find("buffers");
  if (buffers == j.end() || !buffers->is_array()) return Status::Ok();
  double total = 0.0;
  for (std::size_t i = 0; i < buffers->size(); ++i) {
    const nlohmann::json& buffer = (*buffers)[i];
    if (!buffer.is_object()) continue;
    const auto length = buffer.find("byteLength");
    if (length == buffer.end() || !length->is_number()) continue;
    const double bytes = length->get<double>();
    if (!(bytes >= 0.0)) continue;
    total += bytes;
    if (total > double(kMaxGltfBufferBytes)) {
      return MakeError(ErrorCode::kLimit,
                       source + ": buffers[" + std::to_string(i) + "].byteLength: " + length->dump() + " bytes makes " +
                           (i == 0 ? std::string("the buffer") : "buffers 0 to " + std::to_string(i)) + " " +
                           ByteCount(std::uint64_t(std::min(total, 1e18))) + ", more than the " +
                           ByteCount(kMaxGltfBufferBytes) + " imhap reads for a glTF file (its limit)");
    }
  }
  return Status::Ok();
}

Expected<tinygltf::Model> LoadModel(std::string_view bytes, const std::string& source) {
  auto fail = [&](const std::string& what) { return MakeError(ErrorCode::kParse, source + ": " + what); };
  if (bytes.size() > std::numeric_limits<std::uint32_t>::max()) return fail("larger than 4 GiB, which glTF does not allow");
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const bool glb = bytes.size() >= 4 && bytes.substr(0, 4) == "glTF";
  std::string_view json = bytes;
  std::size_t glb_length = 0;
  if (glb) {
    // the container, checked here so that tinygltf only sees a consistent one
    if (bytes.size() < 20) return fail("truncated GLB: " + std::to_string(bytes.size()) + " bytes, the header needs 20");
    const std::uint32_t version = ReadU32(data + 4), length = ReadU32(data + 8);
    const std::uint32_t json_length = ReadU32(data + 12), json_type = ReadU32(data + 16);
    if (version != 2) return fail("GLB version " + std::to_string(version) + ": expected 2");
    if (length > bytes.size()) {
      return fail("truncated GLB: the header says " + std::to_string(length) + " bytes, the file has " +
                  std::to_string(bytes.size()));
    }
    if (json_type != 0x4E4F534Au) return fail("GLB: the first chunk is not JSON");
    if (std::uint64_t(json_length) + 20 > length) {
      return fail("truncated GLB: the JSON chunk of " + std::to_string(json_length) + " bytes does not fit in " +
                  std::to_string(length) + " bytes");
    }
    std::uint64_t end = 20ull + json_length;
    if (end < length) {
      if (end + 8 > length) return fail("GLB: " + std::to_string(length - end) + " stray bytes after the JSON chunk");
      const std::uint32_t bin_length = ReadU32(data + end), bin_type = ReadU32(data + end + 4);
      if (bin_type != 0x004E4942u) return fail("GLB: the second chunk is not BIN");
      if (end + 8 + bin_length > length) {
        return fail("truncated GLB: the BIN chunk of " + std::to_string(bin_length) + " bytes does not fit in " +
                    std::to_string(length) + " bytes");
      }
    }
    json = bytes.substr(20, json_length);
    glb_length = length;
  }
  // tinygltf reads JSON values recursively: nesting, members and values are checked first (the
  // position is in the JSON chunk of a .glb), then the buffers' sizes
  if (Status limits = CheckJsonLimits(json, glb ? source + " (JSON chunk)" : source); !limits) return limits.error();
  if (Status buffers = CheckBuffers(json, source); !buffers) return buffers.error();
  tinygltf::Model model;
  tinygltf::TinyGLTF gltf;
  gltf.SetImageLoader(&KeepImageBytes, nullptr);
  ExternalBudget budget;
  gltf.SetFsCallbacks({&RegularFileExists, &SamePath, &ReadRegularFile, &RefuseToWrite, &budget});
  std::string err, warn;
  const std::string base_dir = std::filesystem::path(source).parent_path().string();
  bool ok = false;
  try {
    ok = glb ? gltf.LoadBinaryFromMemory(&model, &err, &warn, data, unsigned(glb_length), base_dir)
             : gltf.LoadASCIIFromString(&model, &err, &warn, json.data(), unsigned(json.size()), base_dir);
  } catch (const std::exception& e) {
    ok = false;
    err = e.what();
  } catch (...) {
    ok = false;
    err = "an unknown exception";
  }
  if (!ok) {
    err = Tidy(err);
    return fail("not a valid glTF " + std::string(glb ? "binary" : "file") + ": tinygltf: " +
                (err.empty() ? "could not load it" : err));
  }
  return model;
}

// A model's node tree, checked: every child index in range, one parent per node, no cycles.
struct NodeTree {
  std::vector<int> parent;
};

Expected<NodeTree> BuildNodeTree(const tinygltf::Model& model, const std::string& source) {
  auto fail = [&](const std::string& what) { return MakeError(ErrorCode::kParse, source + ": " + what); };
  const int n = int(model.nodes.size());
  NodeTree tree;
  tree.parent.assign(std::size_t(n), -1);
  for (int p = 0; p < n; ++p) {
    for (int c : model.nodes[std::size_t(p)].children) {
      if (c < 0 || c >= n) return fail(NodeLabel(model, p) + ": child " + std::to_string(c) + " is not a node");
      if (c == p) return fail(NodeLabel(model, p) + " is its own child");
      if (tree.parent[std::size_t(c)] >= 0) {
        return fail(NodeLabel(model, c) + " is a child of both node " + std::to_string(tree.parent[std::size_t(c)]) +
                    " and node " + std::to_string(p));
      }
      tree.parent[std::size_t(c)] = p;
    }
  }
  // cycles: walk up from every node; 1 = on the current walk, 2 = known to reach a root
  std::vector<std::uint8_t> state(std::size_t(n), 0);
  std::vector<int> walk;
  for (int start = 0; start < n; ++start) {
    walk.clear();
    int node = start;
    while (node >= 0 && state[std::size_t(node)] == 0) {
      state[std::size_t(node)] = 1;
      walk.push_back(node);
      node = tree.parent[std::size_t(node)];
    }
    if (node >= 0 && state[std::size_t(node)] == 1) return fail(NodeLabel(model, node) + " is its own ancestor");
    for (int w : walk) state[std::size_t(w)] = 2;
  }
  return tree;
}

// A node's local transform: TRS or a matrix without shear; uniform positive scale only.
Expected<Xform> NodeLocal(const tinygltf::Model& model, int index, const std::string& source) {
  const tinygltf::Node& node = model.nodes[std::size_t(index)];
  auto fail = [&](const std::string& what) {
    return MakeError(ErrorCode::kInvalidArgument, source + ": " + NodeLabel(model, index) + ": " + what);
  };
  Xform x;
  Vec3 scale = Vec3::Ones();
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16) return fail("a matrix of " + std::to_string(node.matrix.size()) + " numbers, expected 16");
    Eigen::Matrix4d m;
    for (int i = 0; i < 16; ++i) m(i % 4, i / 4) = node.matrix[std::size_t(i)];  // column-major
    if (!m.allFinite()) return fail("the matrix is not finite");
    if (std::abs(m(3, 0)) > 1e-9 || std::abs(m(3, 1)) > 1e-9 || std::abs(m(3, 2)) > 1e-9 || std::abs(m(3, 3) - 1.0) > 1e-9) {
      return fail("the matrix is not affine (its last row is not 0 0 0 1)");
    }
    const Eigen::Matrix3d linear = m.topLeftCorner<3, 3>();
    scale = Vec3(linear.col(0).norm(), linear.col(1).norm(), linear.col(2).norm());
    if (scale.minCoeff() <= 1e-12) return fail("the matrix is singular");
    Eigen::Matrix3d rotation = linear;
    for (int c = 0; c < 3; ++c) rotation.col(c) /= scale[c];
    if ((rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-5) {
      return fail("the matrix has a shear, which imhap's rigs cannot hold");
    }
    if (rotation.determinant() < 0) return fail("the matrix mirrors (a negative scale), which imhap's rigs cannot hold");
    x.t = m.topRightCorner<3, 1>();
    x.q = Quat(rotation).normalized();
  } else {
    if (!node.translation.empty()) {
      if (node.translation.size() != 3) return fail("a translation of " + std::to_string(node.translation.size()) + " numbers");
      x.t = Vec3(node.translation[0], node.translation[1], node.translation[2]);
    }
    if (!node.rotation.empty()) {
      if (node.rotation.size() != 4) return fail("a rotation of " + std::to_string(node.rotation.size()) + " numbers");
      const Quat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
      if (!Finite(q) || q.norm() < 1e-6) return fail("the rotation is not a unit quaternion");
      x.q = q.normalized();
    }
    if (!node.scale.empty()) {
      if (node.scale.size() != 3) return fail("a scale of " + std::to_string(node.scale.size()) + " numbers");
      scale = Vec3(node.scale[0], node.scale[1], node.scale[2]);
    }
    if (!Finite(x.t) || !Finite(scale)) return fail("the transform is not finite");
  }
  if (!(scale.minCoeff() > 0.0)) {
    return fail("scale (" + Number(scale.x()) + ", " + Number(scale.y()) + ", " + Number(scale.z()) +
                "): a zero or negative scale, which imhap's rigs cannot hold");
  }
  if (scale.maxCoeff() > scale.minCoeff() * (1.0 + 1e-6)) {
    return fail("scale (" + Number(scale.x()) + ", " + Number(scale.y()) + ", " + Number(scale.z()) +
                "): a non-uniform scale, which imhap's rigs cannot hold (only uniform scales are folded into the "
                "translations)");
  }
  x.s = scale.mean();
  return x;
}

// Rest world transforms of nodes, computed on demand (ancestors first, without recursion).
class RestWorlds {
 public:
  RestWorlds(const tinygltf::Model& model, const NodeTree& tree, const std::string& source)
      : model_(model), tree_(tree), source_(source), local_(model.nodes.size()), world_(model.nodes.size()),
        known_(model.nodes.size(), 0) {}

  Expected<Xform> World(int node) {
    std::vector<int> chain;
    for (int n = node; n >= 0 && !known_[std::size_t(n)]; n = tree_.parent[std::size_t(n)]) chain.push_back(n);
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const int n = *it;
      auto local = NodeLocal(model_, n, source_);
      if (!local) return local.error();
      local_[std::size_t(n)] = *local;
      const int p = tree_.parent[std::size_t(n)];
      const Xform world = p >= 0 ? world_[std::size_t(p)] * *local : *local;
      if (!Finite(world.t) || !Finite(world.q) || !(world.s >= 1e-9 && world.s <= 1e9)) {
        return MakeError(ErrorCode::kInvalidArgument,
                         source_ + ": " + NodeLabel(model_, n) + ": its world transform is out of range (scale " +
                             Number(world.s) + "; imhap needs finite translations and a scale in [1e-9, 1e9])");
      }
      world_[std::size_t(n)] = world;
      known_[std::size_t(n)] = 1;
      order_.push_back(n);
    }
    return world_[std::size_t(node)];
  }
  // after World(node): its local transform
  const Xform& Local(int node) const { return local_[std::size_t(node)]; }
  // the nodes World has computed, parents before children
  const std::vector<int>& order() const { return order_; }

 private:
  const tinygltf::Model& model_;
  const NodeTree& tree_;
  const std::string& source_;
  std::vector<Xform> local_, world_;
  std::vector<std::uint8_t> known_;
  std::vector<int> order_;
};

// for each node, its nearest ancestor in `member` (-1 if none), without recursion
std::vector<int> NearestMemberAncestors(const NodeTree& tree, const std::vector<std::uint8_t>& member) {
  const std::size_t n = tree.parent.size();
  std::vector<int> nearest(n, -2);  // -2: not computed yet
  std::vector<int> chain;
  for (std::size_t start = 0; start < n; ++start) {
    chain.clear();
    int node = int(start);
    int found = -1;
    while (node >= 0 && nearest[std::size_t(node)] == -2) {
      chain.push_back(node);
      const int p = tree.parent[std::size_t(node)];
      if (p >= 0 && member[std::size_t(p)]) {
        found = p;
        node = -1;
        break;
      }
      node = p;
    }
    if (node >= 0) found = nearest[std::size_t(node)];
    // every node on the chain above the last has the same answer, unless it is a member's child
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      nearest[std::size_t(*it)] = found;
      if (member[std::size_t(*it)]) found = *it;
    }
  }
  return nearest;
}

bool IsEndSiteNode(const tinygltf::Node& node) {
  return node.extras.IsObject() && node.extras.Has("end_site") && node.extras.Get("end_site").IsBool() &&
         node.extras.Get("end_site").Get<bool>();
}

// An accessor's values as doubles, `components` per element (normalised integers scaled to
// 0..1); nullopt when it is not that shape, is sparse or runs past its buffer.
std::optional<std::vector<double>> AccessorValues(const tinygltf::Model& model, int index, int components) {
  if (index < 0 || index >= int(model.accessors.size())) return std::nullopt;
  const tinygltf::Accessor& a = model.accessors[std::size_t(index)];
  if (a.sparse.isSparse || a.bufferView < 0 || a.bufferView >= int(model.bufferViews.size())) return std::nullopt;
  if (tinygltf::GetNumComponentsInType(std::uint32_t(a.type)) != components) return std::nullopt;
  const tinygltf::BufferView& view = model.bufferViews[std::size_t(a.bufferView)];
  if (view.buffer < 0 || view.buffer >= int(model.buffers.size())) return std::nullopt;
  const std::vector<unsigned char>& data = model.buffers[std::size_t(view.buffer)].data;
  const int size = tinygltf::GetComponentSizeInBytes(std::uint32_t(a.componentType));
  if (size <= 0) return std::nullopt;
  const std::size_t element = std::size_t(size) * std::size_t(components);
  const std::size_t stride = view.byteStride ? view.byteStride : element;
  const std::size_t start = view.byteOffset + a.byteOffset;
  // the last element ends within the view, and the view within the buffer
  if (a.count == 0 || stride < element || view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset ||
      a.byteOffset > view.byteLength || element > view.byteLength - a.byteOffset ||
      a.count - 1 > (view.byteLength - a.byteOffset - element) / stride) {
    return std::nullopt;
  }
  std::vector<double> out;
  out.reserve(a.count * std::size_t(components));
  for (std::size_t i = 0; i < a.count; ++i) {
    const unsigned char* p = data.data() + start + i * stride;
    for (int c = 0; c < components; ++c, p += size) {
      double v = 0.0;
      switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); v = f; break; }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: v = p[0] / (a.normalized ? 255.0 : 1.0); break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { std::uint16_t u; std::memcpy(&u, p, 2); v = u / (a.normalized ? 65535.0 : 1.0); break; }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { std::uint32_t u; std::memcpy(&u, p, 4); v = u; break; }
        default: return std::nullopt;
      }
      out.push_back(v);
    }
  }
  return out;
}

// The meshes skinned with the first skin (their TRIANGLES primitives: POSITION, JOINTS_0,
// WEIGHTS_0, indices), at the rig's rest pose, weights on the rig's joints. A primitive that
// cannot be read is left out.
void ReadSkinnedMeshes(const tinygltf::Model& model, const std::vector<int>& rig_index, const std::vector<Xform>& world,
                       GltfCharacter* character) {
  if (model.skins.empty()) return;
  const tinygltf::Skin& skin = model.skins.front();
  const std::size_t joints = skin.joints.size();
  // per skin joint: the rig joint and bind -> rest (both rigid)
  std::vector<int> joint_of(joints, -1);
  std::vector<Eigen::Affine3d> bind_to_rest(joints, Eigen::Affine3d::Identity());
  std::optional<std::vector<double>> inverse_binds;
  if (skin.inverseBindMatrices >= 0) inverse_binds = AccessorValues(model, skin.inverseBindMatrices, 16);
  for (std::size_t k = 0; k < joints; ++k) {
    const int node = skin.joints[k];
    if (node < 0 || node >= int(rig_index.size()) || rig_index[std::size_t(node)] < 0) continue;
    const int joint = rig_index[std::size_t(node)];
    joint_of[k] = joint;
    Eigen::Affine3d rest = Eigen::Affine3d::Identity();
    rest.linear() = world[std::size_t(joint)].q.toRotationMatrix();
    rest.translation() = world[std::size_t(joint)].t;
    Eigen::Affine3d bind = Eigen::Affine3d::Identity();
    if (inverse_binds && inverse_binds->size() >= 16 * (k + 1)) {
      Eigen::Matrix4d m;
      for (int e = 0; e < 16; ++e) m(e % 4, e / 4) = (*inverse_binds)[16 * k + std::size_t(e)];  // column-major
      if (!m.allFinite() || std::abs(m.topLeftCorner<3, 3>().determinant()) < 1e-12) continue;
      bind = Eigen::Affine3d(m.inverse());
      Eigen::JacobiSVD<Eigen::Matrix3d> svd(bind.linear(), Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
      if (r.determinant() < 0) r = -r;
      bind.linear() = r;
    }
    bind_to_rest[k] = rest * bind.inverse();
  }
  constexpr std::size_t kMaxVertices = 1000000;
  for (const tinygltf::Node& node : model.nodes) {
    if (node.mesh < 0 || node.mesh >= int(model.meshes.size()) || node.skin != 0) continue;
    const tinygltf::Mesh& mesh = model.meshes[std::size_t(node.mesh)];
    ExportMesh out;
    out.name = node.name.empty() ? mesh.name : node.name;
    for (const tinygltf::Primitive& primitive : mesh.primitives) {
      if (primitive.mode != TINYGLTF_MODE_TRIANGLES && primitive.mode != -1) continue;
      auto attribute = [&](const char* name, int components) -> std::optional<std::vector<double>> {
        auto it = primitive.attributes.find(name);
        return it == primitive.attributes.end() ? std::nullopt : AccessorValues(model, it->second, components);
      };
      const auto positions = attribute("POSITION", 3), joint_ids = attribute("JOINTS_0", 4), weights = attribute("WEIGHTS_0", 4);
      if (!positions || !joint_ids || !weights) continue;
      const std::size_t count = positions->size() / 3;
      if (count > kMaxVertices || joint_ids->size() != 4 * count || weights->size() != 4 * count ||
          out.positions.size() + count > kMaxVertices) {
        continue;
      }
      std::vector<double> indices;
      if (primitive.indices >= 0) {
        auto read = AccessorValues(model, primitive.indices, 1);
        if (!read) continue;
        indices = std::move(*read);
      } else {
        for (std::size_t i = 0; i < count; ++i) indices.push_back(double(i));
      }
      const int first = int(out.positions.size());
      for (std::size_t v = 0; v < count; ++v) {
        const Vec3 p((*positions)[3 * v], (*positions)[3 * v + 1], (*positions)[3 * v + 2]);
        Vec3 rest = Vec3::Zero();
        double sum = 0.0;
        std::vector<VertexWeight> list;
        for (int c = 0; c < 4; ++c) {
          const double w = (*weights)[4 * v + std::size_t(c)];
          // (a FLOAT joint accessor may hold anything: range-checked before the cast)
          const double id = (*joint_ids)[4 * v + std::size_t(c)];
          if (!(w > 0.0) || !std::isfinite(w) || !(id >= 0.0 && id < double(joints))) continue;
          const std::size_t k = std::size_t(id);
          if (joint_of[k] < 0) continue;
          sum += w;
          rest += w * (bind_to_rest[k] * p);
          auto it = std::find_if(list.begin(), list.end(), [&](const VertexWeight& x) { return x.joint == joint_of[k]; });
          if (it == list.end()) {
            list.push_back({joint_of[k], w});
          } else {
            it->weight += w;
          }
        }
        if (!(sum > 0.0) || !rest.allFinite() || !p.allFinite()) {
          out.positions.push_back(p.allFinite() ? p : Vec3::Zero());
          out.weights.push_back({VertexWeight{0, 1.0}});
          continue;
        }
        for (VertexWeight& w : list) w.weight /= sum;
        out.positions.push_back(rest / sum);
        out.weights.push_back(std::move(list));
      }
      for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
        std::array<int, 3> tri{};
        bool ok = true;
        for (int c = 0; c < 3; ++c) {
          const double i = indices[t + std::size_t(c)];
          ok = ok && i >= 0 && i < double(count);
          tri[std::size_t(c)] = ok ? first + int(i) : 0;
        }
        if (ok) out.triangles.push_back(tri);
      }
    }
    if (!out.positions.empty() && !out.triangles.empty()) character->meshes.push_back(std::move(out));
  }
}

}  // namespace

// --- the public functions -----------------------------------------------------------------

Expected<std::string> ExportToGltf(const Export& ex, const GltfWriteOptions& options) {
  if (Status ok = CheckOptions(options); !ok) return ok.error();
  if (Status ok = CheckExport(ex, true); !ok) return ok.error();
  const int n = ex.rig.size();
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = ex.generator;
  model.buffers.emplace_back();
  BufferWriter writer(&model, 0);

  // the joints
  std::vector<int> roots;
  for (int i = 0; i < n; ++i) {
    const RigJoint& joint = ex.rig.joints[std::size_t(i)];
    tinygltf::Node node;
    node.name = joint.name;
    node.translation = Translation(joint.rest_translation);
    const Quat q = joint.rest_rotation.normalized();
    if (q.coeffs() != Quat::Identity().coeffs()) node.rotation = Rotation(q);
    if (joint.end_site) node.extras = Value(Value::Object{{"end_site", Value(true)}});
    model.nodes.push_back(std::move(node));
    if (joint.parent < 0) {
      roots.push_back(i);
    } else {
      model.nodes[std::size_t(joint.parent)].children.push_back(i);
    }
  }

  // the skin: every joint, bound at rest
  const RigWorld rest = RigWorldTransforms(ex.rig, RestFrame(ex.rig));
  tinygltf::Skin skin;
  skin.name = ex.rig.name.empty() ? "skeleton" : ex.rig.name;
  std::vector<float> inverse_binds;
  inverse_binds.reserve(std::size_t(n) * 16);
  for (int i = 0; i < n; ++i) {
    skin.joints.push_back(i);
    Eigen::Matrix4d bind = Eigen::Matrix4d::Identity();
    bind.topLeftCorner<3, 3>() = rest.orientations[std::size_t(i)].toRotationMatrix();
    bind.topRightCorner<3, 1>() = rest.positions[std::size_t(i)];
    const Eigen::Matrix4d inverse = bind.inverse();
    for (int k = 0; k < 16; ++k) inverse_binds.push_back(float(inverse(k % 4, k / 4)));  // column-major
  }
  skin.inverseBindMatrices = writer.Floats(inverse_binds, TINYGLTF_TYPE_MAT4, 16, false);
  if (roots.size() == 1) skin.skeleton = roots.front();
  model.skins.push_back(std::move(skin));

  tinygltf::Scene scene;
  scene.name = ex.rig.name.empty() ? "imhap" : ex.rig.name;
  scene.nodes = roots;

  // the body: one capsule per shape, skinned rigidly, on a node at the scene root
  if (!ex.shapes.empty()) {
    if (n > 65536) return MakeError(ErrorCode::kOutOfRange, "glTF: " + std::to_string(n) + " joints is more than a skinned mesh can index");
    MeshData mesh;
    for (const SegmentShape& shape : ex.shapes) {
      const Xform joint_rest{rest.positions[std::size_t(shape.joint)], rest.orientations[std::size_t(shape.joint)], 1.0};
      AddCapsule(joint_rest, shape, shape.joint, options.capsule_segments, options.capsule_rings, &mesh);
    }
    tinygltf::Primitive primitive;
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    primitive.attributes["POSITION"] =
        writer.Floats(mesh.positions, TINYGLTF_TYPE_VEC3, 3, true, TINYGLTF_TARGET_ARRAY_BUFFER);
    primitive.attributes["NORMAL"] = writer.Floats(mesh.normals, TINYGLTF_TYPE_VEC3, 3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
    if (n <= 256) {
      const std::vector<std::uint8_t> joints(mesh.joints.begin(), mesh.joints.end());
      primitive.attributes["JOINTS_0"] = writer.Integers(joints, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_VEC4,
                                                         4, TINYGLTF_TARGET_ARRAY_BUFFER);
    } else {
      primitive.attributes["JOINTS_0"] = writer.Integers(mesh.joints, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                                         TINYGLTF_TYPE_VEC4, 4, TINYGLTF_TARGET_ARRAY_BUFFER);
    }
    primitive.attributes["WEIGHTS_0"] = writer.Floats(mesh.weights, TINYGLTF_TYPE_VEC4, 4, false, TINYGLTF_TARGET_ARRAY_BUFFER);
    const std::size_t vertices = mesh.positions.size() / 3;
    if (vertices <= 65535) {
      const std::vector<std::uint16_t> indices(mesh.indices.begin(), mesh.indices.end());
      primitive.indices = writer.Integers(indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR, 1,
                                          TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    } else {
      primitive.indices = writer.Integers(mesh.indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, 1,
                                          TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    }
    tinygltf::Material material;
    material.name = "body";
    material.pbrMetallicRoughness.baseColorFactor = {0.8, 0.62, 0.5, 1.0};
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 0.7;
    model.materials.push_back(std::move(material));
    primitive.material = 0;
    tinygltf::Mesh body;
    body.name = "body";
    body.primitives.push_back(std::move(primitive));
    model.meshes.push_back(std::move(body));
    tinygltf::Node body_node;
    body_node.name = "body";
    body_node.mesh = 0;
    body_node.skin = 0;
    model.nodes.push_back(std::move(body_node));
    scene.nodes.push_back(int(model.nodes.size()) - 1);
  }
  AddExportMeshes(&model, &writer, ex.meshes, 0, n, &scene);
  model.scenes.push_back(std::move(scene));
  model.defaultScene = 0;

  // the animation: rotations of every joint but the end sites, translations where they move
  if (ex.frame_count() > 0) {
    std::vector<NodeTrack> tracks;
    for (int i = 0; i < n; ++i) {
      const RigJoint& joint = ex.rig.joints[std::size_t(i)];
      if (joint.end_site) continue;
      NodeTrack track;
      track.node = i;
      bool moves = false;
      for (const RigFrame& frame : ex.frames) {
        track.rotations.push_back(frame.rotations[std::size_t(i)]);
        track.translations.push_back(frame.translations[std::size_t(i)]);
        moves = moves || (frame.translations[std::size_t(i)] - joint.rest_translation).norm() > 1e-9;
      }
      if (!moves) track.translations.clear();
      tracks.push_back(std::move(track));
    }
    if (Status ok = AppendAnimation(&model, &writer, options.animation_name, ex.fps, ex.frame_count(), tracks,
                                    ExportExtras(ex));
        !ok) {
      return ok.error();
    }
  }
  return Serialise(&model, options.binary);
}

Expected<GltfCharacter> ReadGltfCharacter(std::string_view bytes, const std::string& source) {
  auto loaded = LoadModel(bytes, source);
  if (!loaded) return loaded.error();
  const tinygltf::Model& model = *loaded;
  auto fail = [&](const std::string& what) { return MakeError(ErrorCode::kParse, source + ": " + what); };
  auto tree = BuildNodeTree(model, source);
  if (!tree) return tree.error();
  const int node_count = int(model.nodes.size());

  // the joints: the first skin's, or every node of the default scene
  std::vector<int> joints;
  std::vector<std::uint8_t> member(std::size_t(node_count), 0);
  std::string name;
  if (!model.skins.empty()) {
    const tinygltf::Skin& skin = model.skins.front();
    if (skin.joints.empty()) return fail("skin 0 has no joints");
    for (int j : skin.joints) {
      if (j < 0 || j >= node_count) return fail("skin 0: joint " + std::to_string(j) + " is not a node");
      if (member[std::size_t(j)]) return fail("skin 0 lists " + NodeLabel(model, j) + " twice");
      member[std::size_t(j)] = 1;
      joints.push_back(j);
    }
    name = skin.name;
  } else {
    std::vector<int> roots;
    const int scene = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (scene < int(model.scenes.size())) {
      for (int r : model.scenes[std::size_t(scene)].nodes) {
        if (r < 0 || r >= node_count) return fail("scene " + std::to_string(scene) + ": node " + std::to_string(r) + " is not a node");
        roots.push_back(r);
      }
      name = model.scenes[std::size_t(scene)].name;
    } else {
      for (int i = 0; i < node_count; ++i)
        if (tree->parent[std::size_t(i)] < 0) roots.push_back(i);
    }
    // depth first, children in their order, without recursion
    std::vector<int> stack(roots.rbegin(), roots.rend());
    while (!stack.empty()) {
      const int node = stack.back();
      stack.pop_back();
      if (member[std::size_t(node)]) continue;
      member[std::size_t(node)] = 1;
      joints.push_back(node);
      const std::vector<int>& children = model.nodes[std::size_t(node)].children;
      for (auto it = children.rbegin(); it != children.rend(); ++it) stack.push_back(*it);
    }
    if (joints.empty()) return fail("no skin and no nodes: there is no skeleton to read");
  }
  if (name.empty()) name = std::filesystem::path(source).stem().string();

  // parents: the nearest ancestor that is a joint; order: parents before children, otherwise as
  // listed
  const std::vector<int> nearest = NearestMemberAncestors(*tree, member);
  std::vector<int> order;
  std::vector<std::uint8_t> placed(std::size_t(node_count), 0);
  for (int j : joints) {
    std::vector<int> chain;
    for (int a = j; a >= 0 && !placed[std::size_t(a)]; a = nearest[std::size_t(a)]) chain.push_back(a);
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      placed[std::size_t(*it)] = 1;
      order.push_back(*it);
    }
  }
  std::vector<int> rig_index(std::size_t(node_count), -1);
  for (std::size_t i = 0; i < order.size(); ++i) rig_index[std::size_t(order[i])] = int(i);

  // rest transforms in the world frame, scales folded in
  RestWorlds worlds(model, *tree, source);
  GltfCharacter character;
  character.rig.name = name;
  std::vector<Xform> world(order.size());
  std::vector<int> joint_children(order.size(), 0);
  for (std::size_t i = 0; i < order.size(); ++i) {
    auto w = worlds.World(order[i]);
    if (!w) return w.error();
    world[i] = Rigid(*w);
    RigJoint joint;
    const tinygltf::Node& node = model.nodes[std::size_t(order[i])];
    joint.name = node.name.empty() ? "node_" + std::to_string(order[i]) : node.name;
    const int parent_node = nearest[std::size_t(order[i])];
    joint.parent = parent_node >= 0 ? rig_index[std::size_t(parent_node)] : -1;
    const Xform rest = joint.parent >= 0 ? Relative(world[std::size_t(joint.parent)], world[i]) : world[i];
    joint.rest_translation = rest.t;
    joint.rest_rotation = rest.q;
    joint.end_site = IsEndSiteNode(node);
    if (joint.parent >= 0) ++joint_children[std::size_t(joint.parent)];
    character.rig.joints.push_back(std::move(joint));
    character.nodes.push_back(order[i]);
  }
  // an end site is a tip
  for (std::size_t i = 0; i < order.size(); ++i)
    if (joint_children[i] > 0) character.rig.joints[i].end_site = false;
  ReadSkinnedMeshes(model, rig_index, world, &character);
  return character;
}

Expected<std::string> AddAnimationToGltf(std::string_view source_bytes, const std::string& source,
                                         const std::vector<int>& nodes, const Export& ex,
                                         const GltfWriteOptions& options) {
  if (Status ok = CheckExport(ex, false); !ok) return ok.error();
  if (ex.frame_count() == 0) return MakeError(ErrorCode::kInvalidArgument, "glTF: the export has no frames to add");
  auto loaded = LoadModel(source_bytes, source);
  if (!loaded) return loaded.error();
  tinygltf::Model& model = *loaded;
  auto fail = [&](const std::string& what) { return MakeError(ErrorCode::kInvalidArgument, source + ": " + what); };
  auto tree = BuildNodeTree(model, source);
  if (!tree) return tree.error();
  const int node_count = int(model.nodes.size());
  const int n = ex.rig.size();
  if (int(nodes.size()) != n) {
    return fail(std::to_string(nodes.size()) + " nodes given for a rig of " + std::to_string(n) + " joints");
  }
  std::vector<int> joint_of(std::size_t(node_count), -1);
  std::vector<std::uint8_t> member(std::size_t(node_count), 0);
  for (int i = 0; i < n; ++i) {
    const int node = nodes[std::size_t(i)];
    if (node < 0 || node >= node_count) {
      return fail("joint '" + ex.rig.joints[std::size_t(i)].name + "': node " + std::to_string(node) + " is not in the file");
    }
    if (member[std::size_t(node)]) return fail(NodeLabel(model, node) + " is given for two joints");
    member[std::size_t(node)] = 1;
    joint_of[std::size_t(node)] = i;
  }
  // the rig's hierarchy must be the file's
  const std::vector<int> nearest = NearestMemberAncestors(*tree, member);
  for (int i = 0; i < n; ++i) {
    const int parent = ex.rig.joints[std::size_t(i)].parent;
    const int expected = parent >= 0 ? nodes[std::size_t(parent)] : -1;
    if (nearest[std::size_t(nodes[std::size_t(i)])] != expected) {
      return fail("joint '" + ex.rig.joints[std::size_t(i)].name + "': its parent in the rig is not its parent in the file's node tree (" +
                  NodeLabel(model, nodes[std::size_t(i)]) + ")");
    }
  }
  RestWorlds worlds(model, *tree, source);
  for (int node : nodes) {
    if (auto w = worlds.World(node); !w) return w.error();
  }
  const std::vector<int> order = worlds.order();  // the joints' nodes and their ancestors, parents first

  // every frame: the joints' world transforms from the rig, the other nodes' from their parents,
  // then each joint node's local transform under its parent node
  std::vector<NodeTrack> tracks(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) tracks[std::size_t(i)].node = nodes[std::size_t(i)];
  std::vector<Xform> animated(static_cast<std::size_t>(node_count));
  for (const RigFrame& frame : ex.frames) {
    const RigWorld rig_world = RigWorldTransforms(ex.rig, frame);
    for (int node : order) {
      const int p = tree->parent[std::size_t(node)];
      const Xform& local = worlds.Local(node);
      const int joint = joint_of[std::size_t(node)];
      if (joint < 0) {
        animated[std::size_t(node)] = p >= 0 ? animated[std::size_t(p)] * local : local;
        continue;
      }
      const double scale = (p >= 0 ? animated[std::size_t(p)].s : 1.0) * local.s;
      animated[std::size_t(node)] = {rig_world.positions[std::size_t(joint)], rig_world.orientations[std::size_t(joint)], scale};
      const Xform x = p >= 0 ? Relative(animated[std::size_t(p)], animated[std::size_t(node)]) : animated[std::size_t(node)];
      tracks[std::size_t(joint)].rotations.push_back(x.q);
      tracks[std::size_t(joint)].translations.push_back(x.t);
    }
  }
  std::vector<NodeTrack> animated_tracks;
  for (int i = 0; i < n; ++i) {
    if (ex.rig.joints[std::size_t(i)].end_site) continue;
    NodeTrack& track = tracks[std::size_t(i)];
    const Xform& rest = worlds.Local(track.node);
    bool moves = false;
    for (const Vec3& t : track.translations) moves = moves || (t - rest.t).norm() > 1e-9 * (1.0 + rest.t.norm());
    if (!moves) track.translations.clear();
    // an animated node holds TRS, not a matrix
    tinygltf::Node& node = model.nodes[std::size_t(track.node)];
    if (!node.matrix.empty()) {
      node.matrix.clear();
      node.translation = Translation(rest.t);
      node.rotation = Rotation(rest.q);
      if (rest.s != 1.0) node.scale = {rest.s, rest.s, rest.s};
    }
    animated_tracks.push_back(std::move(track));
  }

  // the data: appended to buffer 0 (the BIN chunk of a .glb), or a new buffer of a .gltf
  int buffer = 0;
  if (options.binary) {
    if (model.buffers.empty()) model.buffers.emplace_back();
    model.buffers[0].uri.clear();
  } else {
    model.buffers.emplace_back();
    buffer = int(model.buffers.size()) - 1;
  }
  BufferWriter writer(&model, buffer);
  // the scene's static meshes (the character's own are in the file already)
  if (model.scenes.empty()) {
    model.scenes.emplace_back();
    for (int i = 0; i < node_count; ++i)
      if (tree->parent[std::size_t(i)] < 0) model.scenes[0].nodes.push_back(i);
  }
  const int scene = model.defaultScene >= 0 && model.defaultScene < int(model.scenes.size()) ? model.defaultScene : 0;
  AddExportMeshes(&model, &writer, ex.meshes, -1, n, &model.scenes[std::size_t(scene)]);
  // imhap's animation first: glTF viewers (three.js examples, Blender's importer) play the first
  if (Status ok = AppendAnimation(&model, &writer, options.animation_name, ex.fps, ex.frame_count(), animated_tracks,
                                  ExportExtras(ex), true);
      !ok) {
    return ok.error();
  }
  return Serialise(&model, options.binary);
}

}  // namespace imhap
