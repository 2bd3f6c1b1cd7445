// The web app's server (imhap/view/server.h): the API and the static files, over a real socket
// (httplib::Client against a WebServer on a free port in a thread) and in process (WebApp).

#include "imhap/view/server.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>


#include "imhap/core/body.h"
#include "imhap/io/bvh.h"
#include "imhap/io/clip_json.h"
#include "imhap/io/scene_json.h"
#include "imhap/io/sequence_json.h"
#include "imhap/motion/motion.h"
#include "imhap/motion/sequence.h"
#include "imhap/plan/planner.h"

// after Eigen (imhap headers): httplib.h brings <resolv.h>, whose _res macro breaks Eigen
#ifndef CPPHTTPLIB_OPENSSL_SUPPORT
#define CPPHTTPLIB_OPENSSL_SUPPORT 1
#endif
#ifndef CPPHTTPLIB_ZLIB_SUPPORT
#define CPPHTTPLIB_ZLIB_SUPPORT 1
#endif
#ifndef CPPHTTPLIB_BROTLI_SUPPORT
#define CPPHTTPLIB_BROTLI_SUPPORT 1
#endif
#include <httplib.h>

namespace imhap {
namespace {

using Json = nlohmann::json;

const std::string kSource = IMHAP_SOURCE_DIR;

ServeOptions WebOptions() {
  ServeOptions options;
  options.port = 0;
  options.web_dir = kSource + "/web";
  return options;
}

Skeleton AdultMale() { return *BuildSkeleton(*MakePresetBody("adult-male")); }

class ServerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ServeOptions options;
    options.port = 0;
    options.web_dir = kSource + "/web";
    server_ = std::make_unique<WebServer>(options);
    ASSERT_TRUE(server_->Bind());
    thread_ = std::thread([] { server_->Run(); });
  }
  static void TearDownTestSuite() {
    server_->Stop();
    if (thread_.joinable()) thread_.join();
    server_.reset();
  }
  static httplib::Client Client() {
    httplib::Client c("127.0.0.1", server_->port());
    c.set_url_encode(false);  // send paths exactly as written (%2e%2e stays encoded)
    c.set_read_timeout(60, 0);
    return c;
  }
  static httplib::Result Post(const std::string& path, const std::string& body) {
    return Client().Post(path.c_str(), body, "application/json");
  }
  static httplib::Result Get(const std::string& path) { return Client().Get(path.c_str()); }

  static std::unique_ptr<WebServer> server_;
  static std::thread thread_;
};
std::unique_ptr<WebServer> ServerTest::server_;
std::thread ServerTest::thread_;

// the frames' flat joint array as positions
std::vector<double> Joints(const Json& clip) { return clip["frames"]["joints"].get<std::vector<double>>(); }

double MaxJointDifference(const Json& response, const Clip& clip) {
  const std::vector<double> joints = Joints(response);
  EXPECT_EQ(joints.size(), clip.frames.size() * kJointCount * 3);
  double worst = 0.0;
  for (std::size_t f = 0; f < clip.frames.size() && (f + 1) * kJointCount * 3 <= joints.size(); ++f) {
    for (int j = 0; j < kJointCount; ++j) {
      for (int a = 0; a < 3; ++a) {
        worst = std::max(worst, std::abs(joints[(f * kJointCount + j) * 3 + a] - clip.frames[f].model.joint_positions[j][a]));
      }
    }
  }
  return worst;
}

// --- happy paths --------------------------------------------------------------------------------
TEST_F(ServerTest, BindsLoopbackByDefault) {
  EXPECT_EQ(ServeOptions{}.host, "127.0.0.1");
  EXPECT_EQ(server_->url().rfind("http://127.0.0.1:", 0), 0u) << server_->url();
  EXPECT_GT(server_->port(), 0);
}

