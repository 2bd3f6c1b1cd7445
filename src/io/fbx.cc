// Binary FBX 7.4 writer. The record layout (FBX 7.4, 32-bit offsets):
//   file    = header, top-level records, a null record, footer
//   header  = "Kaydara FBX Binary  \0" 0x1a 0x00, uint32 version
//   record  = uint32 end offset (from the file's start), uint32 property count, uint32 property
//             bytes, uint8 name length, name, properties, [child records, null record]
//   null    = 13 zero bytes, closing a record's child list (and the top level)
//   property= type code, value: 'C' bool byte, 'Y' int16, 'I' int32, 'L' int64, 'F' float32,
//             'D' float64, 'S' string and 'R' raw bytes (uint32 length, bytes), and arrays
//             'i' 'l' 'f' 'd' (uint32 count, uint32 encoding 0 = stored, uint32 bytes, values)
// All little endian.
#include "imhap/io/fbx.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <span>
#include <string_view>
#include <vector>

namespace imhap {
namespace {

constexpr std::uint32_t kVersion = 7400;
constexpr std::size_t kNullRecord = 13;

// The creation time, file id and footer code are fixed (the file's bytes never depend on when
// it was written); the FBX SDK checks that the three agree, and these do (they are the values
// other open writers use too).
constexpr std::string_view kCreationTime = "1970-01-01 10:00:00:000";
constexpr std::array<std::uint8_t, 16> kFileId = {0x28, 0xb3, 0x2a, 0xeb, 0xb6, 0x24, 0xcc, 0xc2,
                                                  0xbf, 0xc8, 0xb0, 0x2a, 0xa9, 0x2b, 0xfc, 0xf1};
constexpr std::array<std::uint8_t, 16> kFooterCode = {0xfa, 0xbc, 0xab, 0x09, 0xd0, 0xc8, 0xd4, 0x66,
                                                      0xb1, 0x76, 0xfb, 0x83, 0x1c, 0xf7, 0x26, 0x7e};
constexpr std::array<std::uint8_t, 16> kFooterMagic = {0xf8, 0x5a, 0x8c, 0x6a, 0xde, 0xf5, 0xd9, 0x7e,
                                                       0xec, 0xe9, 0x0c, 0xe3, 0x75, 0x8f, 0x29, 0x0b};

// "name\0\1Class": how binary FBX stores an object's name and class
std::string NameClass(std::string_view name, std::string_view cls) {
  std::string s(name);
  s += '\0';
  s += '\1';
  s += cls;
  return s;
}

// Writes records depth first: Begin, the properties, the children, End.
class RecordWriter {
 public:
  RecordWriter() {
    static constexpr char kMagic[] = "Kaydara FBX Binary  ";
    out_.append(kMagic, sizeof kMagic);  // with its terminating zero
    out_ += '\x1a';
    out_ += '\0';
    U32(kVersion);
  }

  void Begin(std::string_view name) {
    if (!open_.empty()) CloseProperties(&open_.back(), true);
    Open record;
    record.start = out_.size();
    out_.append(12, '\0');
    out_ += char(name.size());
    out_ += name;
    record.properties_start = out_.size();
    open_.push_back(record);
  }
  // `always_null`: close with a null record even without children (AnimationLayer needs one)
  void End(bool always_null = false) {
    Open& record = open_.back();
    CloseProperties(&record, false);
    if (record.children || record.count == 0 || always_null) out_.append(kNullRecord, '\0');
    PatchU32(record.start, std::uint32_t(out_.size()));
    PatchU32(record.start + 4, record.count);
    PatchU32(record.start + 8, record.properties_bytes);
    open_.pop_back();
  }

  void Bool(bool v) { Type('C'); out_ += char(v ? 1 : 0); }
  void I32(std::int32_t v) { Type('I'); U32(std::uint32_t(v)); }
  void I64(std::int64_t v) { Type('L'); U64(std::uint64_t(v)); }
  void F64(double v) { Type('D'); U64(std::bit_cast<std::uint64_t>(v)); }
  void Str(std::string_view s) {
    Type('S');
    U32(std::uint32_t(s.size()));
    out_ += s;
  }
  void Raw(std::span<const std::uint8_t> bytes) {
    Type('R');
    U32(std::uint32_t(bytes.size()));
    for (std::uint8_t b : bytes) out_ += char(b);
  }
  void I32Array(std::span<const std::int32_t> v) {
    ArrayHeader('i', v.size(), 4);
    for (std::int32_t x : v) U32(std::uint32_t(x));
  }
  void I64Array(std::span<const std::int64_t> v) {
    ArrayHeader('l', v.size(), 8);
    for (std::int64_t x : v) U64(std::uint64_t(x));
  }
  void F32Array(std::span<const float> v) {
    ArrayHeader('f', v.size(), 4);
    for (float x : v) U32(std::bit_cast<std::uint32_t>(x));
  }
  void F64Array(std::span<const double> v) {
    ArrayHeader('d', v.size(), 8);
    for (double x : v) U64(std::bit_cast<std::uint64_t>(x));
  }

  // the top level's null record and the footer
  std::string Finish() {
    out_.append(kNullRecord, '\0');
    for (std::uint8_t b : kFooterCode) out_ += char(b);
    out_.append(4, '\0');
    // zeros up to a multiple of 16 bytes (16 when already aligned)
    const std::size_t pad = 16 - out_.size() % 16;
    out_.append(pad, '\0');
    U32(kVersion);
    out_.append(120, '\0');
    for (std::uint8_t b : kFooterMagic) out_ += char(b);
    return std::move(out_);
  }

 private:
  struct Open {
    std::size_t start = 0;
    std::size_t properties_start = 0;
    std::uint32_t count = 0;
    std::uint32_t properties_bytes = 0;
    bool closed = false;
    bool children = false;
  };

  void CloseProperties(Open* record, bool child_follows) {
    if (!record->closed) {
      record->properties_bytes = std::uint32_t(out_.size() - record->properties_start);
      record->closed = true;
    }
    if (child_follows) record->children = true;
  }
  void Type(char code) {
    out_ += code;
    ++open_.back().count;
  }
  void ArrayHeader(char code, std::size_t count, std::size_t size) {
    Type(code);
    U32(std::uint32_t(count));
    U32(0);  // stored, not compressed
    U32(std::uint32_t(count * size));
  }
  void U32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out_ += char((v >> (8 * i)) & 0xff);
  }
  void U64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) out_ += char((v >> (8 * i)) & 0xff);
  }
  void PatchU32(std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out_[at + i] = char((v >> (8 * i)) & 0xff);
  }

  std::string out_;
  std::vector<Open> open_;
};

