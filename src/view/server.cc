// The web app's server: the JSON API over the library and the page's static files (server.h).

#include "imhap/view/server.h"

#include <algorithm>
#include <cctype>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <string_view>
#include <system_error>
#include <thread>
#include <variant>

#include <nlohmann/json.hpp>

// Debian's libcpp-httplib was built with these; the header's classes must match the library's

#include "imhap/core/body.h"
#include "imhap/core/clip.h"
#include "imhap/io/body_json.h"
#include "imhap/io/clip_file.h"
#include "imhap/io/plan_json.h"
#include "imhap/io/scene_json.h"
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

#ifndef IMHAP_WEB_DIR
#define IMHAP_WEB_DIR "web"
#endif

namespace imhap {
namespace {

using Json = nlohmann::ordered_json;
namespace fs = std::filesystem;

// --- responses --------------------------------------------------------------------------------
WebResponse JsonResponse(int status, std::string body) {
  WebResponse r;
  r.status = status;
  r.content_type = "application/json";
  r.body = std::move(body);
  return r;
}

WebResponse ErrorResponse(int status, const std::string& message, const std::string& field = {},
                          std::optional<int> step = std::nullopt) {
  Json j;
  j["error"] = message;
  j["field"] = field;
  if (step) j["step"] = *step;
  return JsonResponse(status, j.dump(-1, ' ', false, Json::error_handler_t::replace));
}

// a request that failed, with the field it is about
struct Failure {
  Failure(int status_, std::string message_, std::string field_ = {}, std::optional<int> step_ = std::nullopt)
      : status(status_), message(std::move(message_)), field(std::move(field_)), step(step_) {}
  int status = 400;
  std::string message;
  std::string field;
  std::optional<int> step;
};
WebResponse ToResponse(const Failure& f) { return ErrorResponse(f.status, f.message, f.field, f.step); }

template <class T>
using Result = std::variant<T, Failure>;

// --- a fast JSON writer for the frames ----------------------------------------------------------
class Writer {
 public:
  explicit Writer(std::string* out) : out_(out) {}
  void Raw(std::string_view s) { out_->append(s); }
  void Char(char c) { out_->push_back(c); }
  void Int(long long v) {
    char buf[24];
    auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
    out_->append(buf, end);
  }
  // fixed point with `decimals` places (at most 9), trailing zeros dropped; non-finite numbers
  // as null. Integer arithmetic: the frames are ~50 000 numbers a request.
  void Fixed(double v, int decimals) {
    static constexpr long long kPow10[] = {1, 10, 100, 1000, 10000, 100000, 1000000, 10000000, 100000000, 1000000000};
    const double scaled = v * double(kPow10[decimals]);
    if (!std::isfinite(scaled) || std::fabs(scaled) > 9e17) {
      if (!std::isfinite(v)) {
        out_->append("null");
      } else {
        Number(v);
      }
      return;
    }
    long long q = std::llround(scaled);
    char buf[32];
    char* p = buf;
    if (q < 0) {
      *p++ = '-';
      q = -q;
    }
    long long whole = q / kPow10[decimals], frac = q % kPow10[decimals];
    p = std::to_chars(p, buf + sizeof buf, whole).ptr;
    if (frac != 0) {
      *p++ = '.';
      int digits = decimals;
      while (frac % 10 == 0) {
        frac /= 10;
        --digits;
      }
      for (int i = digits - 1; i >= 0; --i) {
        p[i] = char('0' + frac % 10);
        frac /= 10;
      }
      p += digits;
    } else if (buf[0] == '-' && whole == 0) {
      p = buf;  // "-0" -> "0"
      *p++ = '0';
    }
    out_->append(buf, p);
  }
  void Number(double v) {  // shortest round trip
    if (!std::isfinite(v)) {
      out_->append("null");
      return;
    }
    char buf[64];
    auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
    out_->append(buf, end);
  }
  void String(std::string_view s) { out_->append(Json(std::string(s)).dump(-1, ' ', false, Json::error_handler_t::replace)); }
  void Key(std::string_view k) {
    String(k);
    Char(':');
  }
  void Vec(const Vec3& v, int decimals) {
    Char('[');
    Fixed(v.x(), decimals);
    Char(',');
    Fixed(v.y(), decimals);
    Char(',');
    Fixed(v.z(), decimals);
    Char(']');
  }