TEST_F(ServerTest, MotionsAreTheLibrarySchema) {
  auto res = Get("/api/motions");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/json");
  const Json list = Json::parse(res->body);
  ASSERT_EQ(list.size(), Motions().size());
  for (std::size_t i = 0; i < Motions().size(); ++i) {
    const MotionInfo& m = Motions()[i];
    EXPECT_EQ(list[i]["name"], std::string(m.name));
    ASSERT_EQ(list[i]["parameters"].size(), m.params.size());
    for (std::size_t p = 0; p < m.params.size(); ++p) {
      const Json& jp = list[i]["parameters"][p];
      EXPECT_EQ(jp["name"], std::string(m.params[p].name));
      EXPECT_EQ(jp["unit"], std::string(m.params[p].unit));
      if (m.params[p].kind == ParamKind::kNumber || m.params[p].kind == ParamKind::kInteger) {
        EXPECT_EQ(jp["min"].get<double>(), m.params[p].min_value);
        EXPECT_EQ(jp["max"].get<double>(), m.params[p].max_value);
        if (std::isnan(m.params[p].default_value)) {
          EXPECT_TRUE(jp["default"].is_null()) << m.name << "." << m.params[p].name;  // auto: from the body
          EXPECT_NE(std::string(m.params[p].description).find("auto"), std::string::npos) << m.params[p].name;
        } else {
          EXPECT_EQ(jp["default"].get<double>(), m.params[p].default_value);
        }
      }
    }
  }
  EXPECT_EQ(list, Json::parse(MotionsSchemaJson(2)));
}

TEST_F(ServerTest, BodiesAreThePresets) {
  auto res = Get("/api/bodies");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  const Json list = Json::parse(res->body);
  ASSERT_EQ(list.size(), BodyPresets().size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    EXPECT_EQ(list[i]["name"], std::string(BodyPresets()[i].name));
    EXPECT_EQ(list[i]["stature"].get<double>(), BodyPresets()[i].stature);
  }
}

TEST_F(ServerTest, GenerateGivesTheLibrarysFrames) {
  for (const MotionInfo& m : Motions()) {
    auto res = Post("/api/generate", Json{{"motion", std::string(m.name)}, {"fps", 30}}.dump());
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 200) << m.name << ": " << res->body;
    const Json j = Json::parse(res->body);
    auto clip = GenerateMotion(m.name, AdultMale(), {}, GenerateOptions{30.0});
    ASSERT_TRUE(clip);
    EXPECT_EQ(j["frame_count"].get<std::size_t>(), clip->frames.size()) << m.name;
    EXPECT_EQ(j["frames"]["time"].size(), clip->frames.size());
    EXPECT_EQ(j["frames"]["com"].size(), clip->frames.size() * 3);
    EXPECT_EQ(j["frames"]["sites"].size(), clip->frames.size() * kSiteCount * 3);
    EXPECT_EQ(j["frames"]["contacts"].size(), clip->frames.size());
    EXPECT_EQ(j["keyframes"].size(), clip->keyframes.size());
    EXPECT_EQ(j["motions"].size(), clip->motions.size());
    EXPECT_EQ(j["skeleton"]["parents"].size(), std::size_t(kJointCount));
    EXPECT_LE(MaxJointDifference(j, *clip), 0.51e-4) << m.name;  // 4 decimals
    for (std::size_t f = 0; f < clip->frames.size(); ++f) {
      ASSERT_EQ(j["frames"]["contacts"][f].get<std::uint32_t>(), clip->frames[f].contacts);
      ASSERT_EQ(j["frames"]["phase"][f].get<int>(), clip->frames[f].phase);
    }
  }
}

TEST_F(ServerTest, AChangedParameterChangesTheFrames) {
  auto low = Post("/api/generate", R"({"motion": "squat", "parameters": {"hip_height": 0.40}})");
  auto high = Post("/api/generate", R"({"motion": "squat", "parameters": {"hip_height": "0.6"}})");
  ASSERT_TRUE(low && high);
  ASSERT_EQ(low->status, 200) << low->body;
  ASSERT_EQ(high->status, 200) << high->body;
  EXPECT_NE(low->body, high->body);
  const Json jl = Json::parse(low->body), jh = Json::parse(high->body);
  const std::vector<ParamSetting> set_low = {{"hip_height", "0.4"}}, set_high = {{"hip_height", "0.6"}};
  auto clip_low = GenerateMotion("squat", AdultMale(), set_low, {});
  auto clip_high = GenerateMotion("squat", AdultMale(), set_high, {});
  ASSERT_TRUE(clip_low && clip_high);
  EXPECT_LE(MaxJointDifference(jl, *clip_low), 0.51e-4);
  EXPECT_LE(MaxJointDifference(jh, *clip_high), 0.51e-4);
  // the root at the squat's bottom follows the hip height
  const std::size_t last_low = (jl["frame_count"].get<std::size_t>() - 1) * kJointCount * 3;
  const std::size_t last_high = (jh["frame_count"].get<std::size_t>() - 1) * kJointCount * 3;
  EXPECT_LT(jl["frames"]["joints"][last_low + 1].get<double>(), jh["frames"]["joints"][last_high + 1].get<double>());
  // the recorded parameter is the one asked for
  for (const Json& p : jl["motions"][0]["parameters"]) {
    if (p["name"] == "hip_height") {
      EXPECT_DOUBLE_EQ(p["value"].get<double>(), 0.4);
    }
  }
}