// A record with one property and no children.
void Leaf(RecordWriter& w, std::string_view name, std::int32_t v) {
  w.Begin(name);
  w.I32(v);
  w.End();
}
void Leaf(RecordWriter& w, std::string_view name, std::int64_t v) {
  w.Begin(name);
  w.I64(v);
  w.End();
}
void Leaf(RecordWriter& w, std::string_view name, double v) {
  w.Begin(name);
  w.F64(v);
  w.End();
}
void Leaf(RecordWriter& w, std::string_view name, std::string_view v) {
  w.Begin(name);
  w.Str(v);
  w.End();
}
void Leaf(RecordWriter& w, std::string_view name, bool v) {
  w.Begin(name);
  w.Bool(v);
  w.End();
}
void Empty(RecordWriter& w, std::string_view name) {
  w.Begin(name);
  w.End();
}

// Properties70 entries: P: name, type, label, flags, values
void PHead(RecordWriter& w, std::string_view name, std::string_view type, std::string_view label,
           std::string_view flags) {
  w.Begin("P");
  w.Str(name);
  w.Str(type);
  w.Str(label);
  w.Str(flags);
}
void PInt(RecordWriter& w, std::string_view name, std::int32_t v) {
  PHead(w, name, "int", "Integer", "");
  w.I32(v);
  w.End();
}
void PEnum(RecordWriter& w, std::string_view name, std::int32_t v) {
  PHead(w, name, "enum", "", "");
  w.I32(v);
  w.End();
}
void PBool(RecordWriter& w, std::string_view name, bool v) {
  PHead(w, name, "bool", "", "");
  w.I32(v ? 1 : 0);
  w.End();
}
void PDouble(RecordWriter& w, std::string_view name, double v) {
  PHead(w, name, "double", "Number", "");
  w.F64(v);
  w.End();
}
void PNumber(RecordWriter& w, std::string_view name, double v, std::string_view flags) {
  PHead(w, name, "Number", "", flags);
  w.F64(v);
  w.End();
}
void PTime(RecordWriter& w, std::string_view name, std::int64_t v) {
  PHead(w, name, "KTime", "Time", "");
  w.I64(v);
  w.End();
}
void PString(RecordWriter& w, std::string_view name, std::string_view v, std::string_view label = "",
             std::string_view flags = "") {
  PHead(w, name, "KString", label, flags);
  w.Str(v);
  w.End();
}
void PVec(RecordWriter& w, std::string_view name, std::string_view type, std::string_view label,
          std::string_view flags, const Vec3& v) {
  PHead(w, name, type, label, flags);
  w.F64(v.x());
  w.F64(v.y());
  w.F64(v.z());
  w.End();
}
void PVector3D(RecordWriter& w, std::string_view name, const Vec3& v) { PVec(w, name, "Vector3D", "Vector", "", v); }
void PColor(RecordWriter& w, std::string_view name, const Vec3& v) { PVec(w, name, "ColorRGB", "Color", "", v); }

std::int64_t Ticks(int frame, double fps) {
  return std::llround(double(frame) * double(kFbxTicksPerSecond) / fps);
}

// GlobalSettings TimeMode: the FBX enum value of a standard frame rate, 14 (custom) for others
std::int32_t TimeMode(double fps) {
  struct Rate {
    double fps;
    std::int32_t mode;
  };
  static constexpr std::array<Rate, 10> kRates = {
      {{120, 1}, {100, 2}, {60, 3}, {50, 4}, {48, 5}, {30, 6}, {25, 10}, {24, 11}, {96, 15}, {72, 16}}};
  for (const Rate& r : kRates) {
    if (std::abs(fps - r.fps) < 1e-9) return r.mode;
  }
  return 14;
}

double WrapNear(double angle, double previous) {
  return angle + 2.0 * kPi * std::round((previous - angle) / (2.0 * kPi));
}

// 4x4 world matrix, column-major (the translation in elements 12..14), as FBX stores matrices
std::array<double, 16> MatrixOf(const Vec3& position, const Quat& orientation) {
  const Eigen::Matrix3d r = orientation.normalized().toRotationMatrix();
  std::array<double, 16> m{};
  for (int c = 0; c < 3; ++c)
    for (int row = 0; row < 3; ++row) m[4 * c + row] = r(row, c);
  m[12] = position.x();
  m[13] = position.y();
  m[14] = position.z();
  m[15] = 1.0;
  return m;
}

Vec3 Degrees(const Vec3& radians) { return radians * (180.0 / kPi); }

// Object ids: fixed, distinct, in writing order.
struct Ids {
  std::int64_t next = 1000000;
  std::int64_t Take() { return next++; }
};

// An animated channel (Lcl Translation or Lcl Rotation of one joint) and its three curves.
struct Channel {
  int joint = 0;
  bool rotation = false;
  std::int64_t node_id = 0;
  std::array<std::int64_t, 3> curve_ids{};
  std::array<std::vector<float>, 3> values;  // per axis, per frame: file units or degrees
  Vec3 first = Vec3::Zero();                  // the first frame's values, in double
};

bool DiffersFrom(const Vec3& a, const Vec3& b) { return (a - b).cwiseAbs().maxCoeff() > 1e-12; }
bool DiffersFrom(const Quat& a, const Quat& b) { return a.angularDistance(b) > 1e-12; }

std::string TrackString(const Export& ex) {
  std::string s;
  for (const FlagTrack& track : ex.contacts) {
    if (!s.empty()) s += "; ";
    s += track.name + " ";
    for (std::uint8_t v : track.values) s += v ? '1' : '0';
  }
  return s;
}

