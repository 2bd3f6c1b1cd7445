// The imhap command: list bodies and motions, generate clips, plan them through scenes, check
// them, run the demo.
//
// Exit codes: 0 success, 1 a quality check failed (imhap check), 2 bad input or a failed write.

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <new>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "imhap/core/body.h"
#include "imhap/core/format.h"
#include "imhap/core/quality.h"
#include "imhap/io/atomic_file.h"
#include "imhap/io/body_json.h"
#include "imhap/io/bvh.h"
#include "imhap/io/character.h"
#include "imhap/io/clip_file.h"
#include "imhap/io/clip_json.h"
#include "imhap/io/plan_json.h"
#include "imhap/io/scene_json.h"
#include "imhap/io/sequence_json.h"
#include "imhap/motion/motion.h"
#include "imhap/motion/sequence.h"
#include "imhap/plan/planner.h"
#include "imhap/scene/collision.h"
#include "imhap/scene/random_scene.h"
#include "imhap/view/render.h"
#include "imhap/view/server.h"

namespace {

using Json = nlohmann::ordered_json;
using namespace imhap;

constexpr int kExitCheckFailed = 1;
constexpr int kExitBadInput = 2;

int Fail(const std::string& message) {
  std::fprintf(stderr, "imhap: error: %s\n", message.c_str());
  return kExitBadInput;
}

bool EndsWith(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// options shared by commands that build a body
struct BodyOptions {
  std::string body = "adult-male";
  std::optional<double> stature;
  std::optional<double> mass;
};

void AddBodyOptions(CLI::App* app, BodyOptions* options) {
  app->add_option("--body", options->body, "body preset name or body file (.json)")->capture_default_str();
  app->add_option("--stature", options->stature, "stature in metres (rescales the body)");
  app->add_option("--mass", options->mass, "body mass in kilograms (rescales the segment masses)");
}

// builds the skeleton from a preset or file, --stature/--mass, and body.* settings
Expected<Skeleton> ResolveBody(const BodyOptions& options, const std::vector<ParamSetting>& body_settings,
                               const std::optional<BodyDescription>& inline_body = std::nullopt) {
  Expected<BodyDescription> body = MakeError(ErrorCode::kNotFound, "");
  const bool is_file = EndsWith(options.body, ".json") || options.body.find('/') != std::string::npos;
  if (inline_body) {
    body = *inline_body;
    Status scaled = ScaleBody(&*body, options.stature, options.mass);
    if (!scaled) return scaled.error();
  } else if (is_file) {
    body = LoadBodyFile(options.body);
    if (!body) return body.error();
    Status scaled = ScaleBody(&*body, options.stature, options.mass);
    if (!scaled) return scaled.error();
  } else {
    body = MakePresetBody(options.body, options.stature, options.mass);
    if (!body) return body.error();
  }
  for (const ParamSetting& s : body_settings) {
    const std::string key = s.name.substr(5);  // after "body."
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(s.value.c_str(), &end);
    if (s.value.empty() || end != s.value.c_str() + s.value.size() || errno == ERANGE || !std::isfinite(value)) {
      return MakeError(ErrorCode::kInvalidArgument, s.name + " = '" + s.value + "' is not a number (" +
                                                        (EndsWith(s.name, ".mass") ? "kg" : "m") + ")");
    }
    Status status = SetBodyValue(&*body, key, value);
    if (!status) return status.error();
  }
  auto skeleton = BuildSkeleton(*body);
  if (!skeleton && is_file) return MakeError(skeleton.error().code, options.body + ": " + skeleton.error().message);
  return skeleton;
}

// splits --set values into body.* and motion settings
Expected<std::pair<std::vector<ParamSetting>, std::vector<ParamSetting>>> SplitSettings(
    const std::vector<std::string>& sets) {
  std::vector<ParamSetting> body, motion;
  for (const std::string& text : sets) {
    auto setting = ParseSetting(text);
    if (!setting) return setting.error();
    (setting->name.rfind("body.", 0) == 0 ? body : motion).push_back(*setting);
  }
  return std::pair{body, motion};
}

Expected<BvhUnits> ParseBvhUnits(const std::string& text) {
  if (text == "cm") return BvhUnits::kCentimetres;
  if (text == "m") return BvhUnits::kMetres;
  return MakeError(ErrorCode::kInvalidArgument, "--bvh-units " + text + ": expected cm or m");
}

Expected<HAnimVersion> ParseHAnimVersion(const std::string& text) {
  if (text == "2.0") return HAnimVersion::k20;
  if (text == "1.1") return HAnimVersion::k11;
  return MakeError(ErrorCode::kInvalidArgument, "--hanim-version " + text + ": expected 2.0 or 1.1");
}

// options shared by commands that write clips
struct WriteArgs {
  std::vector<std::string> outputs;
  std::string bvh_units = "cm";
  std::string root_motion = "hips";
  std::string hanim_version = "2.0";
};

void AddWriteOptions(CLI::App* app, WriteArgs* args, bool required) {
  CLI::Option* o = app->add_option("-o,--output", args->outputs,
                                   "output file: .json .bvh .glb .gltf .fbx .dae .x3d (repeat -o for more)")
                       ->expected(1)
                       ->allow_extra_args(false)
                       ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  if (required) o->required();
  app->add_option("--bvh-units", args->bvh_units, "BVH length unit: cm or m")->capture_default_str();
  app->add_option("--root-motion", args->root_motion,
                  "where the travel goes: hips, ground (a root bone under the hips) or in-place")
      ->capture_default_str();
  app->add_option("--hanim-version", args->hanim_version, "X3D H-Anim joint names: 2.0 or 1.1")->capture_default_str();
}

// options of commands that move their motion onto a character from a file
struct CharacterArgs {
  std::string file;
  std::string mapping;
  std::string units;
};

void AddCharacterOptions(CLI::App* app, CharacterArgs* args) {
  app->add_option("--character", args->file,
                  "generate for this character's proportions and write onto its own skeleton (.bvh .glb .gltf .fbx "
                  ".dae .x3d)");
  app->add_option("--character-map", args->mapping, "JSON file naming the character's H-Anim joints (docs/characters.md)");
  app->add_option("--character-units", args->units,
                  "the character file's length unit: m, cm, mm, in, or metres per unit (default: from the file)");
}

Expected<CharacterReadOptions> ResolveCharacterOptions(const CharacterArgs& args, const BodyOptions& body) {
  CharacterReadOptions options;
  options.mapping_file = args.mapping;
  options.mass = body.mass;
  if (!args.units.empty()) {
    const std::string& u = args.units;
    if (u == "m") options.metres_per_unit = 1.0;
    else if (u == "cm") options.metres_per_unit = 0.01;
    else if (u == "mm") options.metres_per_unit = 0.001;
    else if (u == "in") options.metres_per_unit = 0.0254;
    else {
      char* end = nullptr;
      const double v = std::strtod(u.c_str(), &end);
      if (end != u.c_str() + u.size() || !(v > 0.0) || !std::isfinite(v)) {
        return MakeError(ErrorCode::kInvalidArgument,
                         "--character-units " + u + ": expected m, cm, mm, in or a positive number of metres per unit");
      }
      options.metres_per_unit = v;
    }
  }
  if ((!args.mapping.empty() || !args.units.empty()) && args.file.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "--character-map and --character-units need --character FILE");
  }
  return options;
}

// checks every output's format and the write options before anything is generated
Expected<ClipWriteOptions> ResolveWriteOptions(const WriteArgs& args) {
  for (const std::string& output : args.outputs) {
    if (auto format = ClipFormatOf(output); !format) return format.error();
  }
  ClipWriteOptions options;
  auto units = ParseBvhUnits(args.bvh_units);
  if (!units) return units.error();
  options.bvh_units = *units;
  auto root = ParseRootMotion(args.root_motion);
  if (!root) {
    return MakeError(root.error().code, "--root-motion " + args.root_motion + ": expected hips, ground or in-place");
  }
  options.root_motion = *root;
  auto version = ParseHAnimVersion(args.hanim_version);
  if (!version) return version.error();
  options.hanim_version = *version;
  return options;
}

// serialises everything first, then writes each file to a temporary and renames it; a write that
// fails takes back the ones before it
Status WriteFiles(const std::vector<std::pair<std::string, std::string>>& files) {
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (Status written = WriteFileAtomically(files[i].first, files[i].second); !written) {
      for (std::size_t k = 0; k < i; ++k) std::filesystem::remove(files[k].first);
      return written;
    }
  }
  return Status::Ok();
}