 private:
  std::string* out_;
};

constexpr int kLengthDecimals = 4;  // 0.1 mm

// The clip as the page draws it: skeleton, motions, keyframes and per-frame flat arrays.
void WriteClip(const Clip& clip, Writer& w) {
  const std::size_t n = clip.frames.size();
  w.Raw("{\"fps\":");
  w.Number(clip.fps);
  w.Raw(",\"frame_count\":");
  w.Int(static_cast<long long>(n));
  w.Raw(",\"duration\":");
  w.Number(clip.duration());
  // skeleton
  const Skeleton& s = clip.skeleton;
  w.Raw(",\"skeleton\":{\"name\":");
  w.String(s.name);
  w.Raw(",\"stature\":");
  w.Number(s.stature);
  w.Raw(",\"mass\":");
  w.Number(s.total_mass);
  w.Raw(",\"joints\":[");
  for (int j = 0; j < kJointCount; ++j) {
    if (j) w.Char(',');
    w.String(kJointNames[j]);
  }
  w.Raw("],\"segments\":[");
  for (int j = 0; j < kJointCount; ++j) {
    if (j) w.Char(',');
    w.String(kSegmentNames[j]);
  }
  w.Raw("],\"parents\":[");
  for (int j = 0; j < kJointCount; ++j) {
    if (j) w.Char(',');
    w.Int(kJointParents[j]);
  }
  w.Raw("],\"sites\":[");
  for (int i = 0; i < kSiteCount; ++i) {
    if (i) w.Char(',');
    w.String(kSiteNames[i]);
  }
  w.Raw("],\"site_joints\":[");
  for (int i = 0; i < kSiteCount; ++i) {
    if (i) w.Char(',');
    w.Int(Index(kSiteJoints[i]));
  }
  w.Raw("],\"segment_length\":[");
  for (int j = 0; j < kJointCount; ++j) {
    if (j) w.Char(',');
    w.Fixed(s.segment_length[j], kLengthDecimals);
  }
  w.Raw("],\"segment_mass\":[");
  for (int j = 0; j < kJointCount; ++j) {
    if (j) w.Char(',');
    w.Fixed(s.segment_mass[j], 3);
  }
  w.Raw("],\"foot_breadth\":");
  w.Fixed(s.foot_breadth, kLengthDecimals);
  w.Raw("}");
  // motions
  w.Raw(",\"motions\":[");
  for (std::size_t m = 0; m < clip.motions.size(); ++m) {
    const MotionRecord& r = clip.motions[m];
    if (m) w.Char(',');
    w.Raw("{\"name\":");
    w.String(r.motion);
    w.Raw(",\"first_frame\":");
    w.Int(r.first_frame);
    w.Raw(",\"last_frame\":");
    w.Int(r.last_frame);
    w.Raw(",\"quasi_static\":");
    w.Raw(r.quasi_static ? "true" : "false");
    w.Raw(",\"phases\":[");
    for (std::size_t p = 0; p < r.phases.size(); ++p) {
      if (p) w.Char(',');
      w.String(r.phases[p]);
    }
    w.Raw("],\"parameters\":[");
    for (std::size_t p = 0; p < r.parameters.size(); ++p) {
      const RecordedParameter& rp = r.parameters[p];
      if (p) w.Char(',');
      w.Raw("{\"name\":");
      w.String(rp.name);
      w.Raw(",\"value\":");
      w.Number(rp.value);
      w.Raw(",\"unit\":");
      w.String(rp.unit);
      if (!rp.choice.empty()) {
        w.Raw(",\"choice\":");
        w.String(rp.choice);
      }
      w.Char('}');
    }
    w.Raw("],\"notes\":[");
    for (std::size_t k = 0; k < r.notes.size(); ++k) {
      if (k) w.Char(',');
      w.String(r.notes[k]);
    }
    w.Raw("],\"com_targets\":[");
    for (std::size_t k = 0; k < r.com_targets.size(); ++k) {
      if (k) w.Char(',');
      w.Raw("{\"keyframe\":");
      w.String(r.com_targets[k].keyframe);
      w.Raw(",\"frame\":");
      w.Int(r.com_targets[k].frame);
      w.Raw(",\"point\":");
      w.Vec(r.com_targets[k].point, kLengthDecimals);
      w.Char('}');
    }
    w.Raw("],\"end_position\":");
    w.Vec(r.end_position, kLengthDecimals);
    w.Raw(",\"end_heading\":");
    w.Fixed(r.end_heading, 6);
    w.Char('}');
  }
  w.Raw("],\"keyframes\":[");
  for (std::size_t k = 0; k < clip.keyframes.size(); ++k) {
    if (k) w.Char(',');
    w.Raw("{\"frame\":");
    w.Int(clip.keyframes[k].frame);
    w.Raw(",\"name\":");
    w.String(clip.keyframes[k].name);
    w.Raw(",\"motion\":");
    w.Int(clip.keyframes[k].motion);
    w.Char('}');
  }
  w.Raw("],\"chairs\":[");
  for (std::size_t c = 0; c < clip.chairs.size(); ++c) {
    const Chair& ch = clip.chairs[c];
    if (c) w.Char(',');
    w.Raw("{\"seat_front\":");
    w.Vec(ch.seat_front, kLengthDecimals);
    w.Raw(",\"depth\":");
    w.Fixed(ch.depth, kLengthDecimals);
    w.Raw(",\"width\":");
    w.Fixed(ch.width, kLengthDecimals);
    w.Raw(",\"facing\":");
    w.Fixed(ch.facing, 6);
    w.Char('}');
  }
  // frames: flat arrays, frame-major
  w.Raw("],\"frames\":{\"time\":[");
  for (std::size_t f = 0; f < n; ++f) {
    if (f) w.Char(',');
    w.Fixed(clip.frames[f].time, 6);
  }
  w.Raw("],\"joints\":[");
  for (std::size_t f = 0; f < n; ++f) {
    const auto& jp = clip.frames[f].model.joint_positions;
    for (int j = 0; j < kJointCount; ++j) {
      if (f || j) w.Char(',');
      w.Fixed(jp[j].x(), kLengthDecimals);
      w.Char(',');
      w.Fixed(jp[j].y(), kLengthDecimals);
      w.Char(',');
      w.Fixed(jp[j].z(), kLengthDecimals);
    }
  }
  w.Raw("],\"sites\":[");
  for (std::size_t f = 0; f < n; ++f) {
    const auto& sp = clip.frames[f].model.site_positions;
    for (int i = 0; i < kSiteCount; ++i) {
      if (f || i) w.Char(',');
      w.Fixed(sp[i].x(), kLengthDecimals);
      w.Char(',');
      w.Fixed(sp[i].y(), kLengthDecimals);
      w.Char(',');
      w.Fixed(sp[i].z(), kLengthDecimals);
    }
  }
  w.Raw("],\"com\":[");
  for (std::size_t f = 0; f < n; ++f) {
    const Vec3& c = clip.frames[f].com;
    if (f) w.Char(',');
    w.Fixed(c.x(), kLengthDecimals);
    w.Char(',');
    w.Fixed(c.y(), kLengthDecimals);
    w.Char(',');
    w.Fixed(c.z(), kLengthDecimals);
  }
  w.Raw("],\"contacts\":[");
  for (std::size_t f = 0; f < n; ++f) {
    if (f) w.Char(',');
    w.Int(clip.frames[f].contacts);
  }
  w.Raw("],\"motion\":[");
  for (std::size_t f = 0; f < n; ++f) {
    if (f) w.Char(',');
    w.Int(clip.frames[f].motion);
  }
  w.Raw("],\"phase\":[");
  for (std::size_t f = 0; f < n; ++f) {
    if (f) w.Char(',');
    w.Int(clip.frames[f].phase);
  }
  w.Raw("]}}");
}

std::string ClipJson(const Clip& clip) {
  std::string out;
  out.reserve(clip.frames.size() * 700 + 4096);
  Writer w(&out);
  WriteClip(clip, w);
  return out;
}

// --- requests -----------------------------------------------------------------------------------
std::string TypeName(const Json& j) {
  if (j.is_null()) return "null";
  if (j.is_boolean()) return "a boolean";
  if (j.is_number()) return "a number";
  if (j.is_string()) return "a string";
  if (j.is_array()) return "an array";
  return "an object";
}

// a JSON number as ParseParamValue reads it
std::string NumberText(double v) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, end);
}

