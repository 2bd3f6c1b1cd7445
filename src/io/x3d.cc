// X3D H-Anim writer and reader (XML encoding, through pugixml). See docs/formats/x3d.md.
//
// The two frames: imhap's rig gives each joint a frame with its origin at the joint
// (world_from_joint = world_from_parent * T(translation) * R(rotation)); H-Anim gives each joint a
// Transform about its `center`, in the humanoid's rest coordinates (humanoid_from_joint =
// humanoid_from_parent * T(translation) * T(center) * R(rotation) * T(-center)), all of them the
// identity in the default pose. With O_j the joint's rest orientation in the rig and c_j its rest
// position, humanoid_from_joint = world_from_joint * R(O_j)^-1 * T(-c_j), which gives
//   rotation_j    = O_p * q_j * O_j^-1            (q_j the rig's local rotation, p the parent)
//   translation_j = c_p + O_p * t_j - c_j         (t_j the rig's local translation)
// and for humanoid_root (whose parent is the world): rotation = world orientation * O_root^-1,
// translation = world position - c_root.
#include "imhap/io/x3d.h"
#include "imhap/io/limits.h"

#include <pugixml.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace imhap {
namespace {

// --- shared -----------------------------------------------------------------------------------

// an X3D rigid transform: p -> rotation * p + translation
struct Rigid {
  Quat rotation = Quat::Identity();
  Vec3 translation = Vec3::Zero();
  Vec3 operator*(const Vec3& p) const { return rotation * p + translation; }
  Rigid operator*(const Rigid& o) const { return {(rotation * o.rotation).normalized(), rotation * o.translation + translation}; }
};

// X3D's Transform without scale: T(translation) * T(center) * R(rotation) * T(-center)
Rigid CenteredTransform(const Vec3& translation, const Vec3& center, const Quat& rotation) {
  return {rotation, translation + center - rotation * center};
}

constexpr std::string_view kMetadataName = "imhap";

// --- writing ----------------------------------------------------------------------------------

// shortest text that keeps 9 significant digits; no locale, no "-0", no 1e-17 noise
void AppendNumber(std::string* out, double v) {
  if (!std::isfinite(v) || std::abs(v) < 1e-12) v = 0.0;
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::general, 9);
  out->append(buffer, result.ptr);
}

std::string NumberText(double v) {
  std::string text;
  AppendNumber(&text, v);
  return text;
}

void AppendVec(std::string* out, const Vec3& v) {
  AppendNumber(out, v.x());
  *out += ' ';
  AppendNumber(out, v.y());
  *out += ' ';
  AppendNumber(out, v.z());
}

std::string VecText(const Vec3& v) {
  std::string text;
  AppendVec(&text, v);
  return text;
}

struct AxisAngle {
  Vec3 axis = Vec3::UnitZ();
  double angle = 0.0;
};

void AppendRotation(std::string* out, const AxisAngle& r) {
  AppendVec(out, r.axis);
  *out += ' ';
  AppendNumber(out, r.angle);
}

// the axis-angle of `q` with q's sign chosen next to `*previous` (then updated), so that a track
// of rotations stays continuous: the angle runs in [0, 2 pi), the axis keeps its direction
AxisAngle ContinuousAxisAngle(Quat q, Quat* previous, const Vec3& previous_axis) {
  q.normalize();
  if (q.dot(*previous) < 0) q.coeffs() = -q.coeffs();
  *previous = q;
  AxisAngle r;
  const double s = q.vec().norm();
  r.angle = 2.0 * std::atan2(s, q.w());
  r.axis = s > 1e-12 ? Vec3(q.vec() / s) : previous_axis;
  return r;
}

AxisAngle AxisAngleOf(const Quat& q) {
  Quat previous = Quat::Identity();
  return ContinuousAxisAngle(q, &previous, Vec3::UnitZ());
}

// an MFString element: quoted, with '"' and '\' escaped
std::string Quoted(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// an XML ID (DEF name) from a name: letters, digits, '_', '-', '.', not starting with a digit,
// '-' or '.'
std::string IdFrom(std::string_view name) {
  std::string id;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '-' || c == '.';
    id += ok ? c : '_';
  }
  return id;
}

class StringWriter : public pugi::xml_writer {
 public:
  explicit StringWriter(std::string* out) : out_(out) {}
  void write(const void* data, size_t size) override { out_->append(static_cast<const char*>(data), size); }

 private:
  std::string* out_;
};

void Attr(pugi::xml_node node, const char* name, const std::string& value) { node.append_attribute(name) = value.c_str(); }

// a Transform holding one capsule (a cylinder between two spheres) in the humanoid's rest frame
void AppendCapsule(pugi::xml_node parent, const Vec3& a, const Vec3& b, double radius, bool* appearance_defined) {
  auto appearance = [&](pugi::xml_node shape) {
    pugi::xml_node node = shape.append_child("Appearance");
    if (*appearance_defined) {
      Attr(node, "USE", "imhap_body_appearance");
    } else {
      Attr(node, "DEF", "imhap_body_appearance");
      Attr(node.append_child("Material"), "diffuseColor", "0.8 0.62 0.5");
      *appearance_defined = true;
    }
  };
  const Vec3 axis = b - a;
  const double length = axis.norm();
  pugi::xml_node transform = parent.append_child("Transform");
  Attr(transform, "translation", VecText(0.5 * (a + b)));
  if (length > 1e-9) {
    const Quat turn = Quat::FromTwoVectors(Vec3::UnitY(), axis / length);
    std::string rotation;
    AppendRotation(&rotation, AxisAngleOf(turn));
    Attr(transform, "rotation", rotation);
    pugi::xml_node shape = transform.append_child("Shape");
    appearance(shape);
    pugi::xml_node cylinder = shape.append_child("Cylinder");
    Attr(cylinder, "height", NumberText(length));
    Attr(cylinder, "radius", NumberText(radius));
    Attr(cylinder, "top", "false");
    Attr(cylinder, "bottom", "false");
  }
  for (double end : {-0.5, 0.5}) {
    pugi::xml_node cap = transform.append_child("Transform");
    if (length > 1e-9) Attr(cap, "translation", VecText(Vec3(0, end * length, 0)));
    pugi::xml_node shape = cap.append_child("Shape");
    appearance(shape);
    Attr(shape.append_child("Sphere"), "radius", NumberText(radius));
    if (length <= 1e-9) break;
  }
}

}  // namespace

