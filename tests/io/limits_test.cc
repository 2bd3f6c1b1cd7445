// The readers' limits (include/imhap/io/limits.h): every hostile input of issue 12 (items 9, 10,
// 12), built here in memory or in temporary files, is refused with a clear error that names the
// position and the limit, or (where the fix is a better algorithm) read with little memory.
#include "imhap/io/limits.h"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "imhap/io/atomic_file.h"
#include "imhap/io/body_json.h"
#include "imhap/io/bvh.h"
#include "imhap/io/character.h"
#include "imhap/io/clip_json.h"
#include "imhap/io/fbx_read.h"
#include "imhap/io/gltf.h"
#include "imhap/io/scene_json.h"
#include "imhap/io/sequence_json.h"
#include "imhap/io/x3d.h"

namespace imhap {
namespace {

namespace fs = std::filesystem;

// a fresh folder under the system's temporary folder, removed at the end
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "imhap-limits-XXXXXX").string();
    path_ = mkdtemp(pattern.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string File(const std::string& name) const { return (fs::path(path_) / name).string(); }
  std::string Write(const std::string& name, const std::string& content) const {
    std::ofstream(File(name), std::ios::binary) << content;
    return File(name);
  }
  // a sparse file of `size` bytes (no disk space, no time)
  std::string Sparse(const std::string& name, std::uint64_t size) const {
    std::ofstream(File(name), std::ios::binary).close();
    EXPECT_EQ(::truncate(File(name).c_str(), off_t(size)), 0);
    return File(name);
  }

 private:
  std::string path_;
};

// the process's peak resident memory so far, in MiB (each test runs in a process of its own)
double PeakMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;
}

std::string Repeat(std::string_view s, std::size_t n) {
  std::string out;
  out.reserve(s.size() * n);
  for (std::size_t i = 0; i < n; ++i) out += s;
  return out;
}

#define EXPECT_MESSAGE(result, text)                                           \
  do {                                                                         \
    ASSERT_FALSE(result);                                                      \
    EXPECT_NE((result).error().message.find(text), std::string::npos)          \
        << "expected \"" << (text) << "\" in: " << (result).error().message; \
  } while (0)

// --- JSON: nesting, members, values, size (item 9) ----------------------------------------------

// 150 000 levels of objects (750 KB) crashed every JSON entry point with a stack overflow
// (ordered_json copies nested members recursively); arrays as deep are refused the same way
const std::string kDeep = Repeat("{\"a\":", 150000) + "1" + Repeat("}", 150000);
const std::string kDeepArrays = Repeat("[", 150000) + Repeat("]", 150000);

TEST(JsonLimits, DeepNestingIsRefusedAtItsPositionByEveryEntryPoint) {
  // the 65th '{' is at column 1 + 5 * 64
  const std::string where = "line 1, column 321: arrays and objects nested deeper than 64 levels";
  auto clip = ClipFromJson(kDeep, "deep.json");
  EXPECT_MESSAGE(clip, "deep.json: " + where);
  EXPECT_EQ(clip.error().code, ErrorCode::kLimit);
  auto body = BodyFromJson(kDeep, "deep.json");
  EXPECT_MESSAGE(body, where);
  auto sequence = SequenceFromJson(kDeep, "deep.json", ".");
  EXPECT_MESSAGE(sequence, where);
  auto scene = SceneFromJson(kDeep, "deep.json", ".");
  EXPECT_MESSAGE(scene, where);
  // the JSON of a glTF file (tinygltf reads it recursively)
  auto gltf = ReadGltfCharacter(kDeep, "deep.gltf");
  EXPECT_MESSAGE(gltf, "deep.gltf: " + where);
  // the shape that crashed (SIGSEGV): a body object in a sequence or a scene, which the reader
  // wrote out again recursively
  const std::string body_field = "{\"body\": " + kDeep + "}";
  const std::string body_where = "line 1, column " + std::to_string(10 + 5 * 63) + ": arrays and objects nested deeper";
  auto sequence_body = SequenceFromJson(body_field, "body.json", ".");
  EXPECT_MESSAGE(sequence_body, "body.json: " + body_where);
  auto scene_body = SceneFromJson(body_field, "body.json", ".");
  EXPECT_MESSAGE(scene_body, "body.json: " + body_where);
  auto arrays = ClipFromJson(kDeepArrays, "arrays.json");
  EXPECT_MESSAGE(arrays, "arrays.json: line 1, column 65: arrays and objects nested deeper than 64 levels");
}