void WriteHeaderExtension(RecordWriter& w, const Export& ex) {
  w.Begin("FBXHeaderExtension");
  Leaf(w, "FBXHeaderVersion", std::int32_t(1003));
  Leaf(w, "FBXVersion", std::int32_t(kVersion));
  Leaf(w, "EncryptionType", std::int32_t(0));
  w.Begin("CreationTimeStamp");
  Leaf(w, "Version", std::int32_t(1000));
  Leaf(w, "Year", std::int32_t(1970));
  Leaf(w, "Month", std::int32_t(1));
  Leaf(w, "Day", std::int32_t(1));
  Leaf(w, "Hour", std::int32_t(10));
  Leaf(w, "Minute", std::int32_t(0));
  Leaf(w, "Second", std::int32_t(0));
  Leaf(w, "Millisecond", std::int32_t(0));
  w.End();
  Leaf(w, "Creator", std::string_view(ex.generator));
  w.Begin("SceneInfo");
  w.Str(NameClass("GlobalInfo", "SceneInfo"));
  w.Str("UserData");
  Leaf(w, "Type", std::string_view("UserData"));
  Leaf(w, "Version", std::int32_t(100));
  w.Begin("MetaData");
  Leaf(w, "Version", std::int32_t(100));
  Leaf(w, "Title", std::string_view(ex.rig.name));
  for (std::string_view field : {"Subject", "Author", "Keywords", "Revision", "Comment"}) Leaf(w, field, std::string_view());
  w.End();
  w.Begin("Properties70");
  PString(w, "DocumentUrl", "imhap.fbx", "Url");
  PString(w, "SrcDocumentUrl", "imhap.fbx", "Url");
  PHead(w, "Original", "Compound", "", "");
  w.End();
  PString(w, "Original|ApplicationVendor", "imhap");
  PString(w, "Original|ApplicationName", "imhap");
  PString(w, "Original|ApplicationVersion", ex.generator);
  PHead(w, "Original|DateTime_GMT", "DateTime", "", "");
  w.Str("01/01/1970 10:00:00.000");
  w.End();
  PString(w, "Original|FileName", "imhap.fbx");
  PHead(w, "LastSaved", "Compound", "", "");
  w.End();
  PString(w, "LastSaved|ApplicationVendor", "imhap");
  PString(w, "LastSaved|ApplicationName", "imhap");
  PString(w, "LastSaved|ApplicationVersion", ex.generator);
  PHead(w, "LastSaved|DateTime_GMT", "DateTime", "", "");
  w.Str("01/01/1970 10:00:00.000");
  w.End();
  w.End();  // Properties70
  w.End();  // SceneInfo
  w.End();  // FBXHeaderExtension
  w.Begin("FileId");
  w.Raw(kFileId);
  w.End();
  Leaf(w, "CreationTime", kCreationTime);
  Leaf(w, "Creator", std::string_view(ex.generator));
}

void WriteGlobalSettings(RecordWriter& w, const Export& ex, double unit_scale_factor, std::int64_t stop) {
  w.Begin("GlobalSettings");
  Leaf(w, "Version", std::int32_t(1000));
  w.Begin("Properties70");
  PInt(w, "UpAxis", 1);  // Y
  PInt(w, "UpAxisSign", 1);
  PInt(w, "FrontAxis", 2);  // Z
  PInt(w, "FrontAxisSign", 1);
  PInt(w, "CoordAxis", 0);  // X
  PInt(w, "CoordAxisSign", 1);
  PInt(w, "OriginalUpAxis", 1);
  PInt(w, "OriginalUpAxisSign", 1);
  PDouble(w, "UnitScaleFactor", unit_scale_factor);
  PDouble(w, "OriginalUnitScaleFactor", unit_scale_factor);
  PColor(w, "AmbientColor", Vec3::Zero());
  PString(w, "DefaultCamera", "Producer Perspective");
  PEnum(w, "TimeMode", TimeMode(ex.fps));
  PEnum(w, "TimeProtocol", 2);
  PEnum(w, "SnapOnFrameMode", 0);
  PTime(w, "TimeSpanStart", 0);
  PTime(w, "TimeSpanStop", stop);
  PDouble(w, "CustomFrameRate", ex.fps);
  PEnum(w, "CurrentTimeMarker", -1);
  w.End();
  w.End();
}

// `meshes` Mesh models (with their Geometry and one shared Material), `deformers` Skins and Clusters
void WriteDefinitions(RecordWriter& w, int joints, int channels, bool pose, int meshes, int deformers) {
  const int curves = 3 * channels;
  const bool mesh = meshes > 0;
  const int models = joints + meshes;
  const int total = 1 + models + joints + (pose ? 1 : 0) + 2 + channels + curves + (mesh ? 2 * meshes + deformers : 0);
  w.Begin("Definitions");
  Leaf(w, "Version", std::int32_t(100));
  Leaf(w, "Count", std::int32_t(total));

  w.Begin("ObjectType");
  w.Str("GlobalSettings");
  Leaf(w, "Count", std::int32_t(1));
  w.End();

  w.Begin("ObjectType");
  w.Str("Model");
  Leaf(w, "Count", std::int32_t(models));
  w.Begin("PropertyTemplate");
  w.Str("FbxNode");
  w.Begin("Properties70");
  PEnum(w, "QuaternionInterpolate", 0);
  PVector3D(w, "RotationOffset", Vec3::Zero());
  PVector3D(w, "RotationPivot", Vec3::Zero());
  PVector3D(w, "ScalingOffset", Vec3::Zero());
  PVector3D(w, "ScalingPivot", Vec3::Zero());
  PBool(w, "TranslationActive", false);
  PEnum(w, "RotationOrder", 0);
  PBool(w, "RotationSpaceForLimitOnly", false);
  PVector3D(w, "PreRotation", Vec3::Zero());
  PVector3D(w, "PostRotation", Vec3::Zero());
  PBool(w, "RotationActive", false);
  PEnum(w, "InheritType", 0);
  PBool(w, "ScalingActive", false);
  PVector3D(w, "ScalingMin", Vec3::Zero());
  PVector3D(w, "ScalingMax", Vec3::Ones());
  PVector3D(w, "GeometricTranslation", Vec3::Zero());
  PVector3D(w, "GeometricRotation", Vec3::Zero());
  PVector3D(w, "GeometricScaling", Vec3::Ones());
  PBool(w, "Show", true);
  PInt(w, "DefaultAttributeIndex", -1);
  PVec(w, "Lcl Translation", "Lcl Translation", "", "A", Vec3::Zero());
  PVec(w, "Lcl Rotation", "Lcl Rotation", "", "A", Vec3::Zero());
  PVec(w, "Lcl Scaling", "Lcl Scaling", "", "A", Vec3::Ones());
  PHead(w, "Visibility", "Visibility", "", "A");
  w.F64(1.0);
  w.End();
  PHead(w, "Visibility Inheritance", "Visibility Inheritance", "", "");
  w.I32(1);
  w.End();
  w.End();  // Properties70
  w.End();  // PropertyTemplate
  w.End();

  w.Begin("ObjectType");
  w.Str("NodeAttribute");
  Leaf(w, "Count", std::int32_t(joints));
  w.Begin("PropertyTemplate");
  w.Str("FbxSkeleton");
  w.Begin("Properties70");
  PColor(w, "Color", Vec3(0.8, 0.8, 0.8));
  PDouble(w, "Size", 100.0);
  PHead(w, "LimbLength", "double", "Number", "H");
  w.F64(1.0);
  w.End();
  w.End();
  w.End();
  w.End();

  if (mesh) {
    for (std::string_view type : {"Geometry", "Material"}) {
      w.Begin("ObjectType");
      w.Str(type);
      Leaf(w, "Count", std::int32_t(meshes));
      w.End();
    }
    if (deformers > 0) {
      w.Begin("ObjectType");
      w.Str("Deformer");
      Leaf(w, "Count", std::int32_t(deformers));
      w.End();
    }
  }

  if (pose) {
    w.Begin("ObjectType");
    w.Str("Pose");
    Leaf(w, "Count", std::int32_t(1));
    w.End();
  }

  w.Begin("ObjectType");
  w.Str("AnimationStack");
  Leaf(w, "Count", std::int32_t(1));
  w.Begin("PropertyTemplate");
  w.Str("FbxAnimStack");
  w.Begin("Properties70");
  PString(w, "Description", "");
  PTime(w, "LocalStart", 0);
  PTime(w, "LocalStop", 0);
  PTime(w, "ReferenceStart", 0);
  PTime(w, "ReferenceStop", 0);
  w.End();
  w.End();
  w.End();

  w.Begin("ObjectType");
  w.Str("AnimationLayer");
  Leaf(w, "Count", std::int32_t(1));
  w.Begin("PropertyTemplate");
  w.Str("FbxAnimLayer");
  w.Begin("Properties70");
  PNumber(w, "Weight", 100.0, "A");
  PBool(w, "Mute", false);
  PBool(w, "Solo", false);
  PBool(w, "Lock", false);
  PColor(w, "Color", Vec3(0.8, 0.8, 0.8));
  PEnum(w, "BlendMode", 0);
  PEnum(w, "RotationAccumulationMode", 0);
  PEnum(w, "ScaleAccumulationMode", 0);
  PHead(w, "BlendModeBypass", "ULongLong", "", "");
  w.I64(0);
  w.End();
  w.End();
  w.End();
  w.End();

  w.Begin("ObjectType");
  w.Str("AnimationCurveNode");
  Leaf(w, "Count", std::int32_t(channels));
  w.Begin("PropertyTemplate");
  w.Str("FbxAnimCurveNode");
  w.Begin("Properties70");
  PHead(w, "d", "Compound", "", "");
  w.End();
  w.End();
  w.End();
  w.End();

  w.Begin("ObjectType");
  w.Str("AnimationCurve");
  Leaf(w, "Count", std::int32_t(curves));
  w.End();

  w.End();  // Definitions
}