TEST_F(ServerTest, SequenceIsTheFig15Clip) {
  auto file = LoadSequenceFile(kSource + "/examples/fig15.json");
  ASSERT_TRUE(file);
  Json steps = Json::array();
  for (const SequenceStep& s : file->steps) {
    Json params = Json::object();
    for (const ParamSetting& p : s.settings) params[p.name] = std::stod(p.value);
    steps.push_back(Json{{"motion", s.motion}, {"parameters", params}});
  }
  auto res = Post("/api/generate", Json{{"sequence", steps}, {"body", "adult-male"}, {"fps", 60}}.dump());
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  auto clip = GenerateSequence(AdultMale(), file->steps, GenerateOptions{60.0}, file->options);
  ASSERT_TRUE(clip);
  const Json j = Json::parse(res->body);
  EXPECT_EQ(j["frame_count"].get<std::size_t>(), clip->frames.size());
  EXPECT_EQ(j["motions"].size(), file->steps.size());
  EXPECT_LE(MaxJointDifference(j, *clip), 0.51e-4);
  // deterministic: the same request gives the same bytes
  auto again = Post("/api/generate", Json{{"sequence", steps}, {"body", "adult-male"}, {"fps", 60}}.dump());
  ASSERT_TRUE(again);
  EXPECT_EQ(again->body, res->body);
}

TEST_F(ServerTest, InsertTransitionsBridgesPostures) {
  const std::string steps = R"([{"motion": "walk"}, {"motion": "crouch-walk"}])";
  auto rejected = Post("/api/generate", R"({"sequence": )" + steps + "}");
  ASSERT_TRUE(rejected);
  EXPECT_EQ(rejected->status, 422) << rejected->body;
  EXPECT_EQ(Json::parse(rejected->body)["step"].get<int>(), 1);
  auto bridged = Post("/api/generate", R"({"insert_transitions": true, "sequence": )" + steps + "}");
  ASSERT_TRUE(bridged);
  ASSERT_EQ(bridged->status, 200) << bridged->body;
  EXPECT_EQ(Json::parse(bridged->body)["motions"].size(), 3u);  // walk, squat (inserted), crouch-walk
}

TEST_F(ServerTest, PlanGivesThePlannersClip) {
  auto text = [] {
    auto scene = LoadSceneFile(kSource + "/examples/scenes/office.json");
    return scene ? SceneToJson(*scene) : std::string();
  }();
  ASSERT_FALSE(text.empty());
  auto res = Post("/api/plan", text);
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body.substr(0, 300);
  const Json j = Json::parse(res->body);
  auto scene = SceneFromJson(text, "scene", ".");
  ASSERT_TRUE(scene);
  auto plan = PlanScene(*scene, AdultMale());
  ASSERT_TRUE(plan);
  EXPECT_EQ(j["clip"]["frame_count"].get<std::size_t>(), plan->clip.frames.size());
  EXPECT_EQ(j["plan"]["motions"].size(), plan->motions.size());
  EXPECT_EQ(j["scene"]["obstacles"].size(), scene->obstacles.size());
  EXPECT_LE(MaxJointDifference(j["clip"], plan->clip), 0.51e-4);
}