TEST(JsonLimits, DeepNestingInsideAValidDocumentNamesItsLineAndColumn) {
  // 19 972 bytes crashed under ASan; here at line 3, inside an otherwise valid scene
  const std::string text = "{\n  \"format\": \"imhap-scene\",\n  \"extra\": " + Repeat("{\"a\":", 9985) + "1" +
                           Repeat("}", 9985) + "\n}\n";
  auto scene = SceneFromJson(text, "scene.json", ".");
  // the 64th object is at column 12 + 5 * 63 of line 3
  EXPECT_MESSAGE(scene, "scene.json: line 3, column " + std::to_string(12 + 5 * 63) + ": arrays and objects nested deeper");
  // and 64 levels are still read (then refused for what they are: an unknown field)
  const std::string ok = "{\"format\": \"imhap-scene\", \"extra\": " + Repeat("[", 63) + Repeat("]", 63) + "}";
  auto within = SceneFromJson(ok, "scene.json", ".");
  ASSERT_FALSE(within);
  EXPECT_EQ(within.error().message.find("nested deeper"), std::string::npos) << within.error().message;
}

TEST(JsonLimits, BracketsInsideStringsAreNotNesting) {
  const std::string text = "{\"name\": \"" + Repeat("[{", 1000) + "\\\"" + Repeat("[", 100) + "\"}";
  EXPECT_TRUE(CheckJsonLimits(text, "strings.json"));
}

TEST(JsonLimits, ObjectsWithTooManyMembersAreRefused) {
  // nlohmann's ordered_json inserts a key by a linear search: 40 000 keys (430 KB) took 7 s
  std::string text = "{";
  for (int i = 0; i < 40000; ++i) text += (i ? ",\"k" : "\"k") + std::to_string(i) + "\":0";
  text += "}";
  auto body = BodyFromJson(text, "keys.json");
  // the 257th member starts after the 256th comma, at column 2 + 6 * 10 + 7 * 90 + 8 * 156 + 255 = 2195
  EXPECT_MESSAGE(body, "keys.json: line 1, column 2195: an object with more than 256 members");
  EXPECT_EQ(body.error().code, ErrorCode::kLimit);
}

TEST(JsonLimits, TooManyValuesAreRefused) {
  const std::string text = "[" + Repeat("0,", kMaxJsonValues) + "0]";
  auto clip = ClipFromJson(text, "values.json");
  EXPECT_MESSAGE(clip, "values.json: line 1, column " + std::to_string(2 * kMaxJsonValues - 1) + ": more than 8000000 values");
}

// --- files: regular files of a bounded size (item 10) -------------------------------------------

TEST(ReadFileLimits, AFifoIsRefusedWithoutWaiting) {
  TempDir dir;
  const std::string fifo = dir.File("fifo.json");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  auto text = ReadFile(fifo);  // blocked forever before (no writer)
  EXPECT_MESSAGE(text, fifo + ": is a FIFO (named pipe), not a regular file");
  auto sequence = LoadSequenceFile(fifo);
  EXPECT_MESSAGE(sequence, "is a FIFO");
}

TEST(ReadFileLimits, DevicesAndFoldersAreRefused) {
  // --sequence /dev/zero grew to 4 GB before
  auto zero = LoadSequenceFile("/dev/zero");
  EXPECT_MESSAGE(zero, "/dev/zero: is a character device, not a regular file");
  TempDir dir;
  auto folder = ReadFile(dir.File(""));
  EXPECT_MESSAGE(folder, "is a folder, not a file");
  auto missing = ReadFile(dir.File("missing.json"));
  EXPECT_MESSAGE(missing, "missing.json: cannot be read (No such file or directory)");
}