Status WriteClips(const Clip& clip, const std::vector<std::string>& outputs, const ClipWriteOptions& options) {
  std::vector<std::pair<std::string, std::string>> files;
  for (const std::string& output : outputs) {
    auto bytes = SerializeClip(clip, *ClipFormatOf(output), options);
    if (!bytes) return MakeError(bytes.error().code, output + ": " + bytes.error().message);
    files.emplace_back(output, std::move(*bytes));
  }
  return WriteFiles(files);
}

Status WriteClip(const Clip& clip, const std::string& path, BvhUnits units) {
  auto format = ClipFormatOf(path);
  if (!format) return format.error();
  ClipWriteOptions options;
  options.bvh_units = units;
  return WriteClips(clip, {path}, options);
}

// the clip moved onto the character, in every output (JSON: the clip itself, on the measured body)
Status WriteCharacterClips(const Clip& clip, const Character& character, const std::vector<std::string>& outputs,
                           const ClipWriteOptions& options) {
  auto retargeted = RetargetClip(clip, character, options.root_motion);
  if (!retargeted) return retargeted.error();
  std::vector<std::pair<std::string, std::string>> files;
  for (const std::string& output : outputs) {
    const ClipFormat format = *ClipFormatOf(output);
    auto bytes = format == ClipFormat::kJson ? Expected<std::string>(ClipToJson(clip))
                                             : SerializeCharacterClip(character, *retargeted, format, options);
    if (!bytes) return MakeError(bytes.error().code, output + ": " + bytes.error().message);
    files.emplace_back(output, std::move(*bytes));
  }
  return WriteFiles(files);
}

// --- bodies ---------------------------------------------------------------------------------
int RunBodies(bool json) {
  Json list = Json::array();
  for (const BodyPreset& p : BodyPresets()) {
    list.push_back(Json{{"name", p.name}, {"stature", p.stature}, {"mass", p.mass},
                        {"mass_table", p.mass_table}, {"description", p.description}});
  }
  if (json) {
    std::printf("%s\n", list.dump(2).c_str());
    return 0;
  }
  std::printf("%-14s %8s %8s  %s\n", "body", "stature", "mass", "description");
  for (const BodyPreset& p : BodyPresets()) {
    std::printf("%-14s %6.2f m %5.1f kg  %s (%s)\n", std::string(p.name).c_str(), p.stature, p.mass,
                std::string(p.description).c_str(), std::string(p.mass_table).c_str());
  }
  return 0;
}

// --- motions --------------------------------------------------------------------------------
// (the schema comes from the library: the web app's /api/motions serves the same)
int RunMotions(bool json) {
  if (json) {
    std::printf("%s\n", MotionsSchemaJson(2).c_str());
    return 0;
  }
  for (const MotionInfo& m : Motions()) {
    std::printf("%s: %s\n  keyframes: %s\n", std::string(m.name).c_str(), std::string(m.summary).c_str(),
                std::string(m.keyframes).c_str());
    for (const ParamSpec& p : m.params) {
      std::printf("  %-18s default %-8s %-28s %s\n", std::string(p.name).c_str(),
                  FormatParamValue(p, p.default_value).c_str(), DescribeRange(p).c_str(),
                  std::string(p.description).c_str());
    }
  }
  return 0;
}