// the deepest nesting of arrays and objects in a JSON text (strings skipped), without parsing it
int NestingDepth(std::string_view text) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (char c : text) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}
constexpr int kMaxNesting = 64;

Result<Json> ParseBody(const std::string& body) {
  if (NestingDepth(body) > kMaxNesting) {
    return Failure{400, "the request body nests arrays and objects deeper than " + std::to_string(kMaxNesting), ""};
  }
  Json j = Json::parse(body, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) {
    // find where: parse again with exceptions for the message (byte position)
    std::string message = "the request body is not valid JSON";
    try {
      const Json again = Json::parse(body);
      (void)again;
    } catch (const Json::parse_error& e) {
      message += " (at byte " + std::to_string(e.byte) + ")";
    } catch (const std::exception&) {
    }
    return Failure{400, message, ""};
  }
  if (!j.is_object()) return Failure{400, "the request body must be a JSON object, not " + TypeName(j), ""};
  return j;
}

// the request's body: a preset name (no files over the API) or an inline body object
Result<Skeleton> ResolveRequestBody(const Json& request) {
  auto it = request.find("body");
  Expected<BodyDescription> body = MakeError(ErrorCode::kNotFound, "");
  if (it == request.end() || it->is_null()) {
    body = MakePresetBody("adult-male");
  } else if (it->is_string()) {
    const std::string name = it->get<std::string>();
    if (name.find('/') != std::string::npos || name.find('\\') != std::string::npos ||
        (name.size() >= 5 && name.compare(name.size() - 5, 5, ".json") == 0)) {
      return Failure{400, "body '" + name + "': the API takes a preset name or a body object, not a file", "body"};
    }
    body = MakePresetBody(name);
  } else if (it->is_object()) {
    body = BodyFromJson(it->dump(), "body");
  } else {
    return Failure{400, "body must be a preset name or a body object, not " + TypeName(*it), "body"};
  }
  if (!body) return Failure{400, body.error().message, "body"};
  auto skeleton = BuildSkeleton(*body);
  if (!skeleton) return Failure{400, skeleton.error().message, "body"};
  return std::move(*skeleton);
}