TEST(ReadFileLimits, SizeLimitsPerKindOfFile) {
  TempDir dir;
  const std::string big = dir.Sparse("big.json", kMaxJsonFileBytes + 1);
  auto scene = LoadSceneFile(big);
  EXPECT_MESSAGE(scene, "big.json: 67108865 bytes (64.0 MiB), more than the 64 MiB imhap reads from a JSON file");
  EXPECT_EQ(scene.error().code, ErrorCode::kLimit);
  auto body = LoadBodyFile(big);
  EXPECT_MESSAGE(body, "more than the 64 MiB");
  // a character file's limit is larger
  const std::string at_limit = dir.Sparse("at_limit.bvh", kMaxJsonFileBytes + 1);
  auto read = ReadFile(at_limit, kMaxCharacterFileBytes, "a character file");
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_EQ(read->size(), kMaxJsonFileBytes + 1);
  const std::string huge = dir.Sparse("huge.bvh", kMaxCharacterFileBytes + 1);
  auto character = LoadCharacter(huge);
  EXPECT_MESSAGE(character, "huge.bvh: 268435457 bytes (256.0 MiB), more than the 256 MiB imhap reads from a character file");
  // a small regular file is read whole
  const std::string small = dir.Write("small.json", "{\"a\": 1}");
  auto text = ReadFile(small);
  ASSERT_TRUE(text);
  EXPECT_EQ(*text, "{\"a\": 1}");
}

TEST(ReadFileLimits, ByteCounts) {
  EXPECT_EQ(ByteCount(1), "1 byte");
  EXPECT_EQ(ByteCount(1000), "1000 bytes");
  EXPECT_EQ(ByteCount(64u << 20), "64 MiB");
  EXPECT_EQ(ByteCount(1536), "1536 bytes (1.5 KiB)");
  EXPECT_EQ(ByteCount(2048), "2 KiB");
  EXPECT_EQ(ByteCount(268566528), "268566528 bytes (256.1 MiB)");
  EXPECT_EQ(ByteCount(3ull << 30), "3 GiB");
  EXPECT_EQ(ByteCount((1ull << 30) + 1), "1073741825 bytes (1.0 GiB)");
}

TEST(JsonLimits, MappingFilesAreHeldToTheSameLimits) {
  TempDir dir;
  const std::string bvh = dir.Write("rig.bvh",
                                    "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition "
                                    "Zrotation Yrotation Xrotation\n End Site\n {\n  OFFSET 0 10 0\n }\n}\nMOTION\n"
                                    "Frames: 1\nFrame Time: 0.1\n0 0 0 0 0 0\n");
  CharacterReadOptions options;
  options.mapping_file = dir.Write("mapping.json", "{\"joints\": " + kDeep + "}");
  auto scan = ScanCharacter(bvh, options);
  EXPECT_MESSAGE(scan, "mapping.json: line 1, column 327: arrays and objects nested deeper than 64 levels");
}

// --- BVH (item 12) -------------------------------------------------------------------------------

const std::string kBvhHead =
    "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 0\n End Site\n {\n  OFFSET 0 10 0\n }\n}\nMOTION\n";

TEST(BvhLimits, AFileWithoutChannelsCannotClaimAFramePerByte) {
  // 0 channels: every frame is empty, so the file-size bound allowed a frame per byte (20 MB ->
  // 501 MB of empty frames)
  const std::string text = kBvhHead + "Frames: 1500000\nFrame Time: 0.01\n" + std::string(1500000, '\n');
  auto bvh = ParseBvh(text, "empty.bvh");
  EXPECT_MESSAGE(bvh, "empty.bvh:13: Frames: 1500000 is more than the 1000000 frames imhap reads");
  EXPECT_EQ(bvh.error().code, ErrorCode::kLimit);
  // and a few frames are still read
  auto few = ParseBvh(kBvhHead + "Frames: 3\nFrame Time: 0.01\n\n\n\n", "empty.bvh");
  ASSERT_TRUE(few) << few.error().message;
  EXPECT_EQ(few->frames.size(), 3u);
}

TEST(BvhLimits, FramesTimesChannelsAreBounded) {
  // 2700 joints of 6 channels (16 200 values a frame) for 1000 frames
  std::string text = "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Xrotation "
                     "Yrotation Zrotation\n";
  for (int j = 0; j < 2699; ++j) {
    text += " JOINT j" + std::to_string(j) + "\n {\n  OFFSET 0 1 0\n  CHANNELS 6 Xposition Yposition Zposition "
            "Xrotation Yrotation Zrotation\n  End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n";
  }
  text += "}\nMOTION\nFrames: 1000\nFrame Time: 0.01\n";
  text.resize(16200 * 1000 + 1000, ' ');  // as many bytes as the values need (not the values)
  auto bvh = ParseBvh(text, "wide.bvh");
  EXPECT_MESSAGE(bvh, "Frames: 1000 of 16200 channels is more than the 16000000 values imhap reads");
}