std::string ExportToX3d(const Export& ex, const X3dWriteOptions& options) {
  const bool v20 = options.version == HAnimVersion::k20;
  const Rig& rig = ex.rig;
  const int n = rig.size();
  const int frames = ex.frame_count();
  std::vector<std::vector<int>> children(n);
  for (int j = 0; j < n; ++j) {
    if (rig.joints[j].parent >= 0 && rig.joints[j].parent < n) children[rig.joints[j].parent].push_back(j);
  }

  // the H-Anim skeleton: humanoid_root's subtree (or the first root's); tips become sites
  enum Kind { kNone, kJoint, kSite };
  int root = rig.FindHAnim(Joint::kHumanoidRoot);
  for (int j = 0; j < n && root < 0; ++j) {
    if (rig.joints[j].parent < 0) root = j;
  }
  std::vector<Kind> kind(n, kNone);
  if (root >= 0) kind[root] = kJoint;
  for (int j = 0; j < n; ++j) {  // parents come before children
    const int p = rig.joints[j].parent;
    if (j == root || p < 0 || kind[p] != kJoint) continue;
    kind[j] = rig.joints[j].end_site && children[j].empty() ? kSite : kJoint;
  }
  const RigWorld rest = RigWorldTransforms(rig, RestFrame(rig));

  // names, as the version spells them, and unique DEF names
  std::set<std::string> used = {"hanim_humanoid", "imhap_clock", "imhap_body_appearance"};
  auto unique_def = [&](const std::string& name) {
    std::string def = "hanim_" + IdFrom(name);
    for (int k = 2; used.count(def); ++k) def = "hanim_" + IdFrom(name) + "_" + std::to_string(k);
    used.insert(def);
    return def;
  };
  std::vector<std::string> name(n), def(n), segment(n), segment_def(n);
  for (int j = 0; j < n; ++j) {
    if (kind[j] == kNone) continue;
    const int h = rig.joints[j].hanim;
    const bool hanim = kind[j] == kJoint && h >= 0 && h < kJointCount;
    name[j] = hanim ? std::string(v20 ? kJointNames[h] : kJointNames11[h]) : rig.joints[j].name;
    def[j] = unique_def(name[j]);
    if (kind[j] != kJoint) continue;
    // LOA 1 segment names are the same in H-Anim 1.1 and 2.0
    segment[j] = hanim ? std::string(kSegmentNames[h]) : rig.joints[j].name + "_segment";
    if (!hanim) {
      for (const SegmentShape& shape : ex.shapes) {
        if (shape.joint == j && !shape.segment.empty()) {
          segment[j] = shape.segment;
          break;
        }
      }
    }
    segment_def[j] = unique_def(segment[j]);
  }

  pugi::xml_document doc;
  pugi::xml_node declaration = doc.append_child(pugi::node_declaration);
  declaration.append_attribute("version") = "1.0";
  declaration.append_attribute("encoding") = "UTF-8";
  const std::string x3d_version = v20 ? "4.0" : "3.3";
  doc.append_child(pugi::node_doctype)
      .set_value(("X3D PUBLIC \"ISO//Web3D//DTD X3D " + x3d_version + "//EN\" \"https://www.web3d.org/specifications/x3d-" +
                  x3d_version + ".dtd\"")
                     .c_str());
  pugi::xml_node x3d = doc.append_child("X3D");
  Attr(x3d, "profile", "Immersive");
  Attr(x3d, "version", x3d_version);
  Attr(x3d, "xmlns:xsd", "http://www.w3.org/2001/XMLSchema-instance");
  Attr(x3d, "xsd:noNamespaceSchemaLocation", "https://www.web3d.org/specifications/x3d-" + x3d_version + ".xsd");
  pugi::xml_node head = x3d.append_child("head");
  pugi::xml_node component = head.append_child("component");
  Attr(component, "name", v20 ? "HAnim" : "H-Anim");
  Attr(component, "level", "1");
  pugi::xml_node generator = head.append_child("meta");
  Attr(generator, "name", "generator");
  Attr(generator, "content", ex.generator);
  std::string motions;
  for (const ExportMotion& m : ex.motions) motions += (motions.empty() ? "" : ", ") + m.motion;
  pugi::xml_node description = head.append_child("meta");
  Attr(description, "name", "description");
  Attr(description, "content", "H-Anim humanoid" + (motions.empty() ? std::string() : ": " + motions));
  pugi::xml_node scene = x3d.append_child("Scene");

  // a side view of the whole path (the humanoid faces +Z; the camera looks along -X)
  if (root >= 0) {
    Vec3 low = rest.positions[root], high = low;
    for (const RigFrame& frame : ex.frames) {
      const Vec3 p = RigWorldTransforms(rig, frame).positions[root];
      low = low.cwiseMin(p);
      high = high.cwiseMax(p);
    }
    const double height = ex.stature > 0 ? ex.stature : 2.0 * rest.positions[root].y();
    const Vec3 centre(0.5 * (low.x() + high.x()), 0.55 * height, 0.5 * (low.z() + high.z()));
    const double distance = std::max(3.0, 1.2 * (high - low).norm() + 2.0);
    pugi::xml_node viewpoint = scene.append_child("Viewpoint");
    Attr(viewpoint, "description", "side");
    Attr(viewpoint, "position", VecText(centre + Vec3(distance, 0, 0)));
    Attr(viewpoint, "orientation", "0 1 0 1.57079633");
    Attr(viewpoint, "centerOfRotation", VecText(centre));
  }

  pugi::xml_node humanoid = scene.append_child("HAnimHumanoid");
  Attr(humanoid, "DEF", "hanim_humanoid");
  Attr(humanoid, "name", rig.name.empty() ? std::string("humanoid") : rig.name);
  Attr(humanoid, "version", v20 ? "2.0" : "1.1");
  if (v20) {
    Attr(humanoid, "loa", "1");
    Attr(humanoid, "skeletalConfiguration", "BASIC");
  }
  std::string info = Quoted("authorName=" + ex.generator);
  if (ex.stature > 0) info += " " + Quoted("height=" + NumberText(ex.stature));
  Attr(humanoid, "info", info);

  // imhap's own tracks
  pugi::xml_node metadata = humanoid.append_child("MetadataSet");
  Attr(metadata, "name", std::string(kMetadataName));
  Attr(metadata, "containerField", "metadata");
  auto meta = [&](const char* type, const std::string& key, const std::string& value) {
    pugi::xml_node node = metadata.append_child(type);
    Attr(node, "containerField", "value");
    Attr(node, "name", key);
    Attr(node, "value", value);
  };
  meta("MetadataFloat", "fps", NumberText(ex.fps));
  meta("MetadataString", "root_motion", Quoted(RootMotionName(ex.root_motion)));
  if (ex.stature > 0) meta("MetadataFloat", "stature", NumberText(ex.stature));
  if (!ex.motions.empty()) {
    std::string value;
    for (const ExportMotion& m : ex.motions) {
      value += (value.empty() ? "" : " ") + Quoted(m.motion) + " " + Quoted(std::to_string(m.first_frame)) + " " +
               Quoted(std::to_string(m.last_frame));
    }
    meta("MetadataString", "motions", value);
  }
  if (!ex.keyframes.empty()) {
    std::string value;
    for (const ExportKeyframe& k : ex.keyframes) {
      value += (value.empty() ? "" : " ") + Quoted(std::to_string(k.frame)) + " " + Quoted(k.name) + " " + Quoted(k.motion);
    }
    meta("MetadataString", "keyframes", value);
  }
  for (const FlagTrack& track : ex.contacts) {
    std::string value;
    for (std::size_t i = 0; i < track.values.size(); ++i) {
      if (i) value += ' ';
      value += track.values[i] ? '1' : '0';
    }
    meta("MetadataInteger", "contact:" + track.name, value);
  }

  // the skeleton: joints nested, each with its segment (and the capsules) first, sites in the
  // segments; positions in the humanoid's rest frame
  std::vector<pugi::xml_node> joint_node(n), segment_node(n);
  bool appearance_defined = false;
  for (int j = 0; j < n; ++j) {
    if (kind[j] != kJoint) continue;
    pugi::xml_node joint = (j == root ? humanoid : joint_node[rig.joints[j].parent]).append_child("HAnimJoint");
    Attr(joint, "DEF", def[j]);
    Attr(joint, "name", name[j]);
    Attr(joint, "center", VecText(rest.positions[j]));
    if (j == root) Attr(joint, "containerField", "skeleton");
    pugi::xml_node seg = joint.append_child("HAnimSegment");
    Attr(seg, "DEF", segment_def[j]);
    Attr(seg, "name", segment[j]);
    for (const SegmentShape& shape : ex.shapes) {
      if (shape.joint != j || !(shape.radius > 0)) continue;
      AppendCapsule(seg, rest.positions[j] + rest.orientations[j] * shape.a,
                    rest.positions[j] + rest.orientations[j] * shape.b, shape.radius, &appearance_defined);
    }
    joint_node[j] = joint;
    segment_node[j] = seg;
  }
  for (int j = 0; j < n; ++j) {
    if (kind[j] != kSite) continue;
    pugi::xml_node site = segment_node[rig.joints[j].parent].append_child("HAnimSite");
    Attr(site, "DEF", def[j]);
    Attr(site, "name", name[j]);
    Attr(site, "translation", VecText(rest.positions[j]));
  }
  // the humanoid's lists of its joints, segments and sites
  for (const auto& [field, wanted] : {std::pair{"joints", kJoint}, std::pair{"segments", kJoint}, std::pair{"sites", kSite}}) {
    for (int j = 0; j < n; ++j) {
      if (kind[j] != wanted) continue;
      const bool segments = std::strcmp(field, "segments") == 0;
      pugi::xml_node use = humanoid.append_child(segments ? "HAnimSegment" : wanted == kJoint ? "HAnimJoint" : "HAnimSite");
      Attr(use, "USE", segments ? segment_def[j] : def[j]);
      Attr(use, "containerField", field);
    }
  }

  // the animation: H-Anim rotations and translations of every joint at every frame
  if (frames > 0 && root >= 0) {
    std::vector<std::vector<Quat>> rotation(n);
    std::vector<std::vector<Vec3>> translation(n);
    for (int f = 0; f < frames; ++f) {
      const RigFrame& frame = ex.frames[f];
      const RigWorld world = RigWorldTransforms(rig, frame);
      for (int j = 0; j < n; ++j) {
        if (kind[j] != kJoint) continue;
        if (j == root) {
          rotation[j].push_back(world.orientations[j] * rest.orientations[j].conjugate());
          translation[j].push_back(world.positions[j] - rest.positions[j]);
        } else {
          const int p = rig.joints[j].parent;
          rotation[j].push_back(rest.orientations[p] * frame.rotations[j] * rest.orientations[j].conjugate());
          translation[j].push_back(rest.positions[p] + rest.orientations[p] * frame.translations[j] - rest.positions[j]);
        }
      }
    }
    pugi::xml_node clock = scene.append_child("TimeSensor");
    Attr(clock, "DEF", "imhap_clock");
    Attr(clock, "cycleInterval", NumberText(frames > 1 ? ex.duration() : 1.0 / ex.fps));
    Attr(clock, "loop", "true");
    std::string keys;
    for (int f = 0; f < frames; ++f) {
      if (f) keys += ' ';
      AppendNumber(&keys, frames > 1 ? double(f) / (frames - 1) : 0.0);
    }
    std::vector<std::pair<std::string, std::string>> routes;  // (interpolator, field of the joint)
    std::vector<std::string> route_joint;
    for (int j = 0; j < n; ++j) {
      if (kind[j] != kJoint) continue;
      const std::string base = "imhap_" + def[j].substr(6);  // the DEF without "hanim_"
      pugi::xml_node orientation = scene.append_child("OrientationInterpolator");
      Attr(orientation, "DEF", base + "_rotation");
      Attr(orientation, "key", keys);
      std::string values;
      values.reserve(std::size_t(frames) * 48);
      Quat previous = Quat::Identity();
      Vec3 axis = Vec3::UnitZ();
      for (int f = 0; f < frames; ++f) {
        const AxisAngle r = ContinuousAxisAngle(rotation[j][f], &previous, axis);
        axis = r.axis;
        if (f) values += ", ";
        AppendRotation(&values, r);
      }
      Attr(orientation, "keyValue", values);
      routes.emplace_back(base + "_rotation", "set_rotation");
      route_joint.push_back(def[j]);
      const bool moves = j == root || std::any_of(translation[j].begin(), translation[j].end(),
                                                  [](const Vec3& t) { return t.norm() > 1e-9; });
      if (!moves) continue;
      pugi::xml_node position = scene.append_child("PositionInterpolator");
      Attr(position, "DEF", base + "_translation");
      Attr(position, "key", keys);
      values.clear();
      for (int f = 0; f < frames; ++f) {
        if (f) values += ", ";
        AppendVec(&values, translation[j][f]);
      }
      Attr(position, "keyValue", values);
      routes.emplace_back(base + "_translation", "set_translation");
      route_joint.push_back(def[j]);
    }
    for (std::size_t r = 0; r < routes.size(); ++r) {
      pugi::xml_node tick = scene.append_child("ROUTE");
      Attr(tick, "fromNode", "imhap_clock");
      Attr(tick, "fromField", "fraction_changed");
      Attr(tick, "toNode", routes[r].first);
      Attr(tick, "toField", "set_fraction");
      pugi::xml_node drive = scene.append_child("ROUTE");
      Attr(drive, "fromNode", routes[r].first);
      Attr(drive, "fromField", "value_changed");
      Attr(drive, "toNode", route_joint[r]);
      Attr(drive, "toField", routes[r].second);
    }
  }

  std::string out;
  StringWriter writer(&out);
  // single quotes around attributes, as X3D files have them: MFString values keep their '"'
  doc.save(writer, "  ", pugi::format_indent | pugi::format_attribute_single_quote, pugi::encoding_utf8);
  return out;
}