Result<GenerateOptions> ResolveFps(const Json& request) {
  GenerateOptions options;
  options.suggest_ranges = true;
  auto it = request.find("fps");
  if (it != request.end() && !it->is_null()) {
    if (!it->is_number()) return Failure{400, "fps must be a number, not " + TypeName(*it), "fps"};
    options.fps = it->get<double>();
  }
  if (Status fps = CheckFps(options); !fps) return Failure{400, fps.error().message, "fps"};
  return options;
}

bool IsWordChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// the parameter of `motion` a library message is about: the longest spec name in it as a word,
// preferring names the step sets
std::string ParameterNamed(const std::string& message, const MotionInfo* motion, const std::vector<ParamSetting>& set) {
  if (motion == nullptr) return {};
  std::string best;
  bool best_set = false;
  for (const ParamSpec& spec : motion->params) {
    const std::string name(spec.name);
    for (std::size_t at = message.find(name); at != std::string::npos; at = message.find(name, at + 1)) {
      const bool left = at == 0 || !IsWordChar(message[at - 1]);
      const bool right = at + name.size() >= message.size() || !IsWordChar(message[at + name.size()]);
      if (!left || !right) continue;
      const bool is_set = std::any_of(set.begin(), set.end(), [&](const ParamSetting& s) { return s.name == name; });
      if (best.empty() || (is_set && !best_set) || (is_set == best_set && name.size() > best.size())) {
        best = name;
        best_set = is_set;
      }
      break;
    }
  }
  return best;
}

// one step of a request: {motion, parameters: {name: value}}; `prefix` is "" or "sequence[i]."
Result<SequenceStep> ParseStep(const Json& j, const std::string& prefix, const std::string& where, std::optional<int> index) {
  SequenceStep step;
  step.where = where;
  auto m = j.find("motion");
  if (m == j.end()) return Failure{400, where + ": motion is missing", prefix + "motion", index};
  if (!m->is_string()) return Failure{400, where + ": motion must be a string, not " + TypeName(*m), prefix + "motion", index};
  step.motion = m->get<std::string>();
  const MotionInfo* info = FindMotion(step.motion);
  if (info == nullptr) return Failure{400, UnknownMotion(step.motion).message, prefix + "motion", index};
  auto p = j.find("parameters");
  if (p != j.end() && !p->is_null()) {
    if (!p->is_object()) {
      return Failure{400, where + ": parameters must be an object {name: value}, not " + TypeName(*p), prefix + "parameters", index};
    }
    for (auto it = p->begin(); it != p->end(); ++it) {
      const std::string field = prefix + "parameters." + it.key();
      ParamSetting setting{it.key(), {}};
      const Json& v = it.value();
      if (v.is_number()) setting.value = NumberText(v.get<double>());
      else if (v.is_string()) setting.value = v.get<std::string>();
      else if (v.is_boolean()) setting.value = v.get<bool>() ? "true" : "false";
      else return Failure{400, step.motion + ": " + it.key() + " must be a number or a string, not " + TypeName(v), field, index};
      // the library's own check of this one value (unknown name, not a number, out of range)
      const ParamSetting one[] = {setting};
      auto checked = ResolveParams(info->name, info->params, one);
      if (!checked) return Failure{400, checked.error().message, field, index};
      step.settings.push_back(std::move(setting));
    }
  }
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() != "motion" && it.key() != "parameters") {
      return Failure{400, where + ": unknown key '" + it.key() + "' (expected motion, parameters)", prefix + it.key(), index};
    }
  }
  return step;
}

struct GenerateRequest {
  Skeleton skeleton;
  GenerateOptions options;
  std::vector<SequenceStep> steps;
  bool sequence = false;
  SequenceOptions sequence_options;
};