// --- generate -------------------------------------------------------------------------------
struct GenerateArgs {
  std::string motion;
  std::string sequence;  // a sequence file instead of one motion
  bool fps_given = false;
  bool body_given = false;
  std::vector<std::string> sets;
  double fps = 60.0;
  WriteArgs write;
  BodyOptions body;
  CharacterArgs character;
};

int RunGenerate(const GenerateArgs& args) {
  auto write_options = ResolveWriteOptions(args.write);
  if (!write_options) return Fail(write_options.error().message);
  if (args.motion.empty() == args.sequence.empty()) {
    return Fail("generate takes a motion name or --sequence FILE (one of them)");
  }
  auto split = SplitSettings(args.sets);
  if (!split) return Fail(split.error().message);
  // a sequence file brings its body and frame rate; the command line overrides them
  std::optional<SequenceFile> sequence;
  BodyOptions body = args.body;
  GenerateOptions options{args.fps};
  if (!args.sequence.empty()) {
    auto file = LoadSequenceFile(args.sequence);
    if (!file) return Fail(file.error().message);
    if (!split->second.empty()) {
      return Fail("--set " + split->second.front().name + ": with --sequence, set motion parameters in the sequence file");
    }
    sequence = std::move(*file);
    if (!args.body_given) body.body = sequence->body;
    if (!args.fps_given && sequence->fps) options.fps = *sequence->fps;
  }
  auto character_options = ResolveCharacterOptions(args.character, body);
  if (!character_options) return Fail(character_options.error().message);
  std::optional<Character> character;
  Expected<Skeleton> skeleton = MakeError(ErrorCode::kNotFound, "");
  if (!args.character.file.empty()) {
    if (args.body_given || args.body.stature || !split->first.empty()) {
      return Fail("--character " + args.character.file +
                  ": the body is measured from the character (leave out --body, --stature and body.* settings)");
    }
    auto loaded = LoadCharacter(args.character.file, *character_options);
    if (!loaded) return Fail(loaded.error().message);
    character = std::move(*loaded);
    skeleton = character->skeleton;
  } else {
    skeleton = ResolveBody(body, split->first, sequence && !args.body_given ? sequence->inline_body : std::nullopt);
  }
  if (!skeleton) return Fail(skeleton.error().message);
  const auto start = std::chrono::steady_clock::now();
  auto clip = sequence ? GenerateSequence(*skeleton, sequence->steps, options, sequence->options)
                       : GenerateMotion(args.motion, *skeleton, split->second, options);
  const double micros = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  if (!clip) return Fail(clip.error().message);
  Status written = character ? WriteCharacterClips(*clip, *character, args.write.outputs, *write_options)
                             : WriteClips(*clip, args.write.outputs, *write_options);
  if (!written) return Fail(written.error().message);
  std::string what = sequence ? std::to_string(clip->motions.size()) + " motions" : args.motion;
  for (const std::string& output : args.write.outputs) {
    std::printf("wrote %s: %s, %zu frames, %.3f s at %g fps, generated in %.0f us\n", output.c_str(), what.c_str(),
                clip->frames.size(), clip->duration(), clip->fps, micros);
  }
  for (const MotionRecord& m : clip->motions) {
    for (const std::string& note : m.notes) std::printf("note: %s: %s\n", m.motion.c_str(), note.c_str());
  }
  return 0;
}

// --- check ----------------------------------------------------------------------------------
Json ReportJson(const std::string& file, const QualityReport& r, const QualityThresholds& t) {
  Json j;
  j["file"] = file;
  j["passed"] = r.passed();
  j["frames"] = r.frame_count;
  j["foot_skate_mm"] = Json{{"max", r.max_skate_mm}, {"site", r.skate_site}, {"frame", r.skate_frame}, {"limit", t.skate_mm}};
  j["floor_penetration_mm"] = Json{{"max", r.max_penetration_mm}, {"point", r.penetration_point},
                                   {"frame", r.penetration_frame}, {"limit", t.penetration_mm}};
  j["bone_length_drift_m"] = Json{{"max", r.max_bone_drift_m}, {"point", r.bone_drift_joint}, {"limit", t.bone_drift_m}};
  j["consistency_m"] = Json{{"positions_vs_rotations", r.max_fk_error_m}, {"point", r.fk_error_point},
                            {"frame", r.fk_error_frame}, {"com_vs_masses", r.max_com_error_m},
                            {"com_frame", r.com_error_frame}, {"limit", t.consistency_m}};
  j["com_outside_support_mm"] = Json{{"max", r.max_com_outside_mm}, {"frame", r.com_outside_frame},
                                     {"quasi_static_frames", r.quasi_static_frames}, {"limit", t.com_outside_mm}};
  Json rom = Json::array();
  for (const RomViolation& v : r.rom_violations) {
    rom.push_back(Json{{"joint", v.joint}, {"movement", v.movement}, {"frame", v.frame}, {"angle_deg", v.angle_degrees},
                       {"min_deg", v.min_degrees}, {"max_deg", v.max_degrees}});
  }
  j["rom_violations"] = rom;
  Json targets = Json::array();
  for (const ComTargetResult& c : r.com_targets) {
    targets.push_back(Json{{"motion", c.motion}, {"keyframe", c.keyframe}, {"frame", c.frame},
                           {"distance_mm", c.distance_mm}, {"target", c.description}, {"limit", t.com_target_mm}});
  }
  j["com_targets"] = targets;
  // dynamic balance: the zero-moment point against the support, per motion (docs/quality-check.md)
  Json zmp = Json::array();
  for (const ZmpMotionResult& z : r.zmp) {
    zmp.push_back(Json{{"motion", z.motion}, {"first_frame", z.first_frame}, {"last_frame", z.last_frame},
                       {"dynamic", z.dynamic}, {"max", z.max_outside_mm}, {"frame", z.frame},
                       {"checked_frames", z.checked_frames}, {"frames_over_limit", z.over_limit_frames},
                       {"unsupported_frames", z.unsupported_frames}, {"undefined_frames", z.undefined_frames}});
  }
  j["zmp_outside_support_mm"] = Json{{"max", r.max_zmp_outside_mm}, {"frame", r.zmp_outside_frame},
                                     {"dynamic_frames", r.dynamic_frames}, {"limit", t.zmp_outside_mm},
                                     {"motions", zmp}};
  j["failures"] = r.failures;
  return j;
}