// --- reading ----------------------------------------------------------------------------------
namespace {

// visits every element under `root` in document order, without recursion (files nest deeply)
template <class Visit>
void ForEachElement(pugi::xml_node root, Visit visit) {
  pugi::xml_node node = root.first_child();
  while (node) {
    if (node.type() == pugi::node_element && !visit(node)) return;
    if (node.first_child()) {
      node = node.first_child();
      continue;
    }
    while (node && node != root && !node.next_sibling()) node = node.parent();
    if (!node || node == root) return;
    node = node.next_sibling();
  }
}

bool IsSeparator(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == ','; }

// a joint (or the humanoid) as the file has it
struct FileJoint {
  pugi::xml_node node;
  std::string name;
  int parent = -1;  // index into the joints read
  bool site = false;
  Vec3 center = Vec3::Zero();
  Vec3 translation = Vec3::Zero();
  Quat rotation = Quat::Identity();
};

// an interpolator's keys and values, read once however many ROUTEs share it
struct Samples {
  std::vector<double> keys;
  std::vector<Quat> rotations;
  std::vector<Vec3> translations;
};

// one interpolator routed to a joint's (or the humanoid's) rotation or translation
struct Track {
  pugi::xml_node interpolator;
  int joint = -1;  // -1: the humanoid
  bool rotation = false;
  pugi::xml_node clock;
  const Samples* samples = nullptr;  // in Reader::samples_, shared by the tracks of one interpolator
};

class Reader {
 public:
  Reader(std::string_view text, const std::string& source) : text_(text), source_(source) {}