TEST_F(ServerTest, ExportBytesParse) {
  const std::string request = R"({"motion": "walk", "parameters": {"steps": 2}, "fps": 30})";
  const std::vector<ParamSetting> settings = {{"steps", "2"}};
  auto clip = GenerateMotion("walk", AdultMale(), settings, GenerateOptions{30.0});
  ASSERT_TRUE(clip);

  auto bvh = Post("/api/export?format=bvh", request);
  ASSERT_TRUE(bvh);
  ASSERT_EQ(bvh->status, 200) << bvh->body;
  EXPECT_EQ(bvh->get_header_value("Content-Disposition"), "attachment; filename=\"walk.bvh\"");
  auto parsed = ParseBvh(bvh->body, "export.bvh");
  ASSERT_TRUE(parsed) << parsed.error().message;
  EXPECT_EQ(parsed->frames.size(), clip->frames.size());

  auto json = Post("/api/export?format=json", request);
  ASSERT_TRUE(json);
  ASSERT_EQ(json->status, 200);
  auto back = ClipFromJson(json->body, "export.json");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->frames.size(), clip->frames.size());

  auto glb = Post("/api/export?format=glb", request);
  ASSERT_TRUE(glb);
  ASSERT_EQ(glb->status, 200);
  EXPECT_EQ(glb->get_header_value("Content-Type"), "model/gltf-binary");
  const std::string& b = glb->body;
  ASSERT_GE(b.size(), 20u);
  EXPECT_EQ(b.substr(0, 4), "glTF");
  std::uint32_t version = 0, length = 0, chunk_length = 0, chunk_type = 0;
  std::memcpy(&version, b.data() + 4, 4);
  std::memcpy(&length, b.data() + 8, 4);
  std::memcpy(&chunk_length, b.data() + 12, 4);
  std::memcpy(&chunk_type, b.data() + 16, 4);
  EXPECT_EQ(version, 2u);
  EXPECT_EQ(length, b.size());
  EXPECT_EQ(chunk_type, 0x4E4F534Au);  // "JSON"
  ASSERT_LE(20u + chunk_length, b.size());
  const Json gltf = Json::parse(b.substr(20, chunk_length));
  EXPECT_EQ(gltf["asset"]["version"], "2.0");
  EXPECT_FALSE(gltf["animations"].empty());

  auto bad = Post("/api/export?format=obj", request);
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  EXPECT_EQ(Json::parse(bad->body)["field"], "format");
}

TEST_F(ServerTest, StaticFilesAndThree) {
  auto index = Get("/");
  ASSERT_TRUE(index);
  EXPECT_EQ(index->status, 200);
  EXPECT_NE(index->body.find("<html"), std::string::npos);
  EXPECT_EQ(index->get_header_value("Content-Type"), "text/html; charset=utf-8");
  auto js = Get("/src/app.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->status, 200);
  EXPECT_EQ(js->get_header_value("Content-Type"), "text/javascript; charset=utf-8");
  if (!std::filesystem::exists(kSource + "/web/node_modules/three/build/three.module.js")) {
    GTEST_SKIP() << "web/node_modules/three is not installed (npm ci --prefix web)";
  }
  auto three = Get("/vendor/three/build/three.module.js");
  ASSERT_TRUE(three);
  EXPECT_EQ(three->status, 200);
  auto orbit = Get("/vendor/three/examples/jsm/controls/OrbitControls.js");
  ASSERT_TRUE(orbit);
  EXPECT_EQ(orbit->status, 200);
  // the rest of node_modules and the test folder are not served
  for (const char* path : {"/vendor/three/package.json", "/package.json", "/tests/e2e.mjs", "/node_modules/three/build/three.module.js"}) {
    auto r = Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 404) << path;
  }
}

// --- errors -------------------------------------------------------------------------------------
struct BadRequest {
  const char* body;
  int status;
  const char* field;
  const char* message_part;  // a piece of the library's message
};