Json CollisionJson(const std::string& scene_file, const CollisionReport& r, double margin) {
  Json j;
  j["scene"] = scene_file;
  j["min_distance_m"] = std::isfinite(r.min_distance) ? Json(r.min_distance) : Json(nullptr);
  j["frame"] = r.frame;
  j["segment"] = r.segment;
  j["object"] = r.object;
  j["margin_m"] = margin;
  j["frames_below_margin"] = r.frames_below_margin;
  j["first_frame_below_margin"] = r.first_frame_below_margin;
  return j;
}

struct CheckArgs {
  std::string file;
  std::string scene;
  std::optional<double> margin;
  QualityThresholds thresholds;
};

int RunCheck(const CheckArgs& args) {
  const std::string& file = args.file;
  if (Status valid = ValidateThresholds(args.thresholds); !valid) return Fail(valid.error().message);
  if (!EndsWith(file, ".json")) return Fail(file + ": check reads imhap JSON clips (.json)");
  if (args.margin && !(*args.margin >= 0.0 && *args.margin <= 0.5)) {
    return Fail("--margin " + FormatNumber(*args.margin) + ": expected [0, 0.5] m");
  }
  std::optional<Scene> scene;
  if (!args.scene.empty()) {
    auto loaded = LoadSceneFile(args.scene);
    if (!loaded) return Fail(loaded.error().message);
    scene = std::move(*loaded);
  } else if (args.margin) {
    return Fail("--margin needs --scene (the obstacles to keep it from)");
  }
  auto text = ReadFile(file);
  if (!text) return Fail(text.error().message);
  auto clip = ClipFromJson(*text, file);
  if (!clip) return Fail(clip.error().message);
  const QualityReport report = CheckClip(*clip, args.thresholds);
  Json j = ReportJson(file, report, args.thresholds);
  bool passed = report.passed();
  if (scene) {
    // every frame's body capsules against the scene's obstacles and chairs
    const double margin = args.margin.value_or(scene->margin);
    const std::vector<CollisionObject> objects = SceneCollisionObjects(*scene, *clip);
    const CollisionReport collisions = CheckClipCollisions(*clip, objects, margin);
    j["collisions"] = CollisionJson(args.scene, collisions, margin);
    if (collisions.frames_below_margin > 0) {
      passed = false;
      j["passed"] = false;
      j["failures"].push_back("collision: " + FormatNumber(collisions.min_distance) + " m between " + collisions.segment +
                              " and '" + collisions.object + "' at frame " + std::to_string(collisions.frame) +
                              " (margin " + FormatNumber(margin) + " m)");
    }
  }
  std::printf("%s\n", j.dump(2).c_str());
  return passed ? 0 : kExitCheckFailed;
}

// --- plan -----------------------------------------------------------------------------------
struct PlanArgs {
  std::string scene;
  std::optional<std::int64_t> random_seed;
  std::string scene_out;
  WriteArgs write;
  std::string plan_out;
  std::optional<double> fps;
  BodyOptions body;
  bool body_given = false;
  CharacterArgs character;
};