// The capsule body: every shape tessellated in its joint's rest frame and put in the rest pose.
struct BodyMesh {
  std::string name;
  std::vector<double> vertices;       // x y z per vertex, file units, rest pose world
  std::vector<std::int32_t> polygons;  // vertex indices, each polygon's last one as -(index + 1)
  std::vector<double> normals;         // x y z per vertex, rest pose world
  std::vector<int> joint_of;           // per vertex: the rig joint it moves with (the capsules)
  std::vector<std::vector<VertexWeight>> weights;  // per vertex, when not rigid (an ExportMesh's)
  Vec3 color = Vec3(0.7, 0.7, 0.7);
  bool skinned = true;
  std::size_t vertex_count() const { return vertices.size() / 3; }
};

constexpr int kCapsuleSegments = 12;  // around the axis
constexpr int kCapsuleRings = 3;      // per hemisphere, the pole excluded

void AddCapsule(const SegmentShape& shape, const Vec3& joint_position, const Quat& joint_orientation, double scale,
                BodyMesh* mesh) {
  Vec3 axis = shape.b - shape.a;
  const Vec3 u = axis.norm() > 1e-12 ? Vec3(axis.normalized()) : Vec3(Vec3::UnitY());
  const Vec3 v = u.unitOrthogonal();
  const Vec3 w = u.cross(v);  // (u, v, w) right-handed
  const double r = shape.radius;
  const int first = int(mesh->joint_of.size());
  // a surface point and its hemisphere's centre (a or b)
  auto add = [&](const Vec3& local, const Vec3& centre) {
    const Vec3 p = (joint_position + joint_orientation * local) * scale;
    const Vec3 normal = joint_orientation * (local - centre).normalized();
    mesh->vertices.insert(mesh->vertices.end(), {p.x(), p.y(), p.z()});
    mesh->normals.insert(mesh->normals.end(), {normal.x(), normal.y(), normal.z()});
    mesh->joint_of.push_back(shape.joint);
  };
  // the pole at a, the rings from a's pole to b's, the pole at b
  add(shape.a - u * r, shape.a);
  for (int k = 0; k < 2 * kCapsuleRings; ++k) {
    const bool at_a = k < kCapsuleRings;
    const int ring = at_a ? k + 1 : 2 * kCapsuleRings - k;  // 1..R, then R..1
    const double phi = 0.5 * kPi * ring / kCapsuleRings;   // from the pole
    const Vec3 centre = at_a ? Vec3(shape.a - u * (r * std::cos(phi))) : Vec3(shape.b + u * (r * std::cos(phi)));
    for (int s = 0; s < kCapsuleSegments; ++s) {
      const double theta = 2.0 * kPi * s / kCapsuleSegments;
      add(centre + r * std::sin(phi) * (std::cos(theta) * v + std::sin(theta) * w), at_a ? shape.a : shape.b);
    }
  }
  add(shape.b + u * r, shape.b);
  // faces wound counter-clockwise seen from outside
  const int pole_a = first, pole_b = first + 1 + 2 * kCapsuleRings * kCapsuleSegments;
  auto ring_vertex = [&](int ring, int s) { return first + 1 + ring * kCapsuleSegments + s % kCapsuleSegments; };
  auto polygon = [&](std::initializer_list<int> indices) {
    int k = 0;
    for (int index : indices) mesh->polygons.push_back(++k == int(indices.size()) ? -(index + 1) : index);
  };
  for (int s = 0; s < kCapsuleSegments; ++s) polygon({pole_a, ring_vertex(0, s + 1), ring_vertex(0, s)});
  for (int ring = 0; ring + 1 < 2 * kCapsuleRings; ++ring) {
    for (int s = 0; s < kCapsuleSegments; ++s) {
      polygon({ring_vertex(ring, s), ring_vertex(ring, s + 1), ring_vertex(ring + 1, s + 1), ring_vertex(ring + 1, s)});
    }
  }
  const int last = 2 * kCapsuleRings - 1;
  for (int s = 0; s < kCapsuleSegments; ++s) polygon({ring_vertex(last, s), ring_vertex(last, s + 1), pole_b});
}