TEST(BvhLimits, JointsAreBounded) {
  std::string text = "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 0\n";
  for (int j = 0; j < 10000; ++j) text += " JOINT j" + std::to_string(j) + "\n {\n  OFFSET 0 1 0\n  CHANNELS 0\n }\n";
  text += "}\nMOTION\nFrames: 0\nFrame Time: 0.01\n";
  auto bvh = ParseBvh(text, "joints.bvh");
  // the 10 001st joint's CHANNELS line
  EXPECT_MESSAGE(bvh, "joints.bvh:" + std::to_string(5 + 5 * 9999 + 4) + ": more than 10000 joints");
}

// --- X3D (item 12) -------------------------------------------------------------------------------

// `joints` joints under the root, each rotated by one interpolator of `keys` keys shared by all
std::string SharedInterpolatorX3d(int joints, int keys) {
  std::string x = "<X3D profile='Immersive' version='4.0'>\n<Scene>\n<HAnimHumanoid DEF='h' name='h' version='2.0'>\n"
                  "<HAnimJoint DEF='r' name='humanoid_root' center='0 1 0' containerField='skeleton'>\n";
  for (int j = 0; j < joints; ++j) x += "<HAnimJoint DEF='j" + std::to_string(j) + "' name='j" + std::to_string(j) + "'/>\n";
  x += "</HAnimJoint>\n</HAnimHumanoid>\n<TimeSensor DEF='t' cycleInterval='1'/>\n<OrientationInterpolator DEF='i' key='";
  for (int k = 0; k < keys; ++k) x += std::to_string(double(k) / (keys - 1)).substr(0, 8) + " ";
  x += "' keyValue='";
  for (int k = 0; k < keys; ++k) x += k == keys - 1 ? "1 0 0 1.5 " : "1 0 0 0 ";
  x += "'/>\n<ROUTE fromNode='t' fromField='fraction_changed' toNode='i' toField='set_fraction'/>\n";
  for (int j = 0; j < joints; ++j) {
    x += "<ROUTE fromNode='i' fromField='value_changed' toNode='j" + std::to_string(j) + "' toField='set_rotation'/>\n";
  }
  return x + "</Scene>\n</X3D>\n";
}

TEST(X3dLimits, OneInterpolatorSharedByManyRoutesIsReadOnce) {
  // 2000 ROUTEs from one interpolator of 16 000 keys (about 500 KB): a copy of its keys per ROUTE
  // was 1.3 GB here (1.7 GB and 25 s for 21 000 keys); one shared copy is a few MB
  const std::string text = SharedInterpolatorX3d(2000, 16000);
  ASSERT_LT(text.size(), 550000u);
  const double before = PeakMiB();
  auto ex = ParseX3d(text, "shared.x3d");
  ASSERT_TRUE(ex) << ex.error().message;
  EXPECT_LT(PeakMiB() - before, 300.0);
  ASSERT_EQ(ex->rig.joints.size(), 2001u);
  ASSERT_GE(ex->frames.size(), 2u);
  // every joint follows the interpolator: identity at the start, 1.5 rad about x at the end
  const RigFrame& last = ex->frames.back();
  for (int j = 1; j <= 2000; j += 333) {
    EXPECT_NEAR(last.rotations[std::size_t(j)].angularDistance(Quat(Eigen::AngleAxisd(1.5, Vec3::UnitX()))), 0.0, 1e-9);
    EXPECT_NEAR(ex->frames.front().rotations[std::size_t(j)].angularDistance(Quat::Identity()), 0.0, 1e-9);
  }
}