int RunPlan(const PlanArgs& args) {
  auto write_options = ResolveWriteOptions(args.write);
  if (!write_options) return Fail(write_options.error().message);
  if (!args.plan_out.empty() && !EndsWith(args.plan_out, ".json")) {
    return Fail("--plan-out " + args.plan_out + ": the plan is written as JSON (.json)");
  }
  if (args.scene.empty() == !args.random_seed) return Fail("plan takes a scene file or --random SEED (one of them)");
  Scene scene;
  if (args.random_seed) {
    scene = MakeRandomScene(RandomSceneOptions{}, std::uint64_t(*args.random_seed));
  } else {
    auto loaded = LoadSceneFile(args.scene);
    if (!loaded) return Fail(loaded.error().message);
    scene = std::move(*loaded);
  }
  if (args.fps) {
    if (Status fps = CheckFps(GenerateOptions{*args.fps}); !fps) return Fail("--fps: " + fps.error().message);
    scene.fps = *args.fps;
  }
  BodyOptions body = args.body;
  if (!args.body_given) body.body = scene.body;
  if (args.body_given) {
    // (--scene-out records the body planned for)
    scene.body = args.body.body;
    scene.inline_body.reset();
  }
  auto character_options = ResolveCharacterOptions(args.character, body);
  if (!character_options) return Fail(character_options.error().message);
  std::optional<Character> character;
  Expected<Skeleton> skeleton = MakeError(ErrorCode::kNotFound, "");
  if (!args.character.file.empty()) {
    if (args.body_given || args.body.stature) {
      return Fail("--character " + args.character.file + ": the body is measured from the character (leave out --body and --stature)");
    }
    auto loaded = LoadCharacter(args.character.file, *character_options);
    if (!loaded) return Fail(loaded.error().message);
    character = std::move(*loaded);
    skeleton = character->skeleton;
  } else {
    skeleton = ResolveBody(body, {}, args.body_given ? std::nullopt : scene.inline_body);
  }
  if (!skeleton) return Fail(skeleton.error().message);
  const auto start = std::chrono::steady_clock::now();
  auto plan = PlanScene(scene, *skeleton);
  const double micros = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  if (!plan) return Fail(plan.error().message);
  // nothing is written unless the whole plan worked, and a write that fails takes back the ones
  // before it (each file is written to a temporary and renamed)
  std::vector<std::pair<std::string, std::string>> files;
  std::optional<Export> retargeted;
  if (character) {
    auto moved = RetargetClip(plan->clip, *character, write_options->root_motion);
    if (!moved) return Fail(moved.error().message);
    retargeted = std::move(*moved);
  }
  for (const std::string& output : args.write.outputs) {
    const ClipFormat format = *ClipFormatOf(output);
    auto bytes = character && format != ClipFormat::kJson
                     ? SerializeCharacterClip(*character, *retargeted, format, *write_options)
                     : SerializeClip(plan->clip, format, *write_options);
    if (!bytes) return Fail(output + ": " + bytes.error().message);
    files.emplace_back(output, std::move(*bytes));
  }
  if (!args.plan_out.empty()) files.emplace_back(args.plan_out, PlanToJson(*plan, scene.source));
  if (!args.scene_out.empty()) files.emplace_back(args.scene_out, SceneToJson(scene));
  if (Status written = WriteFiles(files); !written) return Fail(written.error().message);
  std::printf("planned %s: %zu motions, %zu frames, %.3f s at %g fps, path %.2f m, planned and generated in %.0f us\n",
              scene.source.c_str(), plan->motions.size(), plan->clip.frames.size(), plan->clip.duration(), plan->clip.fps,
              plan->path_length, micros);
  std::printf("  %-12s %7s %7s  %-17s %-17s %s\n", "motion", "from", "to", "start [x, z] m", "end [x, z] m", "why");
  for (const PlannedMotion& m : plan->motions) {
    std::printf("  %-12s %7d %7d  [%6.2f, %6.2f]  [%6.2f, %6.2f]  %s\n", m.motion.c_str(), m.first_frame, m.last_frame,
                m.start_position.x(), m.start_position.y(), m.end_position.x(), m.end_position.y(), m.reason.c_str());
  }
  if (std::isfinite(plan->collisions.min_distance)) {
    std::printf("closest approach %.3f m (%s to '%s' at frame %d; margin %g m); goal reached within %.3f m\n",
                plan->collisions.min_distance, plan->collisions.segment.c_str(), plan->collisions.object.c_str(),
                plan->collisions.frame, scene.margin, plan->goal_error);
  } else {
    std::printf("nothing in the scene to come close to; goal reached within %.3f m\n", plan->goal_error);
  }
  for (const std::string& note : plan->notes) std::printf("note: %s\n", note.c_str());
  for (const std::string& output : args.write.outputs) std::printf("wrote %s\n", output.c_str());
  if (!args.plan_out.empty()) std::printf("wrote %s\n", args.plan_out.c_str());
  if (!args.scene_out.empty()) std::printf("wrote %s\n", args.scene_out.c_str());
  return 0;
}

// --- inspect ------------------------------------------------------------------------------
int RunInspect(const std::string& file, const CharacterArgs& args, bool json) {
  CharacterArgs with_file = args;
  with_file.file = file;
  auto options = ResolveCharacterOptions(with_file, BodyOptions{});
  if (!options) return Fail(options.error().message);
  auto character = LoadCharacter(file, *options);
  if (!character) {
    // show what was found before failing
    auto scan = ScanCharacter(file, *options);
    if (scan && !scan->missing.empty()) {
      std::printf("%s: %d joints, best name table: %s\n", file.c_str(), scan->rig.size(),
                  scan->mapping.table.empty() ? "none" : scan->mapping.table.c_str());
      for (int p = 0; p < kJointCount; ++p) {
        const int j = scan->mapping.joints[p];
        std::printf("  %-22s %s\n", std::string(kJointNames[p]).c_str(), j >= 0 ? scan->rig.joints[j].name.c_str() : "MISSING");
      }
    }
    return Fail(character.error().message);
  }
  const std::string report = CharacterReportJson(*character);
  if (json) {
    std::printf("%s\n", report.c_str());
    return 0;
  }
  const Json j = Json::parse(report);
  std::printf("%s: %d joints, unit %g m (%s), names: %s\n", file.c_str(), character->rig.size(),
              character->metres_per_unit, character->unit_reason.c_str(), character->mapping.table.c_str());
  std::printf("  %-22s %-28s %s\n", "H-Anim", "joint in the file", "segment length");
  int index = 0;
  for (const auto& [point, joint] : j["mapping"].items()) {
    std::string length;
    if (index < kJointCount) length = fmt::format("{:<12} {:.4f} m", std::string(kSegmentNames[index]), character->body.segments[index].length);
    std::printf("  %-22s %-28s %s\n", point.c_str(), joint.is_null() ? "-" : joint.get<std::string>().c_str(), length.c_str());
    ++index;
  }
  std::string unmapped;
  for (const auto& name : j["unmapped_joints"]) unmapped += (unmapped.empty() ? "" : ", ") + name.get<std::string>();
  std::printf("  not mapped (they follow their parents): %s\n", unmapped.empty() ? "none" : unmapped.c_str());
  std::printf("  stature %.3f m, mass %.1f kg, facing (%g, %g, %g), up (%g, %g, %g), floor at %.3f m\n",
              character->skeleton.stature, character->skeleton.total_mass, double(j["facing"][0]), double(j["facing"][1]),
              double(j["facing"][2]), double(j["up"][0]), double(j["up"][1]), double(j["up"][2]), character->floor_height);
  for (const std::string& note : character->notes) std::printf("note: %s\n", note.c_str());
  return 0;
}

// --- render -------------------------------------------------------------------------------
struct RenderArgs {
  std::string input;
  std::vector<std::string> outputs;
  std::string view = "side";
  std::string scene;
  RenderOptions options;
  std::string frames;  // "0,30,60"
  bool no_labels = false;
  std::string norms;   // a norms file (docs/render.md), curves view
};

// what to draw: a JSON clip, or a sequence file (generated) or a scene file (planned) by their
// "format" / shape; a scene's obstacles are drawn
struct RenderInput {
  Clip clip;
  std::optional<Scene> scene;
};