TEST_F(ServerTest, BadRequestsGet4xxWithTheField) {
  const std::vector<ParamSetting> out_of_range = {{"chair_height", "2"}};
  auto library = GenerateMotion("stand-up", AdultMale(), out_of_range, {});
  ASSERT_FALSE(library);
  const BadRequest cases[] = {
      {"{\"motion\": \"squat\"", 400, "", "not valid JSON"},
      {"[1, 2, 3]", 400, "", "must be a JSON object"},
      {"", 400, "", "not valid JSON"},
      {"{\"motion\": 5}", 400, "motion", "must be a string"},
      {"{\"motion\": \"moonwalk\"}", 400, "motion", "unknown motion 'moonwalk'"},
      {"{\"motion\": \"squat\", \"parameters\": [1]}", 400, "parameters", "must be an object"},
      {"{\"motion\": \"squat\", \"parameters\": {\"hip_height\": [0.4]}}", 400, "parameters.hip_height", "must be a number or a string"},
      {"{\"motion\": \"squat\", \"parameters\": {\"hip_height\": \"low\"}}", 400, "parameters.hip_height", "is not a number"},
      {"{\"motion\": \"stand-up\", \"parameters\": {\"height\": 1}}", 400, "parameters.height", "has no parameter 'height'"},
      {"{\"motion\": \"stand-up\", \"parameters\": {\"chair_height\": 2}}", 400, "parameters.chair_height", library.error().message.c_str()},
      {"{\"motion\": \"walk\", \"parameters\": {\"steps\": 1.5}}", 400, "parameters.steps", "not a whole number"},
      {"{\"motion\": \"walk\", \"parameters\": {\"step_length\": 1.4}}", 422, "parameters.step_length", "cannot reach"},
      {"{\"motion\": \"squat\", \"fps\": 0}", 400, "fps", "outside [1, 1000]"},
      {"{\"motion\": \"squat\", \"fps\": \"60\"}", 400, "fps", "must be a number"},
      {"{\"motion\": \"squat\", \"body\": \"giant\"}", 400, "body", "giant"},
      {"{\"motion\": \"squat\", \"body\": \"/etc/passwd\"}", 400, "body", "not a file"},
      {"{\"motion\": \"squat\", \"body\": 3}", 400, "body", "preset name or a body object"},
      {"{\"motion\": \"squat\", \"colour\": \"red\"}", 400, "colour", "unknown key"},
      {"{\"sequence\": []}", 400, "sequence", "empty"},
      {"{\"sequence\": {}}", 400, "sequence", "must be an array"},
      {"{\"sequence\": [3]}", 400, "sequence[0]", "must be an object"},
      {"{\"sequence\": [{\"motion\": \"squat\"}, {\"motion\": \"rise\", \"parameters\": {\"hip_height\": -1}}]}", 400,
       "sequence[1].parameters.hip_height", "hip_height"},
      {"{\"motion\": \"squat\", \"sequence\": []}", 400, "sequence", "either motion"},
  };
  for (const BadRequest& c : cases) {
    auto res = Post("/api/generate", c.body);
    ASSERT_TRUE(res) << c.body;
    EXPECT_EQ(res->status, c.status) << c.body << " -> " << res->body;
    const Json j = Json::parse(res->body, nullptr, false);
    ASSERT_TRUE(j.is_object()) << res->body;
    EXPECT_EQ(j["field"], c.field) << c.body << " -> " << res->body;
    EXPECT_NE(j["error"].get<std::string>().find(c.message_part), std::string::npos) << c.body << " -> " << res->body;
  }
  // the scene's own errors
  auto scene = Post("/api/plan", R"({"goal": {"position": [1, 1]}, "obstacles": 3})");
  ASSERT_TRUE(scene);
  EXPECT_EQ(scene->status, 400) << scene->body;
  EXPECT_NE(Json::parse(scene->body)["error"].get<std::string>().find("obstacles"), std::string::npos) << scene->body;
  auto scene_file = Post("/api/plan", R"({"body": "../secret.json", "goal": {"position": [1, 1]}})");
  ASSERT_TRUE(scene_file);
  EXPECT_EQ(scene_file->status, 400) << scene_file->body;
}

TEST_F(ServerTest, HugeAndDeepBodiesAreRejected) {
  const std::string huge = "{\"motion\": \"squat\", \"pad\": \"" + std::string(2u << 20, 'x') + "\"}";
  auto res = Post("/api/generate", huge);
  ASSERT_TRUE(res) << httplib::to_string(res.error());
  EXPECT_EQ(res->status, 413);
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  auto nested = Post("/api/generate", deep);
  ASSERT_TRUE(nested);
  EXPECT_EQ(nested->status, 400);
  // an object of 90 000 members (under 1 MB) is refused before ordered_json's linear lookups
  std::string wide = "{";
  for (int i = 0; i < 90000; ++i) wide += (i ? ",\"k" : "\"k") + std::to_string(i) + "\":0";
  wide += "}";
  auto members = Post("/api/generate", wide);
  ASSERT_TRUE(members);
  EXPECT_EQ(members->status, 400);
  EXPECT_NE(members->body.find("members"), std::string::npos) << members->body;
  // and in process
  WebApp app(ServeOptions{});
  WebRequest r;
  r.method = "POST";
  r.path = "/api/generate";
  r.body = huge;
  EXPECT_EQ(app.Handle(r).status, 413);
}