  Expected<Export> Read();

 private:
  // "source:line:column" of a byte offset
  std::string Where(std::ptrdiff_t offset) const {
    const std::size_t end = std::min<std::size_t>(offset < 0 ? 0 : std::size_t(offset), text_.size());
    int line = 1;
    std::size_t line_start = 0;
    for (std::size_t i = 0; i < end; ++i) {
      if (text_[i] == '\n') {
        ++line;
        line_start = i + 1;
      }
    }
    return source_ + ":" + std::to_string(line) + ":" + std::to_string(end - line_start + 1);
  }

  // the offset of an element's '<'
  std::ptrdiff_t NodeOffset(pugi::xml_node node) const {
    const std::ptrdiff_t offset = node.offset_debug();
    return offset > 0 ? offset - 1 : 0;
  }

  // the offset of an attribute's name in an element's start tag (pugixml keeps only the
  // element's): a scan of the tag, which pugixml has already found well formed
  std::ptrdiff_t AttributeOffset(pugi::xml_node node, std::string_view attribute) const {
    const std::ptrdiff_t start = node.offset_debug();
    if (start < 0 || std::size_t(start) >= text_.size()) return NodeOffset(node);
    std::size_t i = std::size_t(start);
    auto space = [&](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
    while (i < text_.size() && !space(text_[i]) && text_[i] != '>' && text_[i] != '/') ++i;  // the element name
    while (i < text_.size()) {
      while (i < text_.size() && space(text_[i])) ++i;
      if (i >= text_.size() || text_[i] == '>' || text_[i] == '/') break;
      const std::size_t name_start = i;
      while (i < text_.size() && !space(text_[i]) && text_[i] != '=') ++i;
      const std::string_view name = text_.substr(name_start, i - name_start);
      while (i < text_.size() && text_[i] != '"' && text_[i] != '\'') ++i;
      if (i >= text_.size()) break;
      const char quote = text_[i++];
      while (i < text_.size() && text_[i] != quote) ++i;
      ++i;
      if (name == attribute) return std::ptrdiff_t(name_start);
    }
    return NodeOffset(node);
  }

  // "OrientationInterpolator 'l_knee_rotation'"
  static std::string Describe(pugi::xml_node node) {
    std::string out = node.name();
    if (const char* def = node.attribute("DEF").value(); *def) {
      out += " '" + std::string(def) + "'";
    } else if (const char* name = node.attribute("name").value(); *name) {
      out += " '" + std::string(name) + "'";
    }
    return out;
  }

  bool Fail(pugi::xml_node node, const std::string& what) {
    if (!error_) error_ = MakeError(ErrorCode::kParse, Where(NodeOffset(node)) + ": " + Describe(node) + ": " + what);
    return false;
  }
  bool FailField(pugi::xml_node node, const char* field, const std::string& what) {
    if (!error_) {
      error_ = MakeError(ErrorCode::kParse,
                         Where(AttributeOffset(node, field)) + ": " + Describe(node) + " " + field + ": " + what);
    }
    return false;
  }

  // a field's numbers (separated by spaces or commas); false with the error set on a bad one
  bool Numbers(pugi::xml_node node, const char* field, std::vector<double>* out) {
    out->clear();
    const std::string_view text = node.attribute(field).value();
    std::size_t i = 0;
    while (i < text.size()) {
      while (i < text.size() && IsSeparator(text[i])) ++i;
      if (i >= text.size()) break;
      std::size_t end = i;
      while (end < text.size() && !IsSeparator(text[end])) ++end;
      std::string_view token = text.substr(i, end - i);
      if (token.size() > 1 && token[0] == '+') token.remove_prefix(1);
      double v = 0.0;
      const auto result = std::from_chars(token.data(), token.data() + token.size(), v);
      if (result.ec != std::errc() || result.ptr != token.data() + token.size() || !std::isfinite(v)) {
        const std::string shown(text.substr(i, std::min<std::size_t>(end - i, 40)));
        return FailField(node, field, "'" + shown + "' is not a number (value " + std::to_string(out->size() + 1) + ")");
      }
      out->push_back(v);
      i = end;
    }
    return true;
  }

  // an SFVec3f, `fallback` when the field is absent
  bool Vector(pugi::xml_node node, const char* field, const Vec3& fallback, Vec3* out) {
    *out = fallback;
    if (!node.attribute(field)) return true;
    std::vector<double> v;
    if (!Numbers(node, field, &v)) return false;
    if (v.size() != 3) return FailField(node, field, "expected 3 numbers, found " + std::to_string(v.size()));
    *out = Vec3(v[0], v[1], v[2]);
    return true;
  }

  // axis x, y, z and angle as a quaternion; a zero axis is only allowed with a zero angle
  bool RotationOf(pugi::xml_node node, const char* field, const double* v, Quat* out) {
    const Vec3 axis(v[0], v[1], v[2]);
    if (!std::isfinite(axis.norm())) return FailField(node, field, "a rotation axis too long to normalise");
    if (axis.norm() < 1e-12) {
      if (std::abs(v[3]) > 1e-12) return FailField(node, field, "a rotation about a zero axis");
      *out = Quat::Identity();
      return true;
    }
    *out = Quat(Eigen::AngleAxisd(v[3], axis.normalized()));
    return true;
  }

  bool Rotation(pugi::xml_node node, const char* field, Quat* out) {
    *out = Quat::Identity();
    if (!node.attribute(field)) return true;
    std::vector<double> v;
    if (!Numbers(node, field, &v)) return false;
    if (v.size() != 4) return FailField(node, field, "expected 4 numbers (axis and angle), found " + std::to_string(v.size()));
    return RotationOf(node, field, v.data(), out);
  }

  // a Transform-like node's static transform; scale must be 1
  bool StaticTransform(pugi::xml_node node, Rigid* out) {
    Vec3 translation, center, scale;
    Quat rotation;
    if (!Vector(node, "translation", Vec3::Zero(), &translation) || !Vector(node, "center", Vec3::Zero(), &center) ||
        !Rotation(node, "rotation", &rotation) || !Vector(node, "scale", Vec3::Ones(), &scale)) {
      return false;
    }
    if ((scale - Vec3::Ones()).norm() > 1e-9) return FailField(node, "scale", "scaling is not supported (a rig is rigid)");
    *out = CenteredTransform(translation, center, rotation);
    return true;
  }

  // the node a USE names (or the node itself); fails on an unknown name or another node type
  bool Resolve(pugi::xml_node node, pugi::xml_node* out) {
    *out = node;
    const pugi::xml_attribute use = node.attribute("USE");
    if (!use) return true;
    const auto it = defs_.find(use.value());
    if (it == defs_.end()) return FailField(node, "USE", "'" + std::string(use.value()) + "' is not a DEF name before it");
    if (std::strcmp(it->second.name(), node.name()) != 0) {
      return FailField(node, "USE", "'" + std::string(use.value()) + "' is a " + it->second.name());
    }
    *out = it->second;
    return true;
  }

  bool ReadSkeleton(pugi::xml_node humanoid);
  bool ReadTracks(pugi::xml_node humanoid_node);
  bool ReadMetadata(pugi::xml_node humanoid, Export* ex);
  bool MfString(pugi::xml_node node, const char* field, std::vector<std::string>* out);

  std::string_view text_;
  const std::string& source_;
  pugi::xml_document doc_;
  std::unordered_map<std::string, pugi::xml_node> defs_;
  std::optional<Error> error_;
  std::vector<FileJoint> joints_;
  std::vector<Track> tracks_;
  std::unordered_map<std::string, int> joint_by_def_;
  std::unordered_map<const void*, Samples> samples_;  // by interpolator node
  std::optional<double> metadata_fps_;
};

bool Reader::ReadSkeleton(pugi::xml_node humanoid) {
  std::unordered_set<const void*> seen;
  std::unordered_set<std::string> names;
  // (file node, parent index), depth first in document order
  std::vector<std::pair<pugi::xml_node, int>> stack;
  std::vector<pugi::xml_node> roots;
  for (pugi::xml_node child : humanoid.children("HAnimJoint")) {
    if (std::string_view(child.attribute("containerField").value()) != "joints") roots.push_back(child);
  }
  for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.emplace_back(*it, -1);
  while (!stack.empty()) {
    auto [node, parent] = stack.back();
    stack.pop_back();
    pugi::xml_node resolved;
    if (!Resolve(node, &resolved)) return false;
    if (!seen.insert(resolved.internal_object()).second) {
      return Fail(node, "the same node is in the skeleton twice (a USE of a joint or site inside it)");
    }
    const bool site = std::string_view(resolved.name()) == "HAnimSite";
    FileJoint joint;
    joint.node = resolved;
    joint.parent = parent;
    joint.site = site;
    joint.name = resolved.attribute("name").value();
    if (joint.name.empty()) joint.name = resolved.attribute("DEF").value();
    if (joint.name.empty()) return FailField(resolved, "name", std::string(resolved.name()) + " without a name (or DEF)");
    if (!names.insert(joint.name).second) return FailField(resolved, "name", "a second joint or site named '" + joint.name + "'");
    Vec3 scale;
    if (!Vector(resolved, "center", Vec3::Zero(), &joint.center) ||
        !Vector(resolved, "translation", Vec3::Zero(), &joint.translation) ||
        !Rotation(resolved, "rotation", &joint.rotation) || !Vector(resolved, "scale", Vec3::Ones(), &scale)) {
      return false;
    }
    if ((scale - Vec3::Ones()).norm() > 1e-9) {
      return FailField(resolved, "scale", "scaling is not supported (a rig is rigid)");
    }
    const int index = int(joints_.size());
    if (const char* def = resolved.attribute("DEF").value(); *def) joint_by_def_[def] = index;
    joints_.push_back(std::move(joint));
    if (site) continue;
    // children: joints, and the sites of the segments (and sites directly under the joint)
    std::vector<pugi::xml_node> next;
    for (pugi::xml_node child : resolved.children()) {
      const std::string_view type = child.name();
      if (type == "HAnimJoint" || type == "HAnimSite") {
        next.push_back(child);
      } else if (type == "HAnimSegment") {
        pugi::xml_node segment;
        if (!Resolve(child, &segment)) return false;
        for (pugi::xml_node s : segment.children("HAnimSite")) next.push_back(s);
      }
    }
    for (auto it = next.rbegin(); it != next.rend(); ++it) stack.emplace_back(*it, index);
  }
  if (joints_.empty()) return Fail(humanoid, "no HAnimJoint in its skeleton");
  return true;
}

bool Reader::ReadTracks(pugi::xml_node humanoid_node) {
  const std::string humanoid_def = humanoid_node.attribute("DEF").value();
  // every ROUTE, checked; the ones that drive a joint's (or the humanoid's) rotation or
  // translation from an interpolator are tracks
  std::vector<pugi::xml_node> routes;
  ForEachElement(doc_, [&](pugi::xml_node node) {
    if (std::string_view(node.name()) == "ROUTE") {
      if (routes.size() >= kMaxX3dRoutes) {
        return FailField(node, "fromNode", "more than " + std::to_string(kMaxX3dRoutes) + " ROUTEs (imhap's limit)");
      }
      routes.push_back(node);
    }
    return true;
  });
  if (error_) return false;
  std::map<std::string, pugi::xml_node> clock_of;  // interpolator DEF -> TimeSensor
  std::set<std::pair<int, bool>> driven_fields;    // (joint, rotation) with a track
  for (pugi::xml_node route : routes) {
    for (const char* field : {"fromNode", "fromField", "toNode", "toField"}) {
      if (!*route.attribute(field).value()) return FailField(route, field, "missing");
    }
    for (const char* field : {"fromNode", "toNode"}) {
      if (!defs_.count(route.attribute(field).value())) {
        return FailField(route, field, "'" + std::string(route.attribute(field).value()) + "' is not a DEF name in the file");
      }
    }
    const pugi::xml_node from = defs_.at(route.attribute("fromNode").value());
    const std::string_view from_type = from.name(), from_field = route.attribute("fromField").value();
    const std::string to_node = route.attribute("toNode").value();
    const std::string_view to_field = route.attribute("toField").value();
    if (to_field == "set_fraction" && from_type == "TimeSensor" && from_field == "fraction_changed") {
      clock_of[to_node] = from;
      continue;
    }
    const bool to_joint = joint_by_def_.count(to_node) > 0, to_humanoid = !humanoid_def.empty() && to_node == humanoid_def;
    if (!to_joint && !to_humanoid) continue;
    if (to_joint && joints_[joint_by_def_.at(to_node)].site) continue;
    const bool rotation = to_field == "set_rotation" || to_field == "rotation";
    const bool translation = to_field == "set_translation" || to_field == "translation";
    if (!rotation && !translation) continue;
    const bool orientation_source = from_type == "OrientationInterpolator", position_source = from_type == "PositionInterpolator";
    if (!orientation_source && !position_source) continue;  // a Script or another node imhap cannot run
    if (from_field != "value_changed") {
      return FailField(route, "fromField", "'" + std::string(from_field) + "' of " + std::string(from_type) + " (expected value_changed)");
    }
    if (rotation != orientation_source) {
      return FailField(route, "toField", "'" + std::string(to_field) + "' is routed from a " + std::string(from_type));
    }
    const int joint = to_joint ? joint_by_def_.at(to_node) : -1;
    if (!driven_fields.emplace(joint, rotation).second) {
      return FailField(route, "toNode", "'" + to_node + "' " + std::string(to_field) + " is driven by two interpolators");
    }
    Track track;
    track.interpolator = from;
    track.joint = joint;
    track.rotation = rotation;
    tracks_.push_back(track);
  }
  // the clock: the TimeSensor driving the most tracks (the first in the file on a tie); tracks
  // no TimeSensor drives, or another one does, do not move
  std::map<const void*, int> driven;
  pugi::xml_node clock;
  for (Track& t : tracks_) {
    const auto it = clock_of.find(t.interpolator.attribute("DEF").value());
    if (it == clock_of.end()) continue;
    t.clock = it->second;
    const int count = ++driven[t.clock.internal_object()];
    if (!clock || count > driven[clock.internal_object()] ||
        (count == driven[clock.internal_object()] && t.clock.offset_debug() < clock.offset_debug())) {
      clock = t.clock;
    }
  }
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(), [&](const Track& t) { return !clock || t.clock != clock; }),
                tracks_.end());
  // the interpolators' keys and values, each interpolator read once (one interpolator routed to
  // many joints is one copy and one parse), all of them together at most kMaxX3dKeys keys
  std::size_t total_keys = 0;
  for (Track& t : tracks_) {
    const pugi::xml_node node = t.interpolator;
    const auto [it, added] = samples_.try_emplace(node.internal_object());
    t.samples = &it->second;
    if (!added) continue;
    Samples& s = it->second;
    if (!Numbers(node, "key", &s.keys)) return false;
    if (s.keys.empty()) return FailField(node, "key", "no keys");
    total_keys += s.keys.size();
    if (total_keys > kMaxX3dKeys) {
      return FailField(node, "key", "the interpolators have more than " + std::to_string(kMaxX3dKeys) +
                                        " keys together (imhap's limit)");
    }
    for (std::size_t i = 1; i < s.keys.size(); ++i) {
      if (s.keys[i] < s.keys[i - 1]) {
        return FailField(node, "key", "key " + std::to_string(i + 1) + " (" + NumberText(s.keys[i]) + ") is before key " +
                                          std::to_string(i) + " (" + NumberText(s.keys[i - 1]) + ")");
      }
    }
    std::vector<double> values;
    if (!Numbers(node, "keyValue", &values)) return false;
    const std::size_t width = t.rotation ? 4 : 3;
    if (values.size() != width * s.keys.size()) {
      return FailField(node, "keyValue", std::to_string(values.size()) + " numbers for " + std::to_string(s.keys.size()) +
                                             " keys (expected " + std::to_string(width * s.keys.size()) + ": " +
                                             (t.rotation ? "4 per rotation)" : "3 per position)"));
    }
    for (std::size_t k = 0; k < s.keys.size(); ++k) {
      if (t.rotation) {
        Quat q;
        if (!RotationOf(node, "keyValue", &values[4 * k], &q)) return false;
        s.rotations.push_back(q);
      } else {
        s.translations.emplace_back(values[3 * k], values[3 * k + 1], values[3 * k + 2]);
      }
    }
  }
  return true;
}