Expected<RenderInput> LoadRenderInput(const std::string& path, const std::string& scene_path) {
  auto text = ReadFile(path);
  if (!text) return text.error();
  RenderInput in;
  const bool is_clip = text->find("\"imhap-clip\"") != std::string::npos;
  const bool is_scene = !is_clip && text->find("\"obstacles\"") != std::string::npos;
  if (is_clip) {
    auto clip = ClipFromJson(*text, path);
    if (!clip) return clip.error();
    in.clip = std::move(*clip);
  } else if (is_scene) {
    auto scene = LoadSceneFile(path);
    if (!scene) return scene.error();
    auto skeleton = ResolveBody(BodyOptions{scene->body, std::nullopt, std::nullopt}, {}, scene->inline_body);
    if (!skeleton) return skeleton.error();
    auto plan = PlanScene(*scene, *skeleton);
    if (!plan) return plan.error();
    in.clip = std::move(plan->clip);
    in.scene = std::move(*scene);
  } else {
    auto sequence = LoadSequenceFile(path);
    if (!sequence) {
      return MakeError(sequence.error().code, sequence.error().message +
                                                  " (render reads a JSON clip, a sequence file or a scene file)");
    }
    auto skeleton = ResolveBody(BodyOptions{sequence->body, std::nullopt, std::nullopt}, {}, sequence->inline_body);
    if (!skeleton) return skeleton.error();
    auto clip = GenerateSequence(*skeleton, sequence->steps, GenerateOptions{sequence->fps.value_or(60.0)}, sequence->options);
    if (!clip) return clip.error();
    in.clip = std::move(*clip);
  }
  if (!scene_path.empty()) {
    auto scene = LoadSceneFile(scene_path);
    if (!scene) return scene.error();
    in.scene = std::move(*scene);
  }
  return in;
}

int RunRender(RenderArgs args) {
  auto view = ParseRenderView(args.view);
  if (!view) return Fail(view.error().message);
  args.options.view = *view;
  args.options.labels = !args.no_labels;
  if (!args.frames.empty()) {
    std::string item;
    std::istringstream list(args.frames);
    while (std::getline(list, item, ',')) {
      char* end = nullptr;
      const long v = std::strtol(item.c_str(), &end, 10);
      if (item.empty() || end != item.c_str() + item.size()) {
        return Fail("--frames " + args.frames + ": expected frame numbers separated by commas");
      }
      args.options.frames.push_back(int(v));
    }
  }
  std::vector<RenderFormat> formats;
  for (const std::string& output : args.outputs) {
    auto format = RenderFormatOf(output);
    if (!format) return Fail(format.error().message);
    formats.push_back(*format);
  }
  std::optional<Norms> norms;
  if (!args.norms.empty()) {
    if (args.options.view != RenderView::kCurves) return Fail("--norms needs --view curves (the view is " + args.view + ")");
    auto loaded = LoadNormsFile(args.norms);
    if (!loaded) return Fail(loaded.error().message);
    norms = std::move(*loaded);
    args.options.norms = &*norms;
  }
  auto input = LoadRenderInput(args.input, args.scene);
  if (!input) return Fail(input.error().message);
  if (input->scene) args.options.scene = &*input->scene;
  std::vector<std::pair<std::string, std::string>> files;
  for (std::size_t i = 0; i < args.outputs.size(); ++i) {
    RenderOptions options = args.options;
    options.format = formats[i];
    auto bytes = RenderClip(input->clip, options);
    if (!bytes) return Fail(args.outputs[i] + ": " + bytes.error().message);
    files.emplace_back(args.outputs[i], std::move(*bytes));
  }
  if (Status written = WriteFiles(files); !written) return Fail(written.error().message);
  for (const std::string& output : args.outputs) {
    std::printf("wrote %s: %s view of %zu frames\n", output.c_str(), args.view.c_str(), input->clip.frames.size());
  }
  return 0;
}

// --- demo -----------------------------------------------------------------------------------
// the paper's Fig. 15, as in examples/fig15.json for the default body (a test keeps the two the
// same); for another body its lengths are scaled by its stature over the default's 1.75 m, so
// that a child or a tall adult does the same sequence in proportion (the paper's Fig. 17)
std::vector<SequenceStep> DemoSteps(double stature) {
  const double scale = stature / 1.75;
  auto length = [&](double metres) { return FormatNumber(metres * scale); };
  return {{"stand-up", {{"chair_height", length(0.45)}}, "demo step 1"},
          {"walk", {{"steps", "4"}, {"step_length", length(0.65)}}, "demo step 2"},
          {"squat", {{"hip_height", length(0.45)}}, "demo step 3"},
          {"crouch-walk", {{"steps", "4"}, {"step_length", length(0.40)}}, "demo step 4"},
          {"rise", {}, "demo step 5"}};
}