TEST(X3dLimits, TooManyRoutesAreRefusedAtTheirPosition) {
  std::string x = "<X3D>\n<Scene>\n<HAnimHumanoid DEF='h' name='h'>\n<HAnimJoint DEF='r' name='humanoid_root'/>\n"
                  "</HAnimHumanoid>\n";
  x += Repeat("<ROUTE fromNode='r' fromField='a' toNode='r' toField='b'/>\n", kMaxX3dRoutes + 1);
  x += "</Scene>\n</X3D>\n";
  auto ex = ParseX3d(x, "routes.x3d");
  EXPECT_MESSAGE(ex, "routes.x3d:" + std::to_string(6 + kMaxX3dRoutes) + ":8: ROUTE fromNode: more than 100000 ROUTEs");
}

TEST(XmlLimits, TooManyElementsAreRefusedBeforeTheDomIsBuilt) {
  const std::string x = "<X3D>\n" + Repeat("<a/>\n", kMaxXmlNodes) + "</X3D>\n";
  auto ex = ParseX3d(x, "nodes.x3d");
  EXPECT_MESSAGE(ex, "nodes.x3d:1000001:1: more than 1000000 XML elements");
  EXPECT_EQ(ex.error().code, ErrorCode::kLimit);
  // Collada characters, the same
  TempDir dir;
  auto dae = LoadCharacter(dir.Write("nodes.dae", x));
  EXPECT_MESSAGE(dae, "nodes.dae:1000001:1: more than 1000000 XML elements");
  const std::string attributes = "<X3D>\n<a " + Repeat("b=\"\" ", 10) + "/>" + std::string(kMaxXmlAttributes, '=') + "</X3D>";
  auto eq = ParseX3d(attributes, "attributes.x3d");
  EXPECT_MESSAGE(eq, "attributes.x3d:2:");
  EXPECT_MESSAGE(eq, "more than 4000000 XML attributes");
}

// --- glTF (item 12) ------------------------------------------------------------------------------

TEST(GltfLimits, BuffersAreCheckedAgainstTheBudgetBeforeTheyAreRead) {
  // 255 bytes naming one 1 GiB file three times: tinygltf read it three times (3.2 GB)
  TempDir dir;
  dir.Sparse("big.bin", 1ull << 30);
  const std::string buffer = "{\"uri\":\"big.bin\",\"byteLength\":1073741824}";
  const std::string gltf = "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[" + buffer + "," + buffer + "," + buffer + "]}";
  ASSERT_LT(gltf.size(), 256u);
  const std::string path = dir.Write("three.gltf", gltf);
  const double before = PeakMiB();
  auto character = LoadCharacter(path);
  EXPECT_MESSAGE(character, "three.gltf: buffers[0].byteLength: 1073741824 bytes makes the buffer 1 GiB, more than the "
                            "256 MiB imhap reads for a glTF file");
  EXPECT_EQ(character.error().code, ErrorCode::kLimit);
  EXPECT_LT(PeakMiB() - before, 100.0);
}

TEST(GltfLimits, ManyBuffersNamingOneBinChunkAreRefused) {
  // a .glb whose BIN chunk of 128 KiB is named by 2100 buffers: tinygltf copies it for each
  const std::uint32_t bin = 128 * 1024;
  std::string json = "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[";
  for (int i = 0; i < 2100; ++i) json += (i ? ",{\"byteLength\":" : "{\"byteLength\":") + std::to_string(bin) + "}";
  json += "]}";
  while (json.size() % 4) json += ' ';
  auto u32 = [](std::uint32_t v) {
    std::string s(4, '\0');
    for (int i = 0; i < 4; ++i) s[std::size_t(i)] = char((v >> (8 * i)) & 0xff);
    return s;
  };
  const std::uint32_t length = 12 + 8 + std::uint32_t(json.size()) + 8 + bin;
  const std::string glb = "glTF" + u32(2) + u32(length) + u32(std::uint32_t(json.size())) + "JSON" + json + u32(bin) +
                          std::string("BIN\0", 4) + std::string(bin, '\0');
  auto character = ReadGltfCharacter(glb, "many.glb");
  // 2048 buffers of 128 KiB are 256 MiB: the 2049th is one too many
  EXPECT_MESSAGE(character, "many.glb: buffers[2048].byteLength: 131072 bytes makes buffers 0 to 2048 268566528 bytes (256.1 MiB), more than the 256 MiB");
}

// --- FBX (item 12) -------------------------------------------------------------------------------