Result<GenerateRequest> ParseGenerate(const Json& j) {
  GenerateRequest r;
  const bool has_motion = j.contains("motion"), has_sequence = j.contains("sequence");
  if (has_motion == has_sequence) {
    return Failure{400, "give either motion (one motion) or sequence (a list of {motion, parameters})",
                   has_motion ? "sequence" : "motion"};
  }
  for (auto it = j.begin(); it != j.end(); ++it) {
    static constexpr std::string_view kKeys[] = {"motion", "parameters", "sequence", "body", "fps", "insert_transitions"};
    if (std::find(std::begin(kKeys), std::end(kKeys), it.key()) == std::end(kKeys)) {
      return Failure{400, "unknown key '" + it.key() + "' (expected motion, parameters, sequence, body, fps, insert_transitions)", it.key()};
    }
  }
  if (has_motion) {
    if (j.contains("insert_transitions")) return Failure{400, "insert_transitions is for sequences", "insert_transitions"};
    Json one = Json::object();
    one["motion"] = j["motion"];
    if (j.contains("parameters")) one["parameters"] = j["parameters"];
    auto step = ParseStep(one, "", "request", std::nullopt);
    if (auto* f = std::get_if<Failure>(&step)) return *f;
    r.steps.push_back(std::move(std::get<SequenceStep>(step)));
  } else {
    if (j.contains("parameters")) return Failure{400, "parameters go in each sequence step", "parameters"};
    const Json& seq = j["sequence"];
    if (!seq.is_array()) return Failure{400, "sequence must be an array of {motion, parameters}, not " + TypeName(seq), "sequence"};
    if (seq.empty()) return Failure{400, "sequence is empty: add a motion", "sequence"};
    if (seq.size() > 200) return Failure{400, "sequence has " + std::to_string(seq.size()) + " motions (at most 200)", "sequence"};
    for (std::size_t i = 0; i < seq.size(); ++i) {
      const std::string where = "sequence[" + std::to_string(i) + "]";
      if (!seq[i].is_object()) return Failure{400, where + " must be an object {motion, parameters}", where, int(i)};
      auto step = ParseStep(seq[i], where + ".", where, int(i));
      if (auto* f = std::get_if<Failure>(&step)) return *f;
      r.steps.push_back(std::move(std::get<SequenceStep>(step)));
    }
    r.sequence = true;
    if (auto it = j.find("insert_transitions"); it != j.end()) {
      if (!it->is_boolean()) return Failure{400, "insert_transitions must be true or false, not " + TypeName(*it), "insert_transitions"};
      r.sequence_options.insert_transitions = it->get<bool>();
    }
  }
  auto fps = ResolveFps(j);
  if (auto* f = std::get_if<Failure>(&fps)) return *f;
  r.options = std::get<GenerateOptions>(fps);
  auto skeleton = ResolveRequestBody(j);
  if (auto* f = std::get_if<Failure>(&skeleton)) return *f;
  r.skeleton = std::move(std::get<Skeleton>(skeleton));
  return r;
}

// a library error of a generation, with the step and parameter it is about
Failure GenerationFailure(const Error& error, const GenerateRequest& r) {
  Failure f(error.code == ErrorCode::kInfeasible ? 422 : 400, error.message);
  std::size_t step = 0;
  if (r.sequence) {
    // messages start with the step's where: "sequence[2]: ..."
    for (std::size_t i = 0; i < r.steps.size(); ++i) {
      if (error.message.rfind(r.steps[i].where + ":", 0) == 0 || error.message.rfind(r.steps[i].where + " ", 0) == 0) {
        step = i;
        f.step = int(i);
        break;
      }
    }
  }
  const bool in_step = r.sequence && f.step.has_value();
  const std::string prefix = in_step ? r.steps[step].where + "." : "";
  const std::string param = ParameterNamed(error.message, FindMotion(r.steps[step].motion), r.steps[step].settings);
  f.field = param.empty() ? (in_step ? r.steps[step].where : "") : prefix + "parameters." + param;
  return f;
}

Result<Clip> Generate(const GenerateRequest& r) {
  Expected<Clip> clip = r.sequence ? GenerateSequence(r.skeleton, r.steps, r.options, r.sequence_options)
                                   : GenerateMotion(r.steps[0].motion, r.skeleton, r.steps[0].settings, r.options);
  if (!clip) return GenerationFailure(clip.error(), r);
  return std::move(*clip);
}

struct PlanResult {
  Scene scene;
  Plan plan;
};

Result<PlanResult> PlanRequest(const Json& scene_json) {
  if (auto it = scene_json.find("body"); it != scene_json.end() && it->is_string()) {
    const std::string name = it->get<std::string>();
    if (name.find('/') != std::string::npos || name.find('\\') != std::string::npos ||
        (name.size() >= 5 && name.compare(name.size() - 5, 5, ".json") == 0)) {
      return Failure{400, "scene: body '" + name + "': the API takes a preset name or a body object, not a file", "body"};
    }
  }
  auto scene = SceneFromJson(scene_json.dump(), "scene", ".");
  if (!scene) return Failure{400, scene.error().message, ""};
  Expected<BodyDescription> body = scene->inline_body ? Expected<BodyDescription>(*scene->inline_body)
                                                      : MakePresetBody(scene->body);
  if (!body) return Failure{400, body.error().message, "body"};
  auto skeleton = BuildSkeleton(*body);
  if (!skeleton) return Failure{400, skeleton.error().message, "body"};
  auto plan = PlanScene(*scene, *skeleton);
  if (!plan) return Failure{422, plan.error().message, ""};
  return PlanResult{std::move(*scene), std::move(*plan)};
}

std::string PlanJson(const PlanResult& p) {
  std::string out = "{\"clip\":";
  out += ClipJson(p.plan.clip);
  out += ",\"plan\":";
  out += PlanToJson(p.plan, "scene");
  out += ",\"scene\":";
  out += SceneToJson(p.scene);
  out += "}";
  return out;
}