int RunDemo(const std::string& folder, double fps, const BodyOptions& body) {
  auto skeleton = ResolveBody(body, {});
  if (!skeleton) return Fail(skeleton.error().message);
  const std::vector<SequenceStep> steps = DemoSteps(skeleton->stature);
  std::printf("imhap demo (the paper's Fig. 15): body %s (%.2f m, %.1f kg), %g fps\n", skeleton->name.c_str(),
              skeleton->stature, skeleton->total_mass, fps);
  // generate everything first, so that a failure writes nothing
  std::vector<double> micros_each;
  SequenceOptions timed;
  timed.part_microseconds = &micros_each;
  auto parts = GenerateSequenceParts(*skeleton, steps, GenerateOptions{fps}, timed);
  if (!parts) return Fail(parts.error().message);
  const auto start = std::chrono::steady_clock::now();
  auto chained = GenerateSequence(*skeleton, steps, GenerateOptions{fps});
  const double micros = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  if (!chained) return Fail(chained.error().message);
  const Clip& demo = *chained;
  std::printf("%-12s %7s %9s %14s %12s\n", "motion", "frames", "duration", "ends at (x, z)", "generation");
  for (std::size_t i = 0; i < parts->size(); ++i) {
    const Clip& part = (*parts)[i];
    const MotionRecord& m = part.motions.front();
    std::printf("%-12s %7zu %7.3f s   (%5.2f, %5.2f) %9.0f us\n", m.motion.c_str(), part.frames.size(), part.duration(),
                m.end_position.x(), m.end_position.z(), micros_each[i]);
  }
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) return Fail(folder + ": cannot create the folder (" + ec.message() + ")");
  std::string written;
  for (std::size_t i = 0; i <= parts->size(); ++i) {
    const Clip& clip = i < parts->size() ? (*parts)[i] : demo;
    const std::string stem = i < parts->size() ? clip.motions.front().motion : "demo";
    written += (written.empty() ? "" : ",") + stem;
    for (const char* ext : {".bvh", ".json"}) {
      if (Status s = WriteClip(clip, (std::filesystem::path(folder) / (stem + ext)).string(), BvhUnits::kCentimetres); !s) {
        return Fail(s.error().message);
      }
    }
  }
  // the whole sequence also for Blender, Maya, game engines and X3D browsers
  std::vector<std::string> exports;
  for (const char* ext : {".glb", ".fbx", ".dae", ".x3d"}) exports.push_back((std::filesystem::path(folder) / ("demo" + std::string(ext))).string());
  if (Status s = WriteClips(demo, exports, ClipWriteOptions{}); !s) return Fail(s.error().message);
  // and its pictures: the side view at the keyframes (the paper's Fig. 4-9 style), a film strip,
  // the top view and the joint-angle and CoM curves
  std::vector<std::pair<std::string, std::string>> pictures;
  for (RenderView view : {RenderView::kSide, RenderView::kStrip, RenderView::kTop, RenderView::kCurves}) {
    RenderOptions options;
    options.view = view;
    auto png = RenderClip(demo, options);
    if (!png) return Fail(png.error().message);
    pictures.emplace_back((std::filesystem::path(folder) / ("demo_" + std::string(RenderViewName(view)) + ".png")).string(),
                          std::move(*png));
  }
  if (Status s = WriteFiles(pictures); !s) return Fail(s.error().message);
  const QualityReport report = CheckClip(demo);
  std::printf("%-12s %7zu %7.3f s   (%5.2f, %5.2f) %9.0f us   (all five as one sequence)\n", "demo", demo.frames.size(),
              demo.duration(), demo.motions.back().end_position.x(), demo.motions.back().end_position.z(), micros);
  std::printf("quality: foot skate %.4f mm, floor penetration %.4f mm, CoM outside support %.3f mm, "
              "%zu range-of-motion violations: %s\n",
              report.max_skate_mm, report.max_penetration_mm, report.max_com_outside_mm, report.rom_violations.size(),
              report.passed() ? "passed" : "FAILED");
  std::printf("wrote %s/{%s}.{bvh,json}, %s/demo.{glb,fbx,dae,x3d} and %s/demo_{side,strip,top,curves}.png\n",
              folder.c_str(), written.c_str(), folder.c_str(), folder.c_str());
  return report.passed() ? 0 : kExitCheckFailed;
}

}  // namespace

int Run(int argc, char** argv);

int main(int argc, char** argv) {
  // (out of memory: a clear message and the bad-input exit code rather than an abort)
  int code = 0;
  try {
    code = Run(argc, argv);
  } catch (const std::bad_alloc&) {
    code = Fail("out of memory");
  }
  // Cairo's and fontconfig's font caches, so that leak checkers see only real leaks
  ReleaseRenderCaches();
  return code;
}