std::string LE(std::uint64_t v, int bytes) {
  std::string s;
  for (int i = 0; i < bytes; ++i) s += char((v >> (8 * i)) & 0xff);
  return s;
}
std::string PS(std::string_view s) { return "S" + LE(s.size(), 4) + std::string(s); }
std::string PL(std::int64_t v) { return "L" + LE(std::uint64_t(v), 8); }
std::string PD(double v) { return "D" + LE(std::bit_cast<std::uint64_t>(v), 8); }

struct Rec {
  std::string name;
  std::vector<std::string> props;
  std::vector<Rec> children;
};

void Write(const Rec& r, std::string* out) {  // 32-bit records (7400)
  const std::size_t start = out->size();
  out->append(12, '\0');
  *out += char(r.name.size());
  *out += r.name;
  std::size_t bytes = 0;
  for (const std::string& p : r.props) *out += p, bytes += p.size();
  for (const Rec& c : r.children) Write(c, out);
  if (!r.children.empty() || r.props.empty()) out->append(13, '\0');
  out->replace(start, 4, LE(out->size(), 4));
  out->replace(start + 4, 4, LE(r.props.size(), 4));
  out->replace(start + 8, 4, LE(bytes, 4));
}

std::string Fbx(const std::vector<Rec>& top) {
  std::string out("Kaydara FBX Binary  \0\x1a\0", 23);
  out += LE(7400, 4);
  for (const Rec& r : top) Write(r, &out);
  out.append(13, '\0');
  return out;
}

Rec P(std::string_view name, std::vector<std::string> values) {
  Rec p{"P", {PS(name), PS("Vector3D"), PS(""), PS("A")}, {}};
  for (std::string& v : values) p.props.push_back(std::move(v));
  return p;
}

TEST(FbxLimits, ALargeTemplateIsIndexedOnce) {
  // K models x M template properties were K x M string comparisons (2.4 MB: 29 s); now each
  // model looks its defaults up in an index. The first P of a name counts, as before.
  std::vector<Rec> ps;
  for (int i = 0; i < 20000; ++i) ps.push_back(P("Unused" + std::to_string(i), {PD(0), PD(0), PD(0)}));
  ps.push_back(P("Lcl Translation", {PD(1), PD(2), PD(3)}));
  ps.push_back(P("Lcl Translation", {PD(7), PD(7), PD(7)}));
  Rec templ{"PropertyTemplate", {PS("FbxNode")}, {Rec{"Properties70", {}, ps}}};
  Rec definitions{"Definitions", {}, {Rec{"ObjectType", {PS("Model")}, {templ}}}};
  Rec objects{"Objects", {}, {}};
  Rec connections{"Connections", {}, {}};
  for (int m = 1; m <= 300; ++m) {
    objects.children.push_back(Rec{"Model", {PL(m), PS("m" + std::to_string(m) + std::string("\0\1Model", 7)), PS("LimbNode")},
                                   {Rec{"Properties70", {}, {}}}});
    if (m > 1) connections.children.push_back(Rec{"C", {PS("OO"), PL(m), PL(m - 1)}, {}});
  }
  auto c = ReadFbxCharacter(Fbx({definitions, objects, connections}), "template.fbx");
  ASSERT_TRUE(c) << c.error().message;
  ASSERT_EQ(c->rig.size(), 300);
  for (int j = 0; j < 300; j += 37) {
    const Vec3 t = c->rig.joints[std::size_t(j)].rest_translation;
    EXPECT_NEAR((t - Vec3(1, 2, 3)).norm(), 0.0, 1e-12) << j;
  }
}

TEST(FbxLimits, PropertiesAreCountedBeforeTheyAreRead) {
  // one record claiming 4 000 001 one-byte properties (8 MB): 80 bytes each in memory (320 MB)
  const std::uint64_t count = kMaxFbxProperties + 1;
  Rec r{"Many", {Repeat("C\1", count)}, {}};
  std::string bytes = Fbx({r});
  // Write() counted one property of 2 * count bytes: say count properties of 2 bytes
  bytes.replace(27 + 4, 4, LE(count, 4));
  auto doc = ParseFbx(bytes, "many.fbx");
  EXPECT_MESSAGE(doc, "many.fbx: byte 27: record 'Many': more than 4000000 properties in the file");
}

}  // namespace
}  // namespace imhap