// --- static files -------------------------------------------------------------------------------
std::string_view ContentType(const std::string& path) {
  auto ends = [&](std::string_view ext) {
    return path.size() >= ext.size() && path.compare(path.size() - ext.size(), ext.size(), ext) == 0;
  };
  if (ends(".html")) return "text/html; charset=utf-8";
  if (ends(".js") || ends(".mjs")) return "text/javascript; charset=utf-8";
  if (ends(".css")) return "text/css; charset=utf-8";
  if (ends(".json")) return "application/json";
  if (ends(".svg")) return "image/svg+xml";
  if (ends(".png")) return "image/png";
  if (ends(".ico")) return "image/x-icon";
  return "application/octet-stream";
}

// splits a request path into checked segments; nullopt on "..", ".", empty segments, backslashes
// or control characters
std::optional<std::vector<std::string>> Segments(std::string_view path) {
  if (path.empty() || path[0] != '/') return std::nullopt;
  std::vector<std::string> out;
  std::size_t at = 1;
  while (at <= path.size()) {
    std::size_t next = path.find('/', at);
    if (next == std::string_view::npos) next = path.size();
    std::string seg(path.substr(at, next - at));
    if (next == path.size() && seg.empty() && !out.empty()) break;  // a trailing slash
    if (seg.empty() || seg == "." || seg == "..") return std::nullopt;
    for (char c : seg) {
      if (c == '\\' || c == ':' || static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return std::nullopt;
    }
    out.push_back(std::move(seg));
    at = next + 1;
  }
  return out;
}

std::optional<std::string> ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool Under(const fs::path& file, const fs::path& root) {
  auto r = root.begin(), f = file.begin();
  for (; r != root.end(); ++r, ++f) {
    if (f == file.end() || *f != *r) return false;
  }
  return true;
}

}  // namespace

// --- schema -------------------------------------------------------------------------------------
std::string DefaultWebDir() { return IMHAP_WEB_DIR; }

std::string MotionsSchemaJson(int indent) {
  Json list = Json::array();
  for (const MotionInfo& m : Motions()) {
    Json params = Json::array();
    for (const ParamSpec& p : m.params) {
      Json jp;
      jp["name"] = p.name;
      jp["type"] = p.kind == ParamKind::kNumber    ? "number"
                   : p.kind == ParamKind::kInteger ? "integer"
                   : p.kind == ParamKind::kBoolean ? "boolean"
                                                   : "choice";
      jp["unit"] = p.unit;
      if (p.kind == ParamKind::kChoice) {
        jp["default"] = FormatParamValue(p, p.default_value);
        jp["choices"] = std::vector<std::string>(p.choices.begin(), p.choices.end());
      } else if (p.kind == ParamKind::kBoolean) {
        jp["default"] = p.default_value != 0.0;
      } else {
        if (std::isnan(p.default_value)) {
          jp["default"] = nullptr;  // auto: from the body (the description says how)
        } else {
          jp["default"] = p.default_value;
        }
        jp["min"] = p.min_value;
        jp["max"] = p.max_value;
      }
      jp["description"] = p.description;
      params.push_back(jp);
    }
    list.push_back(Json{{"name", m.name}, {"summary", m.summary}, {"keyframes", m.keyframes}, {"parameters", params}});
  }
  return list.dump(indent);
}

std::string BodiesSchemaJson(int indent) {
  Json list = Json::array();
  for (const BodyPreset& p : BodyPresets()) {
    list.push_back(Json{{"name", p.name}, {"stature", p.stature}, {"mass", p.mass},
                        {"mass_table", p.mass_table}, {"description", p.description}});
  }
  return list.dump(indent);
}

// --- the app ------------------------------------------------------------------------------------
WebApp::WebApp(ServeOptions options) : options_(std::move(options)) {
  if (options_.web_dir.empty()) options_.web_dir = DefaultWebDir();
  std::error_code ec;
  fs::path root = fs::weakly_canonical(fs::absolute(options_.web_dir, ec), ec);
  web_root_ = ec ? options_.web_dir : root.string();
  motions_json_ = MotionsSchemaJson();
  bodies_json_ = BodiesSchemaJson();
}

namespace {

// where a static request maps to under the web folder, or a status (400 bad path, 404)
std::variant<fs::path, int> StaticPath(const std::string& request_path) {
  if (request_path == "/" || request_path.empty()) return fs::path("index.html");
  auto segs = Segments(request_path);
  if (!segs) return 400;
  const std::vector<std::string>& s = *segs;
  fs::path rel;
  std::size_t from = 0;
  if (s.size() == 1 && (s[0] == "index.html")) return fs::path("index.html");
  if (s.size() >= 2 && (s[0] == "src" || s[0] == "css")) {
    rel = s[0];
    from = 1;
  } else if (s.size() >= 4 && s[0] == "vendor" && s[1] == "three" &&
             (s[2] == "build" || (s[2] == "examples" && s[3] == "jsm" && s.size() >= 5))) {
    rel = fs::path("node_modules") / "three";
    from = 2;
  } else {
    return 404;
  }
  for (std::size_t i = from; i < s.size(); ++i) rel /= s[i];
  return rel;
}

}  // namespace