BodyMesh MakeBodyMesh(const Export& ex, const RigWorld& rest, double scale) {
  BodyMesh mesh;
  for (const SegmentShape& shape : ex.shapes) {
    if (shape.joint < 0 || shape.joint >= ex.rig.size()) continue;
    AddCapsule(shape, rest.positions[shape.joint], rest.orientations[shape.joint], scale, &mesh);
  }
  return mesh;
}

// an export's mesh: its triangles, smooth normals (area weighted), its weights or none
BodyMesh MakeMesh(const ExportMesh& in, int joints, double scale) {
  BodyMesh mesh;
  mesh.name = in.name;
  mesh.color = in.color;
  mesh.skinned = in.skinned();
  const int n = int(in.positions.size());
  std::vector<Vec3> normals(in.positions.size(), Vec3::Zero());
  for (const auto& t : in.triangles) {
    if (t[0] < 0 || t[1] < 0 || t[2] < 0 || t[0] >= n || t[1] >= n || t[2] >= n) continue;
    const Vec3 face = (in.positions[t[1]] - in.positions[t[0]]).cross(in.positions[t[2]] - in.positions[t[0]]);
    for (int k : t) normals[k] += face;
    mesh.polygons.insert(mesh.polygons.end(), {t[0], t[1], -(t[2] + 1)});
  }
  for (int v = 0; v < n; ++v) {
    const Vec3 p = in.positions[v] * scale;
    const Vec3 normal = normals[v].norm() > 1e-20 ? Vec3(normals[v].normalized()) : Vec3(Vec3::UnitY());
    mesh.vertices.insert(mesh.vertices.end(), {p.x(), p.y(), p.z()});
    mesh.normals.insert(mesh.normals.end(), {normal.x(), normal.y(), normal.z()});
  }
  if (mesh.skinned) {
    mesh.weights.resize(in.positions.size());
    for (int v = 0; v < n && v < int(in.weights.size()); ++v)
      for (const VertexWeight& w : in.weights[v])
        if (w.joint >= 0 && w.joint < joints && w.weight > 0.0) mesh.weights[v].push_back(w);
  }
  return mesh;
}

// per joint, the vertices of `mesh` it moves and their weights
void ClusterData(const BodyMesh& mesh, int joints, std::vector<std::vector<std::int32_t>>* vertices,
                 std::vector<std::vector<double>>* weights) {
  vertices->assign(std::size_t(joints), {});
  weights->assign(std::size_t(joints), {});
  if (!mesh.skinned) return;
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    if (mesh.weights.empty()) {
      (*vertices)[mesh.joint_of[v]].push_back(std::int32_t(v));
      (*weights)[mesh.joint_of[v]].push_back(1.0);
      continue;
    }
    for (const VertexWeight& w : mesh.weights[v]) {
      (*vertices)[w.joint].push_back(std::int32_t(v));
      (*weights)[w.joint].push_back(w.weight);
    }
  }
}

// the inverse of a rigid world matrix, in the same layout as MatrixOf
std::array<double, 16> InverseMatrixOf(const Vec3& position, const Quat& orientation) {
  const Quat inverse = orientation.normalized().conjugate();
  return MatrixOf(-(inverse * position), inverse);
}

// imhap's own tracks as user properties (in a Properties70), docs/formats/fbx.md
void WriteTracks(RecordWriter& w, const Export& ex) {
  PString(w, "imhap_generator", ex.generator, "", "U");
  PString(w, "imhap_body", ex.rig.name, "", "U");
  PNumber(w, "imhap_fps", ex.fps, "A+U");
  PHead(w, "imhap_frames", "int", "Integer", "A+U");
  w.I32(ex.frame_count());
  w.End();
  PNumber(w, "imhap_stature_m", ex.stature, "A+U");
  PString(w, "imhap_root_motion", RootMotionName(ex.root_motion), "", "U");
  std::string motions, keyframes;
  for (const ExportMotion& m : ex.motions) {
    if (!motions.empty()) motions += "; ";
    motions += m.motion + " " + std::to_string(m.first_frame) + "-" + std::to_string(m.last_frame);
  }
  for (const ExportKeyframe& k : ex.keyframes) {
    if (!keyframes.empty()) keyframes += "; ";
    keyframes += std::to_string(k.frame) + " " + k.name + (k.motion.empty() ? "" : " " + k.motion);
  }
  PString(w, "imhap_motions", motions, "", "U");
  PString(w, "imhap_keyframes", keyframes, "", "U");
  PString(w, "imhap_contacts", TrackString(ex), "", "U");
}