// MFString: "a" "b c" (quoted, with \" and \\ escapes), or one unquoted string
bool Reader::MfString(pugi::xml_node node, const char* field, std::vector<std::string>* out) {
  out->clear();
  const std::string_view text = node.attribute(field).value();
  std::size_t i = 0;
  while (i < text.size() && IsSeparator(text[i])) ++i;
  if (i < text.size() && text[i] != '"') {
    out->emplace_back(text.substr(i));
    return true;
  }
  while (i < text.size()) {
    while (i < text.size() && IsSeparator(text[i])) ++i;
    if (i >= text.size()) break;
    if (text[i] != '"') return FailField(node, field, "expected a quoted string");
    std::string value;
    for (++i; i < text.size() && text[i] != '"'; ++i) {
      if (text[i] == '\\' && i + 1 < text.size()) ++i;
      value += text[i];
    }
    if (i >= text.size()) return FailField(node, field, "a string without its closing quote");
    ++i;
    out->push_back(std::move(value));
  }
  return true;
}

bool Reader::ReadMetadata(pugi::xml_node humanoid, Export* ex) {
  for (pugi::xml_node set : humanoid.children("MetadataSet")) {
    if (std::string_view(set.attribute("name").value()) != kMetadataName) continue;
    for (pugi::xml_node item : set.children()) {
      const std::string_view type = item.name(), key = item.attribute("name").value();
      std::vector<double> numbers;
      std::vector<std::string> strings;
      if (type == "MetadataFloat" || type == "MetadataDouble" || type == "MetadataInteger") {
        if (!Numbers(item, "value", &numbers)) return false;
      } else if (type == "MetadataString") {
        if (!MfString(item, "value", &strings)) return false;
      } else {
        continue;
      }
      if (key == "fps") {
        if (numbers.size() != 1 || !(numbers[0] >= 1.0 && numbers[0] <= 1000.0)) {
          return FailField(item, "value", "fps must be one number in [1, 1000]");
        }
        metadata_fps_ = numbers[0];
      } else if (key == "stature") {
        if (numbers.size() != 1 || !(numbers[0] > 0)) return FailField(item, "value", "stature must be one positive number");
        ex->stature = numbers[0];
      } else if (key == "root_motion") {
        auto root = strings.size() == 1 ? ParseRootMotion(strings[0]) : Expected<RootMotion>(Error{});
        if (!root) return FailField(item, "value", "expected one of \"hips\", \"ground\", \"in-place\"");
        // a ground root bone is folded into humanoid_root in X3D
        ex->root_motion = *root == RootMotion::kGroundRoot ? RootMotion::kHips : *root;
      } else if (key == "motions" || key == "keyframes") {
        if (strings.size() % 3 != 0) return FailField(item, "value", "expected strings in threes");
        for (std::size_t k = 0; k < strings.size(); k += 3) {
          // motions: name, first, last; keyframes: frame, name, motion
          const bool motions = key == "motions";
          std::vector<int> ints;
          for (const std::string* s : motions ? std::vector<const std::string*>{&strings[k + 1], &strings[k + 2]}
                                              : std::vector<const std::string*>{&strings[k]}) {
            int v = 0;
            const auto r = std::from_chars(s->data(), s->data() + s->size(), v);
            if (r.ec != std::errc() || r.ptr != s->data() + s->size() || v < 0) {
              return FailField(item, "value", "'" + s->substr(0, 40) + "' is not a frame number");
            }
            ints.push_back(v);
          }
          if (motions) {
            ex->motions.push_back({strings[k], ints[0], ints[1]});
          } else {
            ex->keyframes.push_back({ints[0], strings[k + 1], strings[k + 2]});
          }
        }
      } else if (key.substr(0, 8) == "contact:") {
        FlagTrack track;
        track.name = std::string(key.substr(8));
        for (double v : numbers) {
          if (v != 0 && v != 1) return FailField(item, "value", "contacts are 0 or 1");
          track.values.push_back(v != 0);
        }
        ex->contacts.push_back(std::move(track));
      }
    }
  }
  return true;
}