WebResponse WebApp::Handle(const WebRequest& request) const {
  try {
    const std::string& path = request.path;
    const std::string& method = request.method;
    if (request.body.size() > options_.max_body_bytes) {
      return ErrorResponse(413, "the request body has " + std::to_string(request.body.size()) + " bytes (at most " +
                                    std::to_string(options_.max_body_bytes) + ")");
    }
    auto method_not_allowed = [&](std::string_view allowed) {
      WebResponse r = ErrorResponse(405, method + " " + path + ": method not allowed (allowed: " + std::string(allowed) + ")");
      r.headers.emplace_back("Allow", std::string(allowed));
      return r;
    };
    if (path.rfind("/api/", 0) == 0 || path == "/api") {
      const bool get = method == "GET" || method == "HEAD", post = method == "POST";
      if (path == "/api/motions" || path == "/api/bodies") {
        if (!get) return method_not_allowed("GET");
        return JsonResponse(200, path == "/api/motions" ? motions_json_ : bodies_json_);
      }
      if (path == "/api/generate" || path == "/api/plan" || path == "/api/export") {
        if (!post) return method_not_allowed("POST");
        auto parsed = ParseBody(request.body);
        if (auto* f = std::get_if<Failure>(&parsed)) return ToResponse(*f);
        const Json& j = std::get<Json>(parsed);
        if (path == "/api/plan") {
          auto planned = PlanRequest(j);
          if (auto* f = std::get_if<Failure>(&planned)) return ToResponse(*f);
          return JsonResponse(200, PlanJson(std::get<PlanResult>(planned)));
        }
        if (path == "/api/generate") {
          auto r = ParseGenerate(j);
          if (auto* f = std::get_if<Failure>(&r)) return ToResponse(*f);
          auto clip = Generate(std::get<GenerateRequest>(r));
          if (auto* f = std::get_if<Failure>(&clip)) return ToResponse(*f);
          return JsonResponse(200, ClipJson(std::get<Clip>(clip)));
        }
        // export
        std::string format_name = "json";
        for (const auto& [k, v] : request.query) {
          if (k == "format") format_name = v;
        }
        auto format = ClipFormatOf("x." + format_name);
        if (!format || format_name.find('.') != std::string::npos) {
          return ErrorResponse(400, "format '" + format_name + "': expected bvh, json, glb, gltf, fbx, dae or x3d", "format");
        }
        std::optional<Clip> clip;
        if (auto s = j.find("scene"); s != j.end()) {
          if (j.size() != 1) return ErrorResponse(400, "an export of a scene takes only {\"scene\": {...}}", "scene");
          if (!s->is_object()) return ErrorResponse(400, "scene must be an object, not " + TypeName(*s), "scene");
          auto planned = PlanRequest(*s);
          if (auto* f = std::get_if<Failure>(&planned)) return ToResponse(*f);
          clip = std::move(std::get<PlanResult>(planned).plan.clip);
        } else {
          auto r = ParseGenerate(j);
          if (auto* f = std::get_if<Failure>(&r)) return ToResponse(*f);
          auto generated = Generate(std::get<GenerateRequest>(r));
          if (auto* f = std::get_if<Failure>(&generated)) return ToResponse(*f);
          clip = std::move(std::get<Clip>(generated));
        }
        auto bytes = SerializeClip(*clip, *format);
        if (!bytes) return ErrorResponse(422, bytes.error().message, "format");
        WebResponse r;
        r.status = 200;
        const std::string ext(ClipFormatName(*format));
        r.content_type = ext == "json" ? "application/json"
                         : ext == "glb" ? "model/gltf-binary"
                         : ext == "gltf" ? "model/gltf+json"
                         : ext == "bvh" ? "text/plain; charset=utf-8"
                                        : "application/octet-stream";
        r.body = std::move(*bytes);
        const std::string name = j.contains("scene") ? "imhap-plan" : j.contains("motion") && j["motion"].is_string()
                                                                           ? j["motion"].get<std::string>()
                                                                           : "imhap-sequence";
        r.headers.emplace_back("Content-Disposition", "attachment; filename=\"" + name + "." + ext + "\"");
        return r;
      }
      return ErrorResponse(404, "no API route " + path + " (routes: /api/motions, /api/bodies, /api/generate, /api/plan, /api/export)");
    }
    // static files
    auto where = StaticPath(path);
    if (const int* status = std::get_if<int>(&where)) {
      return ErrorResponse(*status, *status == 400 ? "bad path" : "not found: " + path);
    }
    if (method != "GET" && method != "HEAD") return method_not_allowed("GET");
    const fs::path root(web_root_);
    std::error_code ec;
    const fs::path file = fs::weakly_canonical(root / std::get<fs::path>(where), ec);
    if (ec || !Under(file, root)) return ErrorResponse(404, "not found: " + path);
    if (!fs::is_regular_file(file, ec)) return ErrorResponse(404, "not found: " + path);
    auto bytes = ReadFile(file);
    if (!bytes) return ErrorResponse(404, "not found: " + path);
    WebResponse r;
    r.status = 200;
    r.content_type = std::string(ContentType(file.string()));
    r.body = std::move(*bytes);
    r.headers.emplace_back("Cache-Control", "no-cache");
    return r;
  } catch (const std::bad_alloc&) {
    return ErrorResponse(503, "out of memory");
  } catch (const std::exception& e) {
    return ErrorResponse(500, std::string("internal error: ") + e.what());
  } catch (...) {
    return ErrorResponse(500, "internal error");
  }
}