TEST_F(ServerTest, UnknownRoutesAndWrongMethods) {
  struct Case {
    const char* method;
    const char* path;
    int status;
  };
  const Case cases[] = {
      {"GET", "/api/nothing", 404},    {"GET", "/nothing.html", 404},     {"GET", "/src/nothing.js", 404},
      {"GET", "/api/generate", 405},   {"POST", "/api/motions", 405},     {"DELETE", "/api/plan", 405},
      {"PUT", "/index.html", 405},     {"POST", "/", 405},                {"PATCH", "/api/export", 405},
  };
  for (const Case& c : cases) {
    httplib::Client client = Client();
    httplib::Result res = std::string(c.method) == "GET"      ? client.Get(c.path)
                          : std::string(c.method) == "POST"   ? client.Post(c.path, "{}", "application/json")
                          : std::string(c.method) == "PUT"    ? client.Put(c.path, "{}", "application/json")
                          : std::string(c.method) == "PATCH"  ? client.Patch(c.path, "{}", "application/json")
                                                               : client.Delete(c.path);
    ASSERT_TRUE(res) << c.method << " " << c.path;
    EXPECT_EQ(res->status, c.status) << c.method << " " << c.path << " -> " << res->body;
    EXPECT_TRUE(Json::parse(res->body, nullptr, false).contains("error")) << res->body;
    if (c.status == 405) {
      EXPECT_FALSE(res->get_header_value("Allow").empty());
    }
  }
}

TEST_F(ServerTest, PathTraversalNeverLeavesTheWebFolder) {
  const char* paths[] = {"/../CMakeLists.txt",
                         "/src/../../CMakeLists.txt",
                         "/%2e%2e/CMakeLists.txt",
                         "/%2e%2e/%2e%2e/%2e%2e/etc/passwd",
                         "/src/%2e%2e/%2e%2e/CMakeLists.txt",
                         "/src/..%2f..%2fCMakeLists.txt",
                         "/src/%2E%2E%2F%2E%2E%2FCMakeLists.txt",
                         "//etc/passwd",
                         "/src//etc/passwd",
                         "/vendor/three/build/../../../package.json",
                         "/vendor/three/build/%2e%2e/package.json",
                         "/src/..\\..\\CMakeLists.txt",
                         "/src/%00.js",
                         "/css/./../package.json"};
  for (const char* path : paths) {
    auto res = Get(path);
    ASSERT_TRUE(res) << path;
    EXPECT_GE(res->status, 400) << path;
    EXPECT_LT(res->status, 500) << path;
    EXPECT_EQ(res->body.find("cmake_minimum_required"), std::string::npos) << path;
    EXPECT_EQ(res->body.find("root:"), std::string::npos) << path;
    EXPECT_EQ(res->body.find("\"devDependencies\""), std::string::npos) << path;
  }
  // in process, with the paths already decoded
  WebApp app(WebOptions());
  for (const char* path : {"/../CMakeLists.txt", "/src/../../CMakeLists.txt", "/etc/passwd", "//etc/passwd",
                           "/src/../package.json", "/vendor/three/build/../../../../CMakeLists.txt", ""}) {
    const WebResponse r = app.Handle(WebRequest{"GET", path, {}, {}});
    EXPECT_TRUE(r.status == 400 || r.status == 404 || (std::string(path).empty() && r.status == 200)) << path << " " << r.status;
    EXPECT_EQ(r.body.find("cmake_minimum_required"), std::string::npos) << path;
  }
  // and the server still answers
  auto alive = Get("/api/bodies");
  ASSERT_TRUE(alive);
  EXPECT_EQ(alive->status, 200);
}

TEST_F(ServerTest, InProcessMatchesTheSocket) {
  WebApp app(WebOptions());
  const std::string body = R"({"motion": "turn", "parameters": {"angle": -90}})";
  const WebResponse direct = app.Handle(WebRequest{"POST", "/api/generate", {}, body});
  auto res = Post("/api/generate", body);
  ASSERT_TRUE(res);
  EXPECT_EQ(direct.status, 200);
  EXPECT_EQ(direct.body, res->body);
}

TEST(WebServerTest, BindFailsOnABadAddress) {
  ServeOptions options;
  options.host = "203.0.113.7";  // TEST-NET-3: not an address of this machine
  options.port = 0;
  WebServer server(options);
  Status bound = server.Bind();
  ASSERT_FALSE(bound);
  EXPECT_NE(bound.error().message.find("203.0.113.7"), std::string::npos);
  server.Run();  // returns at once: not bound
  options.host = "127.0.0.1";
  options.port = 70000;
  EXPECT_FALSE(WebServer(options).Bind());
}

TEST(WebServerTest, ServeNeedsTheWebFolder) {
  ServeOptions options;
  options.port = 0;
  options.web_dir = kSource + "/examples";
  bool ready = false;
  Status served = Serve(options, [&](const std::string&) { ready = true; });
  ASSERT_FALSE(served);
  EXPECT_FALSE(ready);
  EXPECT_NE(served.error().message.find("index.html"), std::string::npos);
}

}  // namespace
}  // namespace imhap