// The capsule body: its Model, Geometry (vertices, polygons, normals, one material), the
// material, the Skin deformer and a Cluster per joint (its vertices, weight 1; Transform the
// joint's rest world matrix inverted, the mesh being at the origin; TransformLink the joint's
// rest world matrix).
void WriteBody(RecordWriter& w, const Export& ex, const BodyMesh& mesh, const std::string& name, std::int64_t mesh_id,
               std::int64_t geometry_id, std::int64_t material_id, std::int64_t skin_id, const Rig& rig,
               const RigWorld& rest, double scale, const std::vector<std::int64_t>& cluster_ids,
               const std::vector<std::vector<std::int32_t>>& cluster_vertices,
               const std::vector<std::vector<double>>& cluster_weights) {
  w.Begin("Model");
  w.I64(mesh_id);
  w.Str(NameClass(name, "Model"));
  w.Str("Mesh");
  Leaf(w, "Version", std::int32_t(232));
  w.Begin("Properties70");
  PEnum(w, "InheritType", 1);
  PInt(w, "DefaultAttributeIndex", 0);
  if (mesh.skinned) WriteTracks(w, ex);  // here too: Blender keeps an object's user properties, not a bone's
  w.End();
  Leaf(w, "MultiLayer", std::int32_t(0));
  Leaf(w, "MultiTake", std::int32_t(0));
  Leaf(w, "Shading", true);
  Leaf(w, "Culling", std::string_view("CullingOff"));
  w.End();

  w.Begin("Geometry");
  w.I64(geometry_id);
  w.Str(NameClass(name, "Geometry"));
  w.Str("Mesh");
  Leaf(w, "GeometryVersion", std::int32_t(124));
  w.Begin("Vertices");
  w.F64Array(mesh.vertices);
  w.End();
  w.Begin("PolygonVertexIndex");
  w.I32Array(mesh.polygons);
  w.End();
  // normals per polygon corner
  std::vector<double> normals;
  normals.reserve(3 * mesh.polygons.size());
  for (std::int32_t index : mesh.polygons) {
    const std::size_t v = std::size_t(index < 0 ? -index - 1 : index);
    normals.insert(normals.end(), mesh.normals.begin() + 3 * v, mesh.normals.begin() + 3 * v + 3);
  }
  w.Begin("LayerElementNormal");
  w.I32(0);
  Leaf(w, "Version", std::int32_t(101));
  Leaf(w, "Name", std::string_view());
  Leaf(w, "MappingInformationType", std::string_view("ByPolygonVertex"));
  Leaf(w, "ReferenceInformationType", std::string_view("Direct"));
  w.Begin("Normals");
  w.F64Array(normals);
  w.End();
  w.End();
  w.Begin("LayerElementMaterial");
  w.I32(0);
  Leaf(w, "Version", std::int32_t(101));
  Leaf(w, "Name", std::string_view());
  Leaf(w, "MappingInformationType", std::string_view("AllSame"));
  Leaf(w, "ReferenceInformationType", std::string_view("IndexToDirect"));
  const std::array<std::int32_t, 1> material = {0};
  w.Begin("Materials");
  w.I32Array(material);
  w.End();
  w.End();
  w.Begin("Layer");
  w.I32(0);
  Leaf(w, "Version", std::int32_t(100));
  for (std::string_view type : {"LayerElementNormal", "LayerElementMaterial"}) {
    w.Begin("LayerElement");
    Leaf(w, "Type", type);
    Leaf(w, "TypedIndex", std::int32_t(0));
    w.End();
  }
  w.End();
  w.End();

  w.Begin("Material");
  w.I64(material_id);
  w.Str(NameClass(mesh.joint_of.empty() ? name : std::string("skin"), "Material"));
  w.Str("");
  Leaf(w, "Version", std::int32_t(102));
  Leaf(w, "ShadingModel", std::string_view("lambert"));
  Leaf(w, "MultiLayer", std::int32_t(0));
  w.Begin("Properties70");
  PString(w, "ShadingModel", "lambert");
  PVec(w, "DiffuseColor", "Color", "", "A", mesh.color);
  PNumber(w, "DiffuseFactor", 1.0, "A");
  w.End();
  w.End();

  if (!mesh.skinned) return;
  w.Begin("Deformer");
  w.I64(skin_id);
  w.Str(NameClass(name, "Deformer"));
  w.Str("Skin");
  Leaf(w, "Version", std::int32_t(101));
  Leaf(w, "Link_DeformAcuracy", 50.0);
  w.End();
  for (int j = 0; j < rig.size(); ++j) {
    if (cluster_ids[j] == 0) continue;
    w.Begin("Deformer");
    w.I64(cluster_ids[j]);
    w.Str(NameClass(rig.joints[j].name, "SubDeformer"));
    w.Str("Cluster");
    Leaf(w, "Version", std::int32_t(100));
    w.Begin("UserData");
    w.Str("");
    w.Str("");
    w.End();
    w.Begin("Indexes");
    w.I32Array(cluster_vertices[j]);
    w.End();
    w.Begin("Weights");
    w.F64Array(cluster_weights[j]);
    w.End();
    w.Begin("Transform");
    w.F64Array(InverseMatrixOf(rest.positions[j] * scale, rest.orientations[j]));
    w.End();
    w.Begin("TransformLink");
    w.F64Array(MatrixOf(rest.positions[j] * scale, rest.orientations[j]));
    w.End();
    w.End();
  }
}

}  // namespace