int Run(int argc, char** argv) {
  CLI::App app{"imhap: procedural human motion (stand up, sit down, squat, rise, walk, crouch walk, turn)", "imhap"};
  app.set_version_flag("--version", "imhap 0.1.0");
  app.require_subcommand(1);

  bool bodies_json = false;
  CLI::App* bodies = app.add_subcommand("bodies", "list the body presets");
  bodies->add_flag("--json", bodies_json, "print JSON");

  bool motions_json = false;
  CLI::App* motions = app.add_subcommand("motions", "list the motions and their parameters");
  motions->add_flag("--json", motions_json, "print JSON");

  GenerateArgs gen;
  CLI::App* generate = app.add_subcommand("generate", "generate a motion clip");
  generate->add_option("motion", gen.motion, "motion name (see imhap motions)");
  generate->add_option("--sequence", gen.sequence, "sequence file (.json) instead of one motion");
  generate->add_option("--set", gen.sets, "parameter=value, or body.<segment>.length|mass=value (repeatable)");
  AddWriteOptions(generate, &gen.write, true);
  generate->add_option("--fps", gen.fps, "frames per second")->capture_default_str();
  AddBodyOptions(generate, &gen.body);
  AddCharacterOptions(generate, &gen.character);

  CheckArgs check_args;
  QualityThresholds& thresholds = check_args.thresholds;
  CLI::App* check = app.add_subcommand("check", "quality report of a JSON clip; exit 1 when a threshold fails");
  check->add_option("clip", check_args.file, "clip file (.json)")->required();
  check->add_option("--scene", check_args.scene, "scene file (.json): also check every frame's body capsules against it");
  check->add_option("--margin", check_args.margin, "clearance to keep from the scene's obstacles, m (default: the scene's)");
  check->add_option("--max-skate-mm", thresholds.skate_mm, "foot skate limit")->capture_default_str();
  check->add_option("--max-penetration-mm", thresholds.penetration_mm, "floor penetration limit")->capture_default_str();
  check->add_option("--max-com-outside-mm", thresholds.com_outside_mm, "CoM outside support limit")->capture_default_str();
  check->add_option("--max-zmp-outside-mm", thresholds.zmp_outside_mm, "ZMP outside support limit (motions marked dynamic)")
      ->capture_default_str();
  check->add_option("--max-bone-drift-m", thresholds.bone_drift_m, "bone length drift limit")->capture_default_str();
  check->add_option("--rom-tolerance-deg", thresholds.rom_tolerance_deg, "allowed excess over the range-of-motion table")
      ->capture_default_str();
  check->add_option("--max-consistency-m", thresholds.consistency_m,
                    "stored positions and CoM against the rotations and masses")->capture_default_str();
  check->add_option("--max-com-target-mm", thresholds.com_target_mm, "CoM to keyframe target limit")->capture_default_str();

  PlanArgs plan_args;
  CLI::App* plan = app.add_subcommand("plan", "plan a route through a scene and generate its motions");
  plan->add_option("scene", plan_args.scene, "scene file (.json, docs/scenes.md)");
  plan->add_option("--random", plan_args.random_seed, "plan through a seeded random room instead (20 m x 6 m, boxes and ducts)")
      ->check([](const std::string& value) { return value.rfind('-', 0) == 0 ? std::string("a seed is 0 or more") : std::string(); });
  plan->add_option("--scene-out", plan_args.scene_out, "write the scene planned through as JSON (with --random: to keep it)");
  AddWriteOptions(plan, &plan_args.write, false);
  AddCharacterOptions(plan, &plan_args.character);
  plan->add_option("--plan-out", plan_args.plan_out, "write the plan (motions, frames, places, reasons) as JSON");
  plan->add_option("--fps", plan_args.fps, "frames per second (default: the scene's)");
  AddBodyOptions(plan, &plan_args.body);

  ServeOptions serve_options;
  CLI::App* serve = app.add_subcommand("serve", "serve the web app: 3D and 2D views, parameter and sequence panels (docs/web.md)");
  serve->add_option("--host", serve_options.host, "address to bind (loopback unless told otherwise)")->capture_default_str();
  serve->add_option("--port", serve_options.port, "port; 0 picks a free one")->capture_default_str()->check(CLI::Range(0, 65535));
  serve->add_option("--web-dir", serve_options.web_dir, "the page's folder (default: the source tree's web/)");

  RenderArgs render_args;
  CLI::App* render = app.add_subcommand("render", "pictures of a clip: side view, film strip, top view, curves (PNG, SVG)");
  render->add_option("input", render_args.input, "a JSON clip, a sequence file or a scene file (generated or planned first)")
      ->required();
  render->add_option("-o,--output", render_args.outputs, "picture file: .png or .svg (repeat -o for more)")
      ->required()
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  render->add_option("--view", render_args.view, "side, strip, top or curves")->capture_default_str();
  render->add_option("--width", render_args.options.width, "picture width in pixels")->capture_default_str();
  render->add_option("--height", render_args.options.height, "picture height in pixels")->capture_default_str();
  render->add_option("--scale", render_args.options.pixels_per_metre, "pixels per metre (0: fit the picture)")
      ->capture_default_str();
  render->add_option("--frames", render_args.frames, "the frames to draw, e.g. 0,30,60 (default: the keyframes)");
  render->add_option("--every", render_args.options.every, "also every N-th frame (side view)");
  render->add_option("--count", render_args.options.count, "N evenly spaced frames (strip)");
  render->add_option("--cursor", render_args.options.cursor_frame, "the current frame: a cursor, a bold figure");
  render->add_option("--scene", render_args.scene, "a scene file whose obstacles and chairs to draw");
  render->add_option("--background", render_args.options.background, "#rrggbb or none")->capture_default_str();
  render->add_flag("--no-labels", render_args.no_labels, "figures only: no titles, labels or legend");
  render->add_option("--norms", render_args.norms,
                     "curves view: a norms file (e.g. data/norms/winter_walk.json) drawn as bands over each gait cycle");

  std::string inspect_file;
  bool inspect_json = false;
  CharacterArgs inspect_args;
  CLI::App* inspect = app.add_subcommand("inspect", "a character file's joints, their H-Anim mapping and its measured body");
  inspect->add_option("file", inspect_file, "character file (.bvh .glb .gltf .fbx .dae .x3d)")->required();
  inspect->add_option("--character-map", inspect_args.mapping, "JSON file naming the character's H-Anim joints");
  inspect->add_option("--character-units", inspect_args.units, "the file's length unit: m, cm, mm, in, or metres per unit");
  inspect->add_flag("--json", inspect_json, "print JSON");

  std::string demo_folder = "out";
  double demo_fps = 60.0;
  BodyOptions demo_body;
  CLI::App* demo = app.add_subcommand("demo", "generate the paper's Fig. 15 sequence into a folder");
  demo->add_option("-o,--output", demo_folder, "output folder")->capture_default_str();
  demo->add_option("--fps", demo_fps, "frames per second")->capture_default_str();
  AddBodyOptions(demo, &demo_body);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitBadInput;
  }
  if (bodies->parsed()) return RunBodies(bodies_json);
  if (motions->parsed()) return RunMotions(motions_json);
  if (generate->parsed()) {
    gen.fps_given = generate->count("--fps") > 0;
    gen.body_given = generate->count("--body") > 0;
    return RunGenerate(gen);
  }
  if (check->parsed()) return RunCheck(check_args);
  if (plan->parsed()) {
    plan_args.body_given = plan->count("--body") > 0;
    return RunPlan(plan_args);
  }
  if (serve->parsed()) {
    Status served = Serve(serve_options, [](const std::string& url) {
      std::printf("imhap: serving %s (Ctrl-C stops)\n", url.c_str());
      std::fflush(stdout);
    });
    return served ? 0 : Fail(served.error().message);
  }
  if (render->parsed()) return RunRender(render_args);
  if (inspect->parsed()) return RunInspect(inspect_file, inspect_args, inspect_json);
  if (demo->parsed()) return RunDemo(demo_folder, demo_fps, demo_body);
  return Fail("no command given (see imhap --help)");
}