// --- the socket layer ---------------------------------------------------------------------------
struct WebServer::Impl {
  explicit Impl(ServeOptions o) : app(std::move(o)) {}
  WebApp app;
  httplib::Server server;
  int port = -1;
  std::atomic<bool> running{false};
  std::atomic<bool> stop_requested{false};
};

WebServer::WebServer(ServeOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  httplib::Server& s = impl_->server;
  const WebApp* app = &impl_->app;
  s.set_payload_max_length(impl_->app.options().max_body_bytes);
  s.set_keep_alive_max_count(100);
  auto handler = [app](const httplib::Request& req, httplib::Response& res) {
    WebRequest r;
    r.method = req.method;
    r.path = req.path;
    for (const auto& [k, v] : req.params) r.query.emplace_back(k, v);
    r.body = req.body;
    WebResponse out = app->Handle(r);
    res.status = out.status;
    for (const auto& [k, v] : out.headers) res.set_header(k, v);
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_content(std::move(out.body), out.content_type);
  };
  s.Get(".*", handler);
  s.Post(".*", handler);
  s.Put(".*", handler);
  s.Delete(".*", handler);
  s.Patch(".*", handler);
  s.Options(".*", handler);
  s.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
    res.status = 500;
    res.set_content("{\"error\":\"internal error\",\"field\":\"\"}", "application/json");
  });
  s.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty()) return;
    Json j;
    j["error"] = res.status == 413   ? "the request body is too large"
                 : res.status == 404 ? "not found"
                 : res.status == 405 ? "method not allowed"
                                     : "bad request (HTTP " + std::to_string(res.status) + ")";
    j["field"] = "";
    res.set_content(j.dump(), "application/json");
  });
}

WebServer::~WebServer() { Stop(); }

Status WebServer::Bind() {
  const ServeOptions& o = impl_->app.options();
  if (o.port < 0 || o.port > 65535) {
    return MakeError(ErrorCode::kOutOfRange, "port " + std::to_string(o.port) + " is outside [0, 65535]");
  }
  if (o.port == 0) {
    impl_->port = impl_->server.bind_to_any_port(o.host);
  } else {
    impl_->port = impl_->server.bind_to_port(o.host, o.port) ? o.port : -1;
  }
  if (impl_->port <= 0) {
    impl_->port = -1;
    return MakeError(ErrorCode::kIo, "cannot listen on " + o.host + ":" + std::to_string(o.port) +
                                         " (in use, or not an address of this machine)");
  }
  return Status::Ok();
}

int WebServer::port() const { return impl_->port; }

std::string WebServer::url() const {
  const std::string& host = impl_->app.options().host;
  const std::string h = host.find(':') != std::string::npos ? "[" + host + "]" : host;
  return "http://" + h + ":" + std::to_string(impl_->port) + "/";
}

void WebServer::Run() {
  if (impl_->port <= 0 || impl_->stop_requested) return;
  impl_->running = true;
  impl_->server.listen_after_bind();
  impl_->running = false;
}

void WebServer::Stop() {
  impl_->stop_requested = true;
  if (impl_->running) {
    // listen_after_bind may not have marked itself running yet
    for (int i = 0; i < 200 && !impl_->server.is_running() && impl_->running; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  impl_->server.stop();
}

Status Serve(const ServeOptions& options, const std::function<void(const std::string& url)>& on_ready) {
  ServeOptions o = options;
  if (o.web_dir.empty()) o.web_dir = DefaultWebDir();
  std::error_code ec;
  if (!fs::is_regular_file(fs::path(o.web_dir) / "index.html", ec)) {
    return MakeError(ErrorCode::kIo, o.web_dir + ": no index.html (the web folder of the imhap sources, or --web-dir)");
  }
  WebServer server(o);
  if (Status bound = server.Bind(); !bound) return bound;
  if (on_ready) on_ready(server.url());
  server.Run();
  return Status::Ok();
}

}  // namespace imhap