// a track's value at `fraction`: clamped at the ends, linear (spherical for rotations) between keys
Quat SampleRotation(const Samples& t, double fraction) {
  const auto upper = std::upper_bound(t.keys.begin(), t.keys.end(), fraction);
  if (upper == t.keys.begin()) return t.rotations.front();
  if (upper == t.keys.end()) return t.rotations.back();
  const std::size_t k = std::size_t(upper - t.keys.begin());
  const double span = t.keys[k] - t.keys[k - 1];
  const double s = span > 0 ? (fraction - t.keys[k - 1]) / span : 1.0;
  return t.rotations[k - 1].slerp(s, t.rotations[k]).normalized();
}

Vec3 SampleTranslation(const Samples& t, double fraction) {
  const auto upper = std::upper_bound(t.keys.begin(), t.keys.end(), fraction);
  if (upper == t.keys.begin()) return t.translations.front();
  if (upper == t.keys.end()) return t.translations.back();
  const std::size_t k = std::size_t(upper - t.keys.begin());
  const double span = t.keys[k] - t.keys[k - 1];
  const double s = span > 0 ? (fraction - t.keys[k - 1]) / span : 1.0;
  return (1 - s) * t.translations[k - 1] + s * t.translations[k];
}

Expected<Export> Reader::Read() {
  if (Status limits = CheckXmlLimits(text_, source_); !limits) return limits.error();  // before pugixml's DOM
  const pugi::xml_parse_result parsed = doc_.load_buffer(text_.data(), text_.size(), pugi::parse_default, pugi::encoding_utf8);
  if (!parsed) return MakeError(ErrorCode::kParse, Where(parsed.offset) + ": XML: " + parsed.description());
  // DEF names, each once
  ForEachElement(doc_, [&](pugi::xml_node node) {
    const pugi::xml_attribute def = node.attribute("DEF");
    if (!def) return true;
    const auto [it, added] = defs_.emplace(def.value(), node);
    if (!added) return FailField(node, "DEF", "'" + std::string(def.value()) + "' is already the DEF of the " +
                                                  it->second.name() + " at " + Where(NodeOffset(it->second)));
    return true;
  });
  if (error_) return *error_;

  pugi::xml_node humanoid;
  ForEachElement(doc_, [&](pugi::xml_node node) {
    if (std::string_view(node.name()) != "HAnimHumanoid") return true;
    humanoid = node;
    return false;
  });
  if (!humanoid) {
    const pugi::xml_node top = doc_.document_element();
    return MakeError(ErrorCode::kParse, Where(NodeOffset(top)) + ": no HAnimHumanoid in the file");
  }
  if (!Resolve(humanoid, &humanoid)) return *error_;

  // the humanoid's place: the Transforms around it, then its own transform
  Rigid world_from_humanoid;
  for (pugi::xml_node up = humanoid.parent(); up; up = up.parent()) {
    if (std::string_view(up.name()) != "Transform") continue;
    Rigid t;
    if (!StaticTransform(up, &t)) return *error_;
    world_from_humanoid = t * world_from_humanoid;
  }
  FileJoint humanoid_fields;
  Vec3 scale;
  if (!Vector(humanoid, "translation", Vec3::Zero(), &humanoid_fields.translation) ||
      !Vector(humanoid, "center", Vec3::Zero(), &humanoid_fields.center) ||
      !Rotation(humanoid, "rotation", &humanoid_fields.rotation) || !Vector(humanoid, "scale", Vec3::Ones(), &scale)) {
    return *error_;
  }
  if ((scale - Vec3::Ones()).norm() > 1e-9) {
    FailField(humanoid, "scale", "scaling is not supported (a rig is rigid)");
    return *error_;
  }

  if (!ReadSkeleton(humanoid) || !ReadTracks(humanoid)) return *error_;
  Export ex;
  ex.root_motion = RootMotion::kHips;
  ex.generator.clear();
  if (!ReadMetadata(humanoid, &ex)) return *error_;
  for (pugi::xml_node meta : doc_.document_element().child("head").children("meta")) {
    if (std::string_view(meta.attribute("name").value()) == "generator") {
      ex.generator = meta.attribute("content").value();
      break;
    }
  }
  ex.rig.name = humanoid.attribute("name").value();
  if (ex.rig.name.empty()) ex.rig.name = humanoid.attribute("DEF").value();

  // the rig: centers to rest translations (every joint frame parallel to the humanoid's)
  const Rigid humanoid_rest =
      world_from_humanoid * CenteredTransform(humanoid_fields.translation, humanoid_fields.center, humanoid_fields.rotation);
  const int n = int(joints_.size());
  for (const FileJoint& j : joints_) {
    RigJoint joint;
    joint.name = j.name;
    joint.parent = j.parent;
    joint.end_site = j.site;
    if (!j.site) {
      if (const auto h = FindJoint(j.name)) joint.hanim = Index(*h);
    }
    // a site's origin: its Transform applied to the origin
    const Vec3 at = j.site ? Vec3(j.translation + j.center - j.rotation * j.center) : j.center;
    if (j.parent < 0) {
      joint.rest_translation = humanoid_rest * at;
      joint.rest_rotation = humanoid_rest.rotation;
    } else {
      joint.rest_translation = at - joints_[j.parent].center;
    }
    ex.rig.joints.push_back(joint);
  }

  // the frames
  double cycle = 1.0;
  int frames = 1;
  if (!tracks_.empty()) {
    const pugi::xml_node clock = tracks_.front().clock;
    std::vector<double> c;
    if (clock.attribute("cycleInterval")) {
      if (!Numbers(clock, "cycleInterval", &c)) return *error_;
      if (c.size() != 1 || !(c[0] > 0)) {
        FailField(clock, "cycleInterval", "expected one positive number of seconds");
        return *error_;
      }
      cycle = c[0];
    }
    double fps = 30.0;
    if (metadata_fps_) {
      fps = *metadata_fps_;
    } else {
      // evenly spaced keys from 0 to 1 are frames
      const std::vector<double>& keys = tracks_.front().samples->keys;
      bool even = keys.size() >= 2;
      for (std::size_t k = 0; even && k < keys.size(); ++k) even = std::abs(keys[k] - double(k) / (keys.size() - 1)) < 1e-6;
      const double spaced = even ? (keys.size() - 1) / cycle : 0.0;
      if (spaced >= 1.0 && spaced <= 1000.0) fps = spaced;
    }
    ex.fps = fps;
    const double count = std::floor(cycle * fps + 0.5) + 1;
    // a bound on the work and the memory (frames x joints and tracks): 5e6 is 100 joints for
    // 50000 frames
    constexpr double kMaxSamples = 5e6;
    if (!(count * double(n + tracks_.size()) <= kMaxSamples)) {
      FailField(clock, "cycleInterval", NumberText(cycle) + " s at " + NumberText(fps) + " fps is " + NumberText(count) +
                                            " frames of " + std::to_string(n) + " joints, more than imhap reads");
      return *error_;
    }
    frames = int(count);
  } else if (metadata_fps_) {
    ex.fps = *metadata_fps_;
  } else {
    ex.fps = 30.0;
  }

  ex.frames.reserve(std::size_t(frames));
  std::vector<Vec3> translation(n);
  std::vector<Quat> rotation(n);
  for (int f = 0; f < frames; ++f) {
    const double fraction = std::clamp(frames > 1 ? (f / ex.fps) / cycle : 0.0, 0.0, 1.0);
    FileJoint humanoid_now = humanoid_fields;
    for (int j = 0; j < n; ++j) {
      translation[j] = joints_[j].translation;
      rotation[j] = joints_[j].rotation;
    }
    for (const Track& t : tracks_) {
      if (t.joint < 0) {
        if (t.rotation) {
          humanoid_now.rotation = SampleRotation(*t.samples, fraction);
        } else {
          humanoid_now.translation = SampleTranslation(*t.samples, fraction);
        }
      } else if (t.rotation) {
        rotation[t.joint] = SampleRotation(*t.samples, fraction);
      } else {
        translation[t.joint] = SampleTranslation(*t.samples, fraction);
      }
    }
    const Rigid placed =
        world_from_humanoid * CenteredTransform(humanoid_now.translation, humanoid_now.center, humanoid_now.rotation);
    RigFrame frame;
    frame.translations.resize(n);
    frame.rotations.resize(n);
    for (int j = 0; j < n; ++j) {
      const FileJoint& joint = joints_[j];
      if (joint.site) {
        frame.translations[j] = ex.rig.joints[j].rest_translation;
        frame.rotations[j] = Quat::Identity();
      } else if (joint.parent < 0) {
        // world_from_joint = placed * T(t) * T(c) * R
        frame.translations[j] = placed * Vec3(translation[j] + joint.center);
        frame.rotations[j] = (placed.rotation * rotation[j]).normalized();
      } else {
        frame.translations[j] = translation[j] + joint.center - joints_[joint.parent].center;
        frame.rotations[j] = rotation[j].normalized();
      }
    }
    ex.frames.push_back(std::move(frame));
  }
  return ex;
}

}  // namespace

Expected<Export> ParseX3d(std::string_view text, const std::string& source) { return Reader(text, source).Read(); }

}  // namespace imhap