Vec3 FbxEulerXYZ(const Quat& q, const Vec3& previous) {
  // R = Rz(z) Ry(y) Rx(x): R(2,0) = -sin y, R(1,0) = sin z cos y, R(0,0) = cos z cos y. y is
  // always well defined; z is not near the gimbal lock (cos y = 0), where only a sum or difference
  // of x and z is: so x comes from what is left of R once z and y are taken off, which keeps
  // Rz Ry Rx = R to rounding everywhere.
  const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
  const double cos_y = std::hypot(r(0, 0), r(1, 0));
  Vec3 a;
  a.y() = std::atan2(-r(2, 0), cos_y);
  a.z() = cos_y < 1e-12 ? previous.z() : std::atan2(r(1, 0), r(0, 0));
  const Eigen::Matrix3d rest = (Eigen::AngleAxisd(a.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(a.y(), Vec3::UnitY()))
                                   .toRotationMatrix()
                                   .transpose() *
                               r;  // Rx(x)
  a.x() = std::atan2(rest(2, 1), rest(1, 1));
  // the other triple of the same rotation: (x + pi, pi - y, z + pi)
  const Vec3 b(a.x() + kPi, kPi - a.y(), a.z() + kPi);
  Vec3 best = a;
  double best_distance = 0.0;
  for (int k = 0; k < 2; ++k) {
    const Vec3& c = k == 0 ? a : b;
    Vec3 near;
    for (int i = 0; i < 3; ++i) near[i] = WrapNear(c[i], previous[i]);
    const double distance = (near - previous).squaredNorm();
    if (k == 0 || distance < best_distance - 1e-12) {
      best = near;
      best_distance = distance;
    }
  }
  return best;
}

Quat FbxEulerXYZToQuat(const Vec3& angles) {
  return (Quat(Eigen::AngleAxisd(angles.z(), Vec3::UnitZ())) * Quat(Eigen::AngleAxisd(angles.y(), Vec3::UnitY())) *
          Quat(Eigen::AngleAxisd(angles.x(), Vec3::UnitX())))
      .normalized();
}

std::string ExportToFbx(const Export& ex, const FbxWriteOptions& options) {
  const Rig& rig = ex.rig;
  const int n = rig.size();
  const int frames = ex.frame_count();
  const double scale = options.units == FbxUnits::kMetres ? 1.0 : 100.0;  // file units per metre
  const double unit_scale_factor = options.units == FbxUnits::kMetres ? 100.0 : 1.0;  // cm per file unit
  const std::int64_t stop = frames > 0 ? Ticks(frames - 1, ex.fps) : 0;

  Ids ids;
  const std::int64_t document_id = ids.Take();
  const std::int64_t stack_id = ids.Take();
  const std::int64_t layer_id = ids.Take();
  const std::int64_t pose_id = ids.Take();
  std::vector<std::int64_t> model_ids(n), attribute_ids(n);
  for (int j = 0; j < n; ++j) {
    model_ids[j] = ids.Take();
    attribute_ids[j] = ids.Take();
  }

  // the capsule body and the export's meshes (a character's own, the scene's), and for a skinned
  // one a cluster for each joint that moves some of it
  const RigWorld rest = RigWorldTransforms(rig, RestFrame(rig));
  struct MeshIds {
    BodyMesh mesh;
    std::string name;
    std::int64_t model = 0, geometry = 0, material = 0, skin = 0;
    std::vector<std::int64_t> clusters;
    std::vector<std::vector<std::int32_t>> vertices;
    std::vector<std::vector<double>> weights;
  };
  std::vector<MeshIds> meshes;
  if (options.mesh) {
    BodyMesh body = MakeBodyMesh(ex, rest, scale);
    if (!body.joint_of.empty()) {
      body.name = "body";
      meshes.push_back({std::move(body), "", 0, 0, 0, 0, {}, {}, {}});
    }
  }
  for (const ExportMesh& m : ex.meshes) {
    BodyMesh mesh = MakeMesh(m, n, scale);
    if (mesh.vertex_count() > 0 && !mesh.polygons.empty()) meshes.push_back({std::move(mesh), "", 0, 0, 0, 0, {}, {}, {}});
  }
  int deformers = 0;
  for (MeshIds& m : meshes) {
    // a name no joint and no other mesh has
    m.name = m.mesh.name.empty() ? std::string("mesh") : m.mesh.name;
    for (int k = 2;; ++k) {
      bool taken = rig.Find(m.name) >= 0;
      for (const MeshIds& other : meshes) taken = taken || (&other != &m && other.name == m.name);
      if (!taken) break;
      m.name = (m.mesh.name.empty() ? std::string("mesh") : m.mesh.name) + (k == 2 ? "_mesh" : "_mesh" + std::to_string(k - 1));
    }
    m.model = ids.Take();
    m.geometry = ids.Take();
    m.material = ids.Take();
    m.clusters.assign(std::size_t(n), 0);
    ClusterData(m.mesh, n, &m.vertices, &m.weights);
    if (m.mesh.skinned) {
      m.skin = ids.Take();
      ++deformers;
      for (int j = 0; j < n; ++j)
        if (!m.vertices[j].empty()) m.clusters[j] = ids.Take(), ++deformers;
    }
  }

  // the rest pose: each joint's static Lcl Translation / Lcl Rotation
  std::vector<Vec3> rest_euler(n);
  for (int j = 0; j < n; ++j) rest_euler[j] = FbxEulerXYZ(rig.joints[j].rest_rotation);

  // channels: rotation on every joint but end sites, translation where a frame moves it from
  // its rest (the roots, the hips under a ground root); an end site only if a frame moves it
  std::vector<Channel> channels;
  for (int j = 0; j < n; ++j) {
    const RigJoint& joint = rig.joints[j];
    bool moves = false, turns = !joint.end_site;
    for (const RigFrame& f : ex.frames) {
      moves = moves || DiffersFrom(f.translations[j], joint.rest_translation);
      turns = turns || DiffersFrom(f.rotations[j], joint.rest_rotation);
    }
    if (frames == 0) moves = turns = false;
    for (int k = 0; k < 2; ++k) {
      const bool rotation = k == 1;
      if (!(rotation ? turns : moves)) continue;
      Channel c;
      c.joint = j;
      c.rotation = rotation;
      c.node_id = ids.Take();
      for (auto& id : c.curve_ids) id = ids.Take();
      for (auto& v : c.values) v.reserve(frames);
      Vec3 previous = rest_euler[j];
      for (int i = 0; i < frames; ++i) {
        Vec3 value;
        if (rotation) {
          previous = FbxEulerXYZ(ex.frames[i].rotations[j], previous);
          value = Degrees(previous);
        } else {
          value = ex.frames[i].translations[j] * scale;
        }
        if (i == 0) c.first = value;
        for (int a = 0; a < 3; ++a) c.values[a].push_back(float(value[a]));
      }
      channels.push_back(std::move(c));
    }
  }
  const int root = [&] {
    for (int j = 0; j < n; ++j)
      if (rig.joints[j].parent < 0) return j;
    return -1;
  }();

  RecordWriter w;
  WriteHeaderExtension(w, ex);
  WriteGlobalSettings(w, ex, unit_scale_factor, stop);

  w.Begin("Documents");
  Leaf(w, "Count", std::int32_t(1));
  w.Begin("Document");
  w.I64(document_id);
  w.Str("Scene");
  w.Str("Scene");
  w.Begin("Properties70");
  PHead(w, "SourceObject", "object", "", "");
  w.End();
  PString(w, "ActiveAnimStackName", "imhap");
  w.End();
  Leaf(w, "RootNode", std::int64_t(0));
  w.End();
  w.End();

  Empty(w, "References");
  WriteDefinitions(w, n, int(channels.size()), options.bind_pose, int(meshes.size()), deformers);

  w.Begin("Objects");
  // the ground root as a Null (see FbxWriteOptions::ground_root_null)
  std::vector<bool> null(n, false);
  for (int j = 0; j < n; ++j) {
    null[j] = options.ground_root_null && ex.root_motion == RootMotion::kGroundRoot && rig.joints[j].parent < 0 &&
              rig.joints[j].hanim < 0;
  }
  for (int j = 0; j < n; ++j) {
    w.Begin("NodeAttribute");
    w.I64(attribute_ids[j]);
    w.Str(NameClass(rig.joints[j].name, "NodeAttribute"));
    w.Str(null[j] ? "Null" : "LimbNode");
    w.Begin("Properties70");
    if (null[j]) {
      PColor(w, "Color", Vec3(0.8, 0.8, 0.8));
      PDouble(w, "Size", 100.0);
      PEnum(w, "Look", 1);  // a cross
    } else {
      PDouble(w, "Size", 3.0);  // display size
    }
    w.End();
    Leaf(w, "TypeFlags", std::string_view(null[j] ? "Null" : "Skeleton"));
    w.End();
  }
  std::vector<bool> moved(n, false), turned(n, false);
  for (const Channel& c : channels) (c.rotation ? turned : moved)[c.joint] = true;
  for (int j = 0; j < n; ++j) {
    const RigJoint& joint = rig.joints[j];
    w.Begin("Model");
    w.I64(model_ids[j]);
    w.Str(NameClass(joint.name, "Model"));
    w.Str(null[j] ? "Null" : "LimbNode");
    Leaf(w, "Version", std::int32_t(232));
    w.Begin("Properties70");
    PEnum(w, "RotationOrder", 0);  // eEulerXYZ
    PBool(w, "RotationActive", true);
    PEnum(w, "InheritType", 1);  // RSrs
    PInt(w, "DefaultAttributeIndex", 0);
    PVec(w, "Lcl Translation", "Lcl Translation", "", moved[j] ? "A+" : "A", joint.rest_translation * scale);
    PVec(w, "Lcl Rotation", "Lcl Rotation", "", turned[j] ? "A+" : "A", Degrees(rest_euler[j]));
    PVec(w, "Lcl Scaling", "Lcl Scaling", "", "A", Vec3::Ones());
    if (j == root) {
      WriteTracks(w, ex);
    }
    w.End();
    Leaf(w, "MultiLayer", std::int32_t(0));
    Leaf(w, "MultiTake", std::int32_t(0));
    Leaf(w, "Shading", true);
    Leaf(w, "Culling", std::string_view("CullingOff"));
    w.End();
  }

  for (const MeshIds& m : meshes) {
    WriteBody(w, ex, m.mesh, m.name, m.model, m.geometry, m.material, m.skin, rig, rest, scale, m.clusters, m.vertices,
              m.weights);
  }

  if (options.bind_pose) {
    w.Begin("Pose");
    w.I64(pose_id);
    w.Str(NameClass(rig.name.empty() ? "imhap" : rig.name, "Pose"));
    w.Str("BindPose");
    Leaf(w, "Type", std::string_view("BindPose"));
    Leaf(w, "Version", std::int32_t(100));
    int skinned = 0;
    for (const MeshIds& m : meshes) skinned += m.mesh.skinned;
    Leaf(w, "NbPoseNodes", std::int32_t(n + skinned));
    for (const MeshIds& m : meshes) {
      if (!m.mesh.skinned) continue;
      w.Begin("PoseNode");
      Leaf(w, "Node", m.model);
      w.Begin("Matrix");
      w.F64Array(MatrixOf(Vec3::Zero(), Quat::Identity()));
      w.End();
      w.End();
    }
    for (int j = 0; j < n; ++j) {
      w.Begin("PoseNode");
      Leaf(w, "Node", model_ids[j]);
      const std::array<double, 16> m = MatrixOf(rest.positions[j] * scale, rest.orientations[j]);
      w.Begin("Matrix");
      w.F64Array(m);
      w.End();
      w.End();
    }
    w.End();
  }

  w.Begin("AnimationStack");
  w.I64(stack_id);
  w.Str(NameClass("imhap", "AnimStack"));
  w.Str("");
  w.Begin("Properties70");
  PTime(w, "LocalStart", 0);
  PTime(w, "LocalStop", stop);
  PTime(w, "ReferenceStart", 0);
  PTime(w, "ReferenceStop", stop);
  w.End();
  w.End();

  w.Begin("AnimationLayer");
  w.I64(layer_id);
  w.Str(NameClass("BaseLayer", "AnimLayer"));
  w.Str("");
  w.End(true);

  static constexpr std::array<std::string_view, 3> kAxes = {"d|X", "d|Y", "d|Z"};
  std::vector<std::int64_t> times(frames);
  for (int i = 0; i < frames; ++i) times[i] = Ticks(i, ex.fps);
  // linear interpolation (eInterpolationLinear 0x4) with the default tangent mode (eTangentAuto
  // 0x100); the attribute's data: no slopes, the default weights (1/3, packed as 3333 and 3333)
  const std::array<std::int32_t, 1> flags = {0x104};
  const std::array<float, 4> attribute_data = {0.0f, 0.0f, std::bit_cast<float>(std::uint32_t((3333u << 16) | 3333u)),
                                               0.0f};
  const std::array<std::int32_t, 1> reference_count = {frames};
  for (const Channel& c : channels) {
    w.Begin("AnimationCurveNode");
    w.I64(c.node_id);
    w.Str(NameClass(c.rotation ? "R" : "T", "AnimCurveNode"));
    w.Str("");
    w.Begin("Properties70");
    for (int a = 0; a < 3; ++a) PNumber(w, kAxes[a], c.first[a], "A");
    w.End();
    w.End();
  }
  for (const Channel& c : channels) {
    for (int a = 0; a < 3; ++a) {
      w.Begin("AnimationCurve");
      w.I64(c.curve_ids[a]);
      w.Str(NameClass("", "AnimCurve"));
      w.Str("");
      Leaf(w, "Default", c.first[a]);
      Leaf(w, "KeyVer", std::int32_t(4008));
      w.Begin("KeyTime");
      w.I64Array(times);
      w.End();
      w.Begin("KeyValueFloat");
      w.F32Array(c.values[a]);
      w.End();
      w.Begin("KeyAttrFlags");
      w.I32Array(flags);
      w.End();
      w.Begin("KeyAttrDataFloat");
      w.F32Array(attribute_data);
      w.End();
      w.Begin("KeyAttrRefCount");
      w.I32Array(reference_count);
      w.End();
      w.End();
    }
  }
  w.End();  // Objects

  auto connect = [&w](std::string_view type, std::int64_t from, std::int64_t to, std::string_view property = {}) {
    w.Begin("C");
    w.Str(type);
    w.I64(from);
    w.I64(to);
    if (!property.empty()) w.Str(property);
    w.End();
  };
  w.Begin("Connections");
  for (int j = 0; j < n; ++j) {
    const int parent = rig.joints[j].parent;
    connect("OO", model_ids[j], parent < 0 ? 0 : model_ids[parent]);
    connect("OO", attribute_ids[j], model_ids[j]);
  }
  for (const MeshIds& m : meshes) {
    connect("OO", m.model, 0);
    connect("OO", m.geometry, m.model);
    connect("OO", m.material, m.model);
    if (!m.mesh.skinned) continue;
    connect("OO", m.skin, m.geometry);
    for (int j = 0; j < n; ++j) {
      if (m.clusters[j] == 0) continue;
      connect("OO", m.clusters[j], m.skin);
      connect("OO", model_ids[j], m.clusters[j]);
    }
  }
  connect("OO", layer_id, stack_id);
  for (const Channel& c : channels) {
    connect("OO", c.node_id, layer_id);
    connect("OP", c.node_id, model_ids[c.joint], c.rotation ? "Lcl Rotation" : "Lcl Translation");
    for (int a = 0; a < 3; ++a) connect("OP", c.curve_ids[a], c.node_id, kAxes[a]);
  }
  w.End();

  w.Begin("Takes");
  Leaf(w, "Current", std::string_view("imhap"));
  w.Begin("Take");
  w.Str("imhap");
  Leaf(w, "FileName", std::string_view("imhap.tak"));
  w.Begin("LocalTime");
  w.I64(0);
  w.I64(stop);
  w.End();
  w.Begin("ReferenceTime");
  w.I64(0);
  w.I64(stop);
  w.End();
  w.End();
  w.End();

  return w.Finish();
}

}  // namespace imhap
