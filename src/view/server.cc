// The web app's server: the JSON API over the library and the page's static files (server.h).

#include "imhap/view/server.h"

#include "imhap/io/limits.h"

#include <algorithm>
#include <cctype>
#include <atomic>
#include <charconv>
#include <chrono>
#include <limits>
#include <condition_variable>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <string_view>
#include <system_error>
#include <thread>
#include <unordered_map>
#include <variant>

#include <nlohmann/json.hpp>
#include <openssl/evp.h>
#include <openssl/sha.h>
#include <zlib.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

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


Result<Json> ParseBody(const std::string& body) {
  // nesting, members and values bounded before the parser sees the text (the parser recurses, and
  // ordered_json's member lookups are linear)
  if (Status limits = CheckJsonLimits(body, "the request body"); !limits) return Failure{400, limits.error().message, ""};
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

std::string WithThousands(std::int64_t v) {
  std::string digits = std::to_string(v < 0 ? -v : v), out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i && (digits.size() - i) % 3 == 0) out += ' ';
    out += digits[i];
  }
  return v < 0 ? "-" + out : out;
}

// frames < 0: more than the budget, by how much unknown
Failure FrameBudgetFailure(std::int64_t frames, std::int64_t max_frames, bool estimate) {
  const std::string count = frames < 0 ? "more than " + WithThousands(max_frames) : WithThousands(frames);
  const std::string has = !estimate ? "the clip has " : frames < 0 ? "the clip would have " : "the clip would have about ";
  return Failure{422, has + count +
                          " frames, over the budget of " + WithThousands(max_frames) +
                          " frames a request (max_frames): lower fps or the motion's duration",
                 "fps"};
}

// The frames a request would make, estimated before the real generation: every step generated
// alone at a low rate (at most 10 fps, so the estimate costs at most a tenth of the frames it
// counts) for its duration, stopping as soon as the sum is over the budget. Steps that fail alone
// (a carried parameter they lack) count nothing here; the clip is checked again when made.
std::optional<Failure> CheckFrameBudget(const GenerateRequest& r, std::int64_t max_frames) {
  if (max_frames <= 0) return std::nullopt;
  GenerateOptions probe = r.options;
  probe.fps = std::min(r.options.fps, 10.0);
  probe.suggest_ranges = false;
  // a probe never needs more frames than the budget allows at its own rate
  probe.max_frames = 2 * std::int64_t(std::ceil(double(max_frames) * probe.fps / r.options.fps)) + 100;
  double seconds = 0.0;
  for (const SequenceStep& step : r.steps) {
    Expected<Clip> clip = GenerateMotion(step.motion, r.skeleton, step.settings, probe);
    if (!clip) {
      if (clip.error().code == ErrorCode::kLimit) return FrameBudgetFailure(-1, max_frames, true);
      continue;
    }
    seconds += clip->duration();
    const double frames = seconds * r.options.fps + 1.0;
    if (frames > double(max_frames)) return FrameBudgetFailure(std::int64_t(std::llround(frames)), max_frames, true);
  }
  return std::nullopt;
}

Result<Clip> Generate(const GenerateRequest& r, std::int64_t max_frames) {
  if (auto over = CheckFrameBudget(r, max_frames)) return *over;
  GenerateOptions options = r.options;
  options.max_frames = max_frames;
  Expected<Clip> clip = r.sequence ? GenerateSequence(r.skeleton, r.steps, options, r.sequence_options)
                                   : GenerateMotion(r.steps[0].motion, r.skeleton, r.steps[0].settings, options);
  if (!clip && clip.error().code == ErrorCode::kLimit) return Failure{422, clip.error().message, "fps"};
  if (!clip) return GenerationFailure(clip.error(), r);
  if (max_frames > 0 && std::int64_t(clip->frames.size()) > max_frames) {
    return FrameBudgetFailure(std::int64_t(clip->frames.size()), max_frames, false);
  }
  return std::move(*clip);
}

struct PlanResult {
  Scene scene;
  Plan plan;
};

// The fewest frames a plan can have: its way (start, waypoints, goal in a straight line) walked at
// the fastest the scene's walk or crouch-walk settings allow. A scene whose goal is far away is
// refused before the planner allocates its frames; the clip is checked again when made.
std::optional<Failure> CheckPlanFrameBudget(const Scene& scene, std::int64_t max_frames) {
  if (max_frames <= 0) return std::nullopt;
  auto place = [&](const std::optional<std::string>& chair, const Vec2& position) {
    const SceneChair* c = chair ? scene.FindChair(*chair) : nullptr;
    return c ? c->position : position;
  };
  std::vector<Vec2> way{place(scene.start.seated_on, scene.start.position)};
  way.insert(way.end(), scene.waypoints.begin(), scene.waypoints.end());
  way.push_back(place(scene.goal.sit_on, scene.goal.position));
  double length = 0.0;
  for (std::size_t i = 1; i < way.size(); ++i) length += (way[i] - way[i - 1]).norm();
  double fastest = 0.0;  // m/s
  for (const char* name : {"walk", "crouch-walk"}) {
    const MotionInfo* info = FindMotion(name);
    if (info == nullptr) continue;
    std::vector<ParamSetting> settings;
    for (const auto& [motion, set] : scene.motion_settings) {
      if (motion == name) settings.insert(settings.end(), set.begin(), set.end());
    }
    auto values = ResolveParams(info->name, info->params, settings);
    if (!values) return std::nullopt;  // the planner names the bad setting
    double step = 0.0, cadence = 0.0;
    for (std::size_t i = 0; i < info->params.size(); ++i) {
      if (info->params[i].name == "step_length") step = (*values)[i];
      if (info->params[i].name == "cadence") cadence = (*values)[i];
    }
    fastest = std::max(fastest, step * cadence / 60.0);
  }
  if (!(fastest > 0.0) || !std::isfinite(length)) return std::nullopt;
  const double frames = scene.fps * length / fastest;
  if (frames <= double(max_frames)) return std::nullopt;
  char way_text[96];
  std::snprintf(way_text, sizeof way_text, " (%.1f m at most %.2f m/s at %g fps)", length, fastest, scene.fps);
  // (a far goal makes `frames` astronomically large: no float-to-integer overflow)
  const std::int64_t shown = frames >= 9.0e18 ? std::numeric_limits<std::int64_t>::max() : std::int64_t(frames);
  return Failure{422, "the plan would have at least " + WithThousands(shown) + " frames" + way_text +
                          ", over the budget of " + WithThousands(max_frames) + " frames a request (max_frames)",
                 "fps"};
}

Result<PlanResult> PlanRequest(const Json& scene_json, const ServeOptions& limits) {
  if (auto it = scene_json.find("obstacles"); it != scene_json.end() && it->is_array() &&
      it->size() > limits.max_obstacles) {
    return Failure{422, "the scene has " + WithThousands(std::int64_t(it->size())) + " obstacles, over the budget of " +
                            WithThousands(std::int64_t(limits.max_obstacles)) + " a request (max_obstacles)",
                   "obstacles"};
  }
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
  if (auto over = CheckPlanFrameBudget(*scene, limits.max_frames)) return *over;
  auto plan = PlanScene(*scene, *skeleton);
  if (!plan) return Failure{422, plan.error().message, ""};
  if (limits.max_frames > 0 && std::int64_t(plan->clip.frames.size()) > limits.max_frames) {
    return FrameBudgetFailure(std::int64_t(plan->clip.frames.size()), limits.max_frames, false);
  }
  return PlanResult{std::move(*scene), std::move(*plan)};
}

// Sanitizer builds run the same work 5-10 times slower: their time budgets are that much longer,
// so that a request within the budget in a release build is within it in theirs too
#if defined(__SANITIZE_ADDRESS__)
constexpr double kTimeBudgetScale = 10.0;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr double kTimeBudgetScale = 10.0;
#else
constexpr double kTimeBudgetScale = 1.0;
#endif
#else
constexpr double kTimeBudgetScale = 1.0;
#endif

// PlanRequest on a thread of its own, waited for at most plan_deadline_seconds: past it the
// request gets 422 and the plan's thread finishes unobserved (at most max_plans_running at once,
// 429 beyond). The thread owns everything it touches.
Result<PlanResult> PlanWithDeadline(const Json& scene_json, const ServeOptions& limits,
                                    const std::shared_ptr<std::atomic<int>>& running) {
  if (limits.plan_deadline_seconds <= 0) return PlanRequest(scene_json, limits);
  if (running->fetch_add(1) >= limits.max_plans_running) {
    running->fetch_sub(1);
    return Failure{429, "the server is already planning " + std::to_string(limits.max_plans_running) +
                            " scenes (max_plans_running): try again when they finish",
                   ""};
  }
  struct Job {
    std::mutex mutex;
    std::condition_variable done_cv;
    std::optional<Result<PlanResult>> result;
  };
  auto job = std::make_shared<Job>();
  try {
    std::thread([job, running, scene = scene_json, limits] {
      Result<PlanResult> r = Failure{500, "internal error", ""};
      try {
        r = PlanRequest(scene, limits);
      } catch (const std::bad_alloc&) {
        r = Failure{503, "out of memory", ""};
      } catch (...) {
      }
      {
        std::lock_guard<std::mutex> lock(job->mutex);
        job->result = std::move(r);
      }
      running->fetch_sub(1);
      job->done_cv.notify_all();
    }).detach();
  } catch (const std::system_error&) {
    running->fetch_sub(1);
    return Failure{503, "cannot start a planning thread", ""};
  }
  std::unique_lock<std::mutex> lock(job->mutex);
  const double budget = limits.plan_deadline_seconds * kTimeBudgetScale;
  const auto deadline = std::chrono::duration<double>(budget);
  if (!job->done_cv.wait_for(lock, deadline, [&] { return job->result.has_value(); })) {
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%g", budget);
    return Failure{422, std::string("the plan takes longer than the budget of ") + seconds +
                            " s a request (plan_deadline_seconds): fewer obstacles or a shorter way",
                   ""};
  }
  return std::move(*job->result);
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

// The Content-Security-Policy of an HTML page: only this server's scripts, styles, images and
// API, plus the page's own inline scripts (the import map) by their SHA-256; no frames, plugins
// or form posts elsewhere.
std::string PageCsp(std::string_view html) {
  std::string hashes;
  std::size_t at = 0;
  while ((at = html.find("<script", at)) != std::string_view::npos) {
    const std::size_t tag_end = html.find('>', at);
    if (tag_end == std::string_view::npos) break;
    const std::string_view tag = html.substr(at, tag_end - at);
    const std::size_t close = html.find("</script>", tag_end);
    if (close == std::string_view::npos) break;
    if (tag.find(" src=") == std::string_view::npos) {
      const std::string_view body = html.substr(tag_end + 1, close - tag_end - 1);
      unsigned char digest[SHA256_DIGEST_LENGTH];
      SHA256(reinterpret_cast<const unsigned char*>(body.data()), body.size(), digest);
      unsigned char b64[4 * ((SHA256_DIGEST_LENGTH + 2) / 3) + 1];
      const int n = EVP_EncodeBlock(b64, digest, SHA256_DIGEST_LENGTH);
      hashes += " 'sha256-" + std::string(reinterpret_cast<const char*>(b64), std::size_t(n)) + "'";
    }
    at = close + 9;
  }
  return "default-src 'self'; script-src 'self'" + hashes +
         "; style-src 'self'; img-src 'self' data: blob:; connect-src 'self'; object-src 'none'; base-uri 'none'; "
         "form-action 'self'; frame-ancestors 'none'";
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
  plans_running_ = std::make_shared<std::atomic<int>>(0);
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
          auto planned = PlanWithDeadline(j, options_, plans_running_);
          if (auto* f = std::get_if<Failure>(&planned)) return ToResponse(*f);
          return JsonResponse(200, PlanJson(std::get<PlanResult>(planned)));
        }
        if (path == "/api/generate") {
          auto r = ParseGenerate(j);
          if (auto* f = std::get_if<Failure>(&r)) return ToResponse(*f);
          auto clip = Generate(std::get<GenerateRequest>(r), options_.max_frames);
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
          auto planned = PlanWithDeadline(*s, options_, plans_running_);
          if (auto* f = std::get_if<Failure>(&planned)) return ToResponse(*f);
          clip = std::move(std::get<PlanResult>(planned).plan.clip);
        } else {
          auto r = ParseGenerate(j);
          if (auto* f = std::get_if<Failure>(&r)) return ToResponse(*f);
          auto generated = Generate(std::get<GenerateRequest>(r), options_.max_frames);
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
    const fs::path& rel = std::get<fs::path>(where);
    std::error_code ec;
    // three.js must lie inside its own package folder, which may itself be a link (npm
    // workspaces, a shared node_modules); everything else inside the web folder
    const bool vendor = rel.begin() != rel.end() && *rel.begin() == "node_modules";
    const fs::path root = vendor ? fs::weakly_canonical(fs::path(web_root_) / "node_modules" / "three", ec) : fs::path(web_root_);
    if (ec) return ErrorResponse(404, "not found: " + path);
    const fs::path file = fs::weakly_canonical(fs::path(web_root_) / rel, ec);
    if (ec || !Under(file, root)) return ErrorResponse(404, "not found: " + path);
    if (!fs::is_regular_file(file, ec)) return ErrorResponse(404, "not found: " + path);
    auto bytes = ReadFile(file);
    if (!bytes) return ErrorResponse(404, "not found: " + path);
    WebResponse r;
    r.status = 200;
    r.content_type = std::string(ContentType(file.string()));
    r.body = std::move(*bytes);
    r.headers.emplace_back("Cache-Control", "no-cache");
    if (r.content_type.rfind("text/html", 0) == 0) r.headers.emplace_back("Content-Security-Policy", PageCsp(r.body));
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
//
// cpp-httplib 0.11 (Debian's, compiled) gives each connection a worker of an 8-thread pool for as
// long as it is open, with a per-recv timeout and no deadline for a request's head: a few slow
// or idle clients hold every worker. Here httplib keeps parsing, routing and writing, but the
// connections are ours:
//
//   accept (httplib's loop) -> Front: one epoll thread holds every connection between requests
//     and reads a request's head (and a Content-Length body within the limit) into the
//     connection's buffer, closing what is idle or too slow; a complete request goes to
//   a worker pool (GET/HEAD: the light pool; POST and the rest: the heavy one), whose thread runs
//     httplib's process_request on a ConnectionStream (the buffer first, then the socket, every
//     wait bounded by the request's deadline), then hands the connection back to the Front.
//
// So a worker only ever waits for a client that has sent a whole request head.
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::size_t kMaxHeadBytes = 16 * 1024;  // a request line and headers (431 beyond)
constexpr int kKeepAliveMaxCount = 1000;           // requests a connection may carry
// a Content-Length body up to this size is read by the Front before a worker sees the request
// (a slow one holds no worker); larger ones are read by the worker, within the request's deadline,
// so that parked connections hold at most this much each
constexpr std::size_t kFrontBodyBytes = 64 * 1024;

Clock::duration Seconds(double s) { return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s)); }

struct Connection {
  explicit Connection(int fd_) : fd(fd_), since(Clock::now()) {}
  ~Connection() {
    if (fd >= 0) {
      ::shutdown(fd, SHUT_RDWR);
      ::close(fd);
    }
  }
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  int fd;
  std::string in;         // bytes read from the socket that httplib has not consumed yet
  std::size_t in_at = 0;  // of `in`
  Clock::time_point since;  // parked at (idle), or the first byte of the pending request
  bool started = false;     // bytes of the next request have arrived
  int served = 0;
  bool may_gzip = true;  // the peer is another machine (or ServeOptions::gzip_loopback)
  // the request being served (set on the worker thread)
  bool close_after = false;      // a handler answered without reading the body
  bool body_pending = false;     // the request announced a body (drain it a moment before closing)
  std::string accept_encoding;  // the request's, taken away from httplib (it would use Brotli)

  std::string_view pending() const { return std::string_view(in).substr(in_at); }
  void Compact() {
    if (in_at == in.size()) {
      in.clear();
      in_at = 0;
    } else if (in_at > 0) {
      in.erase(0, in_at);
      in_at = 0;
    }
  }
};
using ConnectionPtr = std::unique_ptr<Connection>;

thread_local Connection* tls_connection = nullptr;

bool IEquals(std::string_view a, std::string_view b) {
  return a.size() == b.size() &&
         std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) { return std::tolower((unsigned char)x) == std::tolower((unsigned char)y); });
}

std::string_view Trim(std::string_view v) {
  while (!v.empty() && (v.front() == ' ' || v.front() == '\t')) v.remove_prefix(1);
  while (!v.empty() && (v.back() == ' ' || v.back() == '\t' || v.back() == '\r')) v.remove_suffix(1);
  return v;
}

// Whether the buffered bytes hold a whole request to hand to a worker.
enum class Readiness { kMore, kReady, kHeadTooLarge };
struct Inspection {
  Readiness readiness = Readiness::kMore;
  bool heavy = false;  // not a GET or HEAD
};

Inspection Inspect(std::string_view data, std::size_t max_body) {
  Inspection out;
  const std::size_t end = data.find("\r\n\r\n");
  if (end == std::string_view::npos) {
    out.readiness = data.size() > kMaxHeadBytes ? Readiness::kHeadTooLarge : Readiness::kMore;
    return out;
  }
  if (end > kMaxHeadBytes) {
    out.readiness = Readiness::kHeadTooLarge;
    return out;
  }
  out.heavy = !(data.rfind("GET ", 0) == 0 || data.rfind("HEAD ", 0) == 0);
  out.readiness = Readiness::kReady;
  // a small body of a known length arrives here too (a slow one holds no worker)
  std::optional<std::uint64_t> length;
  std::size_t at = data.find("\r\n") + 2;
  while (at < end + 2) {
    const std::size_t eol = data.find("\r\n", at);
    const std::string_view line = data.substr(at, eol - at);
    at = eol + 2;
    const std::size_t colon = line.find(':');
    if (colon == std::string_view::npos) continue;
    const std::string_view name = Trim(line.substr(0, colon)), value = Trim(line.substr(colon + 1));
    if (IEquals(name, "transfer-encoding") || IEquals(name, "expect")) return out;  // httplib reads it
    if (IEquals(name, "content-length")) {
      std::uint64_t v = 0;
      auto [p, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
      if (ec != std::errc() || p != value.data() + value.size() || length) return out;  // httplib's to judge
      length = v;
    }
  }
  if (!length || *length > std::min(max_body, kFrontBodyBytes)) return out;
  if (data.size() < end + 4 + *length) out.readiness = Readiness::kMore;
  return out;
}

// a short answer written by the Front itself (best effort: the socket is non-blocking)
void SendAndForget(int fd, int status, std::string_view reason, std::string_view message) {
  Json j;
  j["error"] = std::string(message);
  j["field"] = "";
  const std::string body = j.dump();
  const std::string text = "HTTP/1.1 " + std::to_string(status) + " " + std::string(reason) +
                           "\r\nContent-Type: application/json\r\nConnection: close\r\nContent-Length: " +
                           std::to_string(body.size()) + "\r\n\r\n" + body;
  [[maybe_unused]] ssize_t n = ::send(fd, text.data(), text.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
}

// httplib's Stream over a Connection: the buffered bytes first, then the socket; every wait ends
// at the request's deadline (reads) or the answer's (writes), and after io_timeout.
class ConnectionStream final : public httplib::Stream {
 public:
  ConnectionStream(Connection& c, Clock::time_point read_deadline, Clock::time_point write_deadline, Clock::duration io)
      : c_(c), read_deadline_(read_deadline), write_deadline_(write_deadline), io_(io) {}

  bool is_readable() const override { return !c_.pending().empty() || Wait(POLLIN, read_deadline_); }
  bool is_writable() const override { return Wait(POLLOUT, write_deadline_); }

  ssize_t read(char* ptr, size_t size) override {
    if (c_.pending().empty()) {
      c_.in.clear();
      c_.in_at = 0;
      char buf[16384];
      for (;;) {
        const ssize_t n = ::recv(c_.fd, buf, sizeof buf, 0);
        if (n > 0) {
          c_.in.assign(buf, std::size_t(n));
          break;
        }
        if (n == 0) return 0;
        if (errno == EINTR) continue;
        if ((errno != EAGAIN && errno != EWOULDBLOCK) || !Wait(POLLIN, read_deadline_)) return -1;
      }
    }
    const std::size_t k = std::min(size, c_.pending().size());
    std::memcpy(ptr, c_.in.data() + c_.in_at, k);
    c_.in_at += k;
    return ssize_t(k);
  }

  ssize_t write(const char* ptr, size_t size) override {
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = ::send(c_.fd, ptr + done, size - done, MSG_NOSIGNAL);
      if (n > 0) {
        done += std::size_t(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK) && Wait(POLLOUT, write_deadline_)) continue;
      return -1;
    }
    return ssize_t(size);
  }
  using httplib::Stream::write;

  void get_remote_ip_and_port(std::string& ip, int& port) const override { Name(true, ip, port); }
  void get_local_ip_and_port(std::string& ip, int& port) const override { Name(false, ip, port); }
  socket_t socket() const override { return c_.fd; }

 private:
  bool Wait(short events, Clock::time_point deadline) const {
    for (;;) {
      const auto left = std::min(deadline - Clock::now(), io_);
      if (left <= Clock::duration::zero()) return false;
      pollfd p{c_.fd, events, 0};
      const int ms = int(std::chrono::ceil<std::chrono::milliseconds>(left).count());
      const int r = ::poll(&p, 1, ms);
      if (r > 0) return true;
      if (r == 0) return false;
      if (errno != EINTR) return false;
    }
  }
  void Name(bool peer, std::string& ip, int& port) const {
    sockaddr_storage addr{};
    socklen_t len = sizeof addr;
    const int r = peer ? ::getpeername(c_.fd, reinterpret_cast<sockaddr*>(&addr), &len)
                       : ::getsockname(c_.fd, reinterpret_cast<sockaddr*>(&addr), &len);
    ip.clear();
    port = -1;
    if (r != 0) return;
    char host[NI_MAXHOST], serv[NI_MAXSERV];
    if (::getnameinfo(reinterpret_cast<sockaddr*>(&addr), len, host, sizeof host, serv, sizeof serv,
                      NI_NUMERICHOST | NI_NUMERICSERV) == 0) {
      ip = host;
      port = std::atoi(serv);
    }
  }

  Connection& c_;
  Clock::time_point read_deadline_, write_deadline_;
  Clock::duration io_;
};

// Threads that serve connections with a whole request buffered; a bounded queue.
class WorkerPool {
 public:
  using Work = std::function<void(ConnectionPtr)>;
  WorkerPool(int threads, std::size_t max_queue, Work work) : max_queue_(max_queue), work_(std::move(work)) {
    for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { Loop(); });
  }
  ~WorkerPool() { Stop(); }
  // false (the connection left with the caller) when the queue is full or the pool stopped
  bool Push(ConnectionPtr& c) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stop_ || queue_.size() >= max_queue_) return false;
      queue_.push_back(std::move(c));
    }
    cv_.notify_one();
    return true;
  }
  void Stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stop_ && threads_.empty()) return;
      stop_ = true;
    }
    cv_.notify_all();
    for (std::thread& t : threads_) t.join();
    threads_.clear();
    queue_.clear();
  }

 private:
  void Loop() {
    for (;;) {
      ConnectionPtr c;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [&] { return stop_ || !queue_.empty(); });
        if (stop_) return;
        c = std::move(queue_.front());
        queue_.pop_front();
      }
      work_(std::move(c));
    }
  }
  std::size_t max_queue_;
  Work work_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<ConnectionPtr> queue_;
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

// The epoll thread that holds every connection between requests (server.cc, above).
class Front {
 public:
  using Dispatch = std::function<void(ConnectionPtr, bool heavy)>;
  Front(const ServeOptions& o, Dispatch dispatch) : options_(o), dispatch_(std::move(dispatch)) {}
  ~Front() {
    Stop();
    // closed only here: a worker may still Wake() after Stop
    if (epoll_ >= 0) ::close(epoll_);
    if (wake_ >= 0) ::close(wake_);
  }

  bool Start() {
    epoll_ = ::epoll_create1(EPOLL_CLOEXEC);
    wake_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (epoll_ < 0 || wake_ < 0) return false;
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.fd = wake_;
    if (::epoll_ctl(epoll_, EPOLL_CTL_ADD, wake_, &ev) != 0) return false;
    thread_ = std::thread([this] { Loop(); });
    return true;
  }
  void Stop() {
    stop_ = true;
    Wake();
    if (thread_.joinable()) thread_.join();
    connections_.clear();
    std::lock_guard<std::mutex> lock(mutex_);
    inbox_.clear();
  }
  // from any thread: a new connection, or one back from a worker
  void Park(ConnectionPtr c) {
    if (stop_) return;  // closes it
    {
      std::lock_guard<std::mutex> lock(mutex_);
      inbox_.push_back(std::move(c));
    }
    Wake();
  }
  std::size_t open() const { return open_.load(); }

 private:
  void Wake() {
    if (wake_ >= 0) {
      const std::uint64_t one = 1;
      [[maybe_unused]] ssize_t n = ::write(wake_, &one, sizeof one);
    }
  }

  void Loop() {
    epoll_event events[64];
    auto last_sweep = Clock::now();
    while (!stop_) {
      const int n = ::epoll_wait(epoll_, events, 64, 100);
      for (int i = 0; i < n && !stop_; ++i) {
        const int fd = events[i].data.fd;
        if (fd == wake_) {
          std::uint64_t count;
          [[maybe_unused]] ssize_t r = ::read(wake_, &count, sizeof count);
          Adopt();
          continue;
        }
        auto it = connections_.find(fd);
        if (it != connections_.end()) Readable(it);
      }
      const auto now = Clock::now();
      if (now - last_sweep >= std::chrono::milliseconds(100)) {
        Sweep(now);
        last_sweep = now;
      }
    }
  }

  void Adopt() {
    std::vector<ConnectionPtr> inbox;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      inbox.swap(inbox_);
    }
    for (ConnectionPtr& c : inbox) {
      c->Compact();
      c->since = Clock::now();
      c->started = !c->in.empty();
      // a pipelined request may be here already
      const Inspection look = Inspect(c->pending(), options_.max_body_bytes);
      if (look.readiness == Readiness::kReady) {
        dispatch_(std::move(c), look.heavy);
        continue;
      }
      epoll_event ev{};
      ev.events = EPOLLIN | EPOLLRDHUP;
      ev.data.fd = c->fd;
      if (::epoll_ctl(epoll_, EPOLL_CTL_ADD, c->fd, &ev) != 0) continue;  // closes it
      const int fd = c->fd;
      connections_[fd] = std::move(c);
      ++open_;
      if (int(connections_.size()) > options_.max_connections) CloseOldestIdle();
    }
  }

  using Map = std::unordered_map<int, ConnectionPtr>;
  ConnectionPtr Take(Map::iterator it) {
    ConnectionPtr c = std::move(it->second);
    connections_.erase(it);
    ::epoll_ctl(epoll_, EPOLL_CTL_DEL, c->fd, nullptr);
    --open_;
    return c;
  }

  void Readable(Map::iterator it) {
    Connection& c = *it->second;
    const std::size_t cap = kMaxHeadBytes + kFrontBodyBytes + 4;
    char buf[16384];
    for (;;) {
      const ssize_t n = ::recv(c.fd, buf, sizeof buf, 0);
      if (n > 0) {
        if (!c.started) {
          c.started = true;
          c.since = Clock::now();
        }
        c.in.append(buf, std::size_t(n));
        if (c.in.size() > cap) break;
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
      Take(it);  // closed by the client, or an error: close
      return;
    }
    const Inspection look = Inspect(c.pending(), options_.max_body_bytes);
    if (look.readiness == Readiness::kReady) {
      dispatch_(Take(it), look.heavy);
    } else if (look.readiness == Readiness::kHeadTooLarge) {
      SendAndForget(c.fd, 431, "Request Header Fields Too Large",
                    "the request's head is over " + std::to_string(kMaxHeadBytes) + " bytes");
      Take(it);
    }
  }

  void Sweep(Clock::time_point now) {
    const auto idle = Seconds(options_.idle_timeout_seconds), request = Seconds(options_.request_timeout_seconds);
    for (auto it = connections_.begin(); it != connections_.end();) {
      Connection& c = *it->second;
      auto next = std::next(it);
      if (c.started && now - c.since > request) {
        char text[128];
        std::snprintf(text, sizeof text, "the request did not arrive within %g s (request_timeout_seconds)",
                      options_.request_timeout_seconds);
        SendAndForget(c.fd, 408, "Request Timeout", text);
        Take(it);
      } else if (!c.started && now - c.since > idle) {
        Take(it);
      }
      it = next;
    }
  }

  // the idle connection parked longest (or, when none is idle, the slowest request)
  void CloseOldestIdle() {
    auto oldest = connections_.end();
    auto rank = [](const Connection& c) { return std::make_pair(c.started, c.since); };
    for (auto it = connections_.begin(); it != connections_.end(); ++it) {
      if (oldest == connections_.end() || rank(*it->second) < rank(*oldest->second)) oldest = it;
    }
    if (oldest != connections_.end()) Take(oldest);
  }

  const ServeOptions& options_;
  Dispatch dispatch_;
  int epoll_ = -1, wake_ = -1;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::mutex mutex_;
  std::vector<ConnectionPtr> inbox_;
  Map connections_;
  std::atomic<std::size_t> open_{0};
};

// httplib's accept loop hands each socket to a TaskQueue; this one runs the task at once (it only
// parks the socket in the Front).
class InlineQueue final : public httplib::TaskQueue {
 public:
  void enqueue(std::function<void()> fn) override { fn(); }
  void shutdown() override {}
};

// --- headers, origin and compression ---------------------------------------------------------

// "127.0.0.1:8080" -> host "127.0.0.1", port "8080"; "[::1]:8080" -> "::1", "8080"
bool SplitHost(std::string_view value, std::string& host, std::string& port) {
  if (value.empty()) return false;
  if (value.front() == '[') {
    const std::size_t close = value.find(']');
    if (close == std::string_view::npos) return false;
    host = std::string(value.substr(1, close - 1));
    const std::string_view rest = value.substr(close + 1);
    if (!rest.empty() && rest.front() != ':') return false;
    port = rest.empty() ? "" : std::string(rest.substr(1));
    return true;
  }
  const std::size_t colon = value.rfind(':');
  if (colon != std::string_view::npos && value.find(':') != colon) return false;  // bare IPv6
  host = std::string(value.substr(0, colon));
  port = colon == std::string_view::npos ? "" : std::string(value.substr(colon + 1));
  return true;
}

bool IsIpLiteral(const std::string& host) {
  in6_addr a6;
  in_addr a4;
  return ::inet_pton(AF_INET, host.c_str(), &a4) == 1 || ::inet_pton(AF_INET6, host.c_str(), &a6) == 1;
}

// DNS rebinding: a page of another site that got its name pointed at 127.0.0.1 sends its own
// Host. Only an IP address, localhost or the bound host name, with our port, is this server.
bool HostAllowed(const std::string& value, const std::string& bound_host, int port) {
  std::string host, port_text;
  if (!SplitHost(value, host, port_text)) return false;
  const std::string expected_port = std::to_string(port);
  if (!(port_text == expected_port || (port_text.empty() && port == 80))) return false;
  return IEquals(host, "localhost") || IsIpLiteral(host) || IEquals(host, bound_host);
}

bool IsCompressible(const std::string& content_type) {
  return content_type.rfind("text/", 0) == 0 || content_type.rfind("application/json", 0) == 0 ||
         content_type.rfind("image/svg+xml", 0) == 0 || content_type.rfind("model/gltf+json", 0) == 0;
}

bool AcceptsGzip(std::string_view accept_encoding) {
  std::size_t at = 0;
  while (at <= accept_encoding.size()) {
    std::size_t comma = accept_encoding.find(',', at);
    if (comma == std::string_view::npos) comma = accept_encoding.size();
    std::string_view item = Trim(accept_encoding.substr(at, comma - at));
    const std::size_t semi = item.find(';');
    const std::string_view coding = Trim(item.substr(0, semi));
    if (IEquals(coding, "gzip")) {
      if (semi == std::string_view::npos) return true;
      const std::string_view q = Trim(item.substr(semi + 1));
      return !(q == "q=0" || q == "q=0.0" || q == "q=0.00" || q == "q=0.000");
    }
    at = comma + 1;
  }
  return false;
}

// gzip at zlib's fastest level (~150 MB/s; httplib would use Brotli at its slowest, ~0.5 MB/s)
std::optional<std::string> Gzip(const std::string& data) {
  z_stream z{};
  if (deflateInit2(&z, 1, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) return std::nullopt;
  std::string out;
  out.resize(deflateBound(&z, uLong(data.size())));
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = uInt(data.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = uInt(out.size());
  const int r = deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  if (r != Z_STREAM_END) return std::nullopt;
  return out;
}

constexpr std::size_t kCompressFrom = 1400;  // smaller answers fit a packet as they are

constexpr std::string_view kDefaultCsp = "default-src 'none'; frame-ancestors 'none'";

void Answer(WebResponse out, httplib::Response& res) {
  res.status = out.status;
  bool csp = false;
  for (const auto& [k, v] : out.headers) {
    res.set_header(k.c_str(), v);
    csp = csp || k == "Content-Security-Policy";
  }
  if (!csp) res.set_header("Content-Security-Policy", std::string(kDefaultCsp));
  const Connection* c = tls_connection;
  if (c && c->may_gzip && out.body.size() >= kCompressFrom && IsCompressible(out.content_type) &&
      AcceptsGzip(c->accept_encoding)) {
    if (auto z = Gzip(out.body)) {
      res.set_header("Content-Encoding", "gzip");
      res.set_header("Vary", "Accept-Encoding");
      res.set_content(std::move(*z), out.content_type.c_str());
      return;
    }
  }
  res.set_content(std::move(out.body), out.content_type.c_str());
}

void Refuse(httplib::Response& res, int status, const std::string& message, const std::string& field, bool close) {
  WebResponse out = ErrorResponse(status, message, field);
  if (close) {
    out.headers.emplace_back("Connection", "close");
    if (tls_connection) tls_connection->close_after = true;
  }
  Answer(std::move(out), res);
}

std::string MediaType(const std::string& content_type) {
  std::string t(Trim(std::string_view(content_type).substr(0, content_type.find(';'))));
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
  return t;
}

WebRequest ToWebRequest(const httplib::Request& req) {
  WebRequest r;
  r.method = req.method;
  r.path = req.path;
  for (const auto& [k, v] : req.params) r.query.emplace_back(k, v);
  return r;
}

// Why this request may not be served, before its body is read: a foreign Host, a cross-origin
// POST, a body that is not JSON, an encoding or length we cannot bound.
std::optional<std::pair<int, std::pair<std::string, std::string>>> Screen(const httplib::Request& req,
                                                                          const ServeOptions& o, int port) {
  auto refuse = [](int status, std::string message, std::string field) {
    return std::make_optional(std::make_pair(status, std::make_pair(std::move(message), std::move(field))));
  };
  if (!req.has_header("Host")) return refuse(400, "the request has no Host header", "Host");
  const std::string host = req.get_header_value("Host");
  if (!HostAllowed(host, o.host, port)) {
    return refuse(421, "Host '" + host + "' is not this server (only 127.0.0.1, localhost, [::1], an IP address or '" +
                           o.host + "', with port " + std::to_string(port) + ": a guard against DNS rebinding)",
                  "Host");
  }
  if (req.method == "GET" || req.method == "HEAD") return std::nullopt;
  // a state-changing request: only from our own page
  if (req.has_header("Origin")) {
    const std::string origin = req.get_header_value("Origin");
    if (origin != "http://" + host) {
      return refuse(403, "cross-origin request from '" + origin + "' refused (only pages of http://" + host + " may post)",
                    "Origin");
    }
  }
  if (req.has_header("Sec-Fetch-Site")) {
    const std::string site = req.get_header_value("Sec-Fetch-Site");
    if (site != "same-origin" && site != "none") {
      return refuse(403, "cross-site request (Sec-Fetch-Site: " + site + ") refused", "Sec-Fetch-Site");
    }
  }
  if (req.method == "POST" && MediaType(req.get_header_value("Content-Type")) != "application/json") {
    return refuse(415, "Content-Type '" + req.get_header_value("Content-Type") +
                           "' refused: a POST must be application/json (forms and text/plain posts of other sites are not served)",
                  "Content-Type");
  }
  if (req.has_header("Content-Encoding")) {
    const std::string e = MediaType(req.get_header_value("Content-Encoding"));
    if (e != "gzip" && e != "deflate" && e != "br" && e != "identity") {
      return refuse(415, "Content-Encoding '" + req.get_header_value("Content-Encoding") +
                             "' is not supported (gzip, deflate, br or none)",
                    "Content-Encoding");
    }
  }
  if (req.has_header("Transfer-Encoding") && !IEquals(req.get_header_value("Transfer-Encoding"), "chunked")) {
    return refuse(501, "Transfer-Encoding '" + req.get_header_value("Transfer-Encoding") + "' is not supported (chunked or none)",
                  "Transfer-Encoding");
  }
  if (req.has_header("Content-Length")) {
    const std::string v = req.get_header_value("Content-Length");
    std::uint64_t n = 0;
    auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
    if (ec != std::errc() || p != v.data() + v.size()) return refuse(400, "Content-Length '" + v + "' is not a number", "Content-Length");
    if (n > o.max_body_bytes) {
      return refuse(413, "the request body has " + v + " bytes, over the limit of " + std::to_string(o.max_body_bytes) +
                             " (max_body_bytes)", "");
    }
  }
  return std::nullopt;
}

// whether a connection comes from this machine (127.0.0.0/8, ::1, ::ffff:127.0.0.0/104)
bool IsLoopbackPeer(int fd) {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  if (::getpeername(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) return false;
  if (addr.ss_family == AF_INET) {
    return (ntohl(reinterpret_cast<const sockaddr_in*>(&addr)->sin_addr.s_addr) >> 24) == 127;
  }
  if (addr.ss_family == AF_INET6) {
    const in6_addr& a = reinterpret_cast<const sockaddr_in6*>(&addr)->sin6_addr;
    return IN6_IS_ADDR_LOOPBACK(&a) || (IN6_IS_ADDR_V4MAPPED(&a) && a.s6_addr[12] == 127);
  }
  return false;
}

// the reason an address cannot be bound: bind a probe socket the way httplib does
std::string BindFailure(const std::string& host, int port) {
  addrinfo hints{}, *info = nullptr;
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  const std::string service = std::to_string(port);
  if (::getaddrinfo(host.c_str(), service.c_str(), &hints, &info) != 0 || info == nullptr) {
    return "not an address of this machine";
  }
  std::string why = "cannot bind";
  for (addrinfo* a = info; a; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) continue;
    int yes = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    const int r = ::bind(fd, a->ai_addr, a->ai_addrlen);
    const int err = errno;
    ::close(fd);
    if (r == 0) continue;
    why = err == EADDRINUSE      ? "address in use (another server listens there: stop it or choose another --port)"
          : err == EADDRNOTAVAIL ? "not an address of this machine"
          : err == EACCES        ? "permission denied (ports below 1024 need privileges)"
                                 : std::string(std::strerror(err));
    break;
  }
  ::freeaddrinfo(info);
  return why;
}

}  // namespace

// httplib's Server with our connections (above).
class HttpServer final : public httplib::Server {
 public:
  explicit HttpServer(const ServeOptions& o)
      : options_(o),
        front_(options_, [this](ConnectionPtr c, bool heavy) { Dispatch(std::move(c), heavy); }) {
    new_task_queue = [] { return new InlineQueue; };
    // no SO_REUSEPORT (httplib's default): a second server on the port must fail to bind
    set_socket_options([](socket_t sock) {
      int yes = 1;
      ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    });
    set_tcp_nodelay(true);
    set_keep_alive_max_count(kKeepAliveMaxCount);
    set_keep_alive_timeout(std::max<time_t>(1, time_t(options_.idle_timeout_seconds)));
  }
  ~HttpServer() override { Shutdown(); }

  // after a bind: httplib listens with a backlog of 5; raise it
  void RaiseBacklog() {
    const socket_t sock = svr_sock_;
    if (sock != INVALID_SOCKET) ::listen(sock, SOMAXCONN);
  }
  bool Start() {
    const int hw = int(std::max(2u, std::thread::hardware_concurrency()));
    light_ = std::make_unique<WorkerPool>(4, 256, [this](ConnectionPtr c) { Work(std::move(c)); });
    heavy_ = std::make_unique<WorkerPool>(hw, 64, [this](ConnectionPtr c) { Work(std::move(c)); });
    return front_.Start();
  }
  void Shutdown() {
    std::lock_guard<std::mutex> lock(shutdown_mutex_);
    stopping_ = true;
    front_.Stop();
    if (light_) light_->Stop();
    if (heavy_) heavy_->Stop();
    front_.Stop();  // what the workers handed back meanwhile
  }
  std::size_t open_connections() const { return front_.open(); }

 private:
  bool process_and_close_socket(socket_t sock) override {
    const int flags = ::fcntl(sock, F_GETFL, 0);
    ::fcntl(sock, F_SETFL, flags | O_NONBLOCK);
    int yes = 1;
    ::setsockopt(sock, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
    auto c = std::make_unique<Connection>(sock);
    c->may_gzip = options_.gzip_loopback || !IsLoopbackPeer(sock);
    if (stopping_) return false;  // closes it
    front_.Park(std::move(c));
    return true;
  }

  void Dispatch(ConnectionPtr c, bool heavy) {
    WorkerPool* pool = heavy ? heavy_.get() : light_.get();
    if (pool && pool->Push(c)) return;
    if (c) SendAndForget(c->fd, 503, "Service Unavailable", "the server is busy: too many requests are waiting, try again");
  }

  void Work(ConnectionPtr c) {
    const auto now = Clock::now();
    const auto io = Seconds(options_.io_timeout_seconds);
    ConnectionStream stream(*c, now + Seconds(options_.request_timeout_seconds),
                            now + Seconds(options_.request_timeout_seconds + 30.0), io);
    c->close_after = false;
    c->body_pending = false;
    c->accept_encoding.clear();
    tls_connection = c.get();
    const bool last = c->served + 1 >= kKeepAliveMaxCount || stopping_;
    bool closed = false;
    bool ok = false;
    try {
      ok = process_request(stream, last, closed, [](httplib::Request& req) {
        // compression is ours (Answer): httplib would compress with Brotli at its slowest level
        if (tls_connection) {
        tls_connection->accept_encoding = req.get_header_value("Accept-Encoding");
        tls_connection->body_pending = req.has_header("Transfer-Encoding") ||
                                       (req.has_header("Content-Length") && req.get_header_value("Content-Length") != "0");
      }
        req.headers.erase("Accept-Encoding");
      });
    } catch (...) {
      ok = false;
    }
    tls_connection = nullptr;
    ++c->served;
    if (c->close_after && c->body_pending) LingeringClose(*c);
    if (!ok || closed || last || c->close_after || stopping_) return;  // closes it
    front_.Park(std::move(c));
  }

  // after an answer that left the body unread: stop writing and read what the client still sends
  // for a moment, so that closing does not reset the connection before it reads the answer
  static void LingeringClose(Connection& c) {
    ::shutdown(c.fd, SHUT_WR);
    const auto until = Clock::now() + std::chrono::milliseconds(250);
    char buf[16384];
    std::size_t drained = 0;
    while (drained < (std::size_t(8) << 20)) {
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(until - Clock::now()).count();
      if (left <= 0) break;
      pollfd p{c.fd, POLLIN, 0};
      if (::poll(&p, 1, int(left)) <= 0) break;
      const ssize_t n = ::recv(c.fd, buf, sizeof buf, 0);
      if (n <= 0) break;
      drained += std::size_t(n);
    }
  }

  ServeOptions options_;
  Front front_;
  std::unique_ptr<WorkerPool> light_, heavy_;
  std::atomic<bool> stopping_{false};
  std::mutex shutdown_mutex_;
};

struct WebServer::Impl {
  explicit Impl(ServeOptions o) : app(o), server(app.options()) {}
  WebApp app;
  HttpServer server;
  int port = -1;
  std::atomic<bool> running{false};
  std::atomic<bool> stop_requested{false};
};

WebServer::WebServer(ServeOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  HttpServer& s = impl_->server;
  const WebApp* app = &impl_->app;
  Impl* impl = impl_.get();
  s.set_payload_max_length(app->options().max_body_bytes);
  s.set_default_headers({{"X-Content-Type-Options", "nosniff"},
                         {"X-Frame-Options", "DENY"},
                         {"Referrer-Policy", "no-referrer"},
                         {"Cross-Origin-Opener-Policy", "same-origin"},
                         {"Cross-Origin-Resource-Policy", "same-origin"}});
  // every request but a POST is answered here, before httplib would read a body
  s.set_pre_routing_handler([app, impl](const httplib::Request& req, httplib::Response& res) {
    if (auto refused = Screen(req, app->options(), impl->port)) {
      Refuse(res, refused->first, refused->second.first, refused->second.second, true);
      return httplib::Server::HandlerResponse::Handled;
    }
    if (req.method == "POST") return httplib::Server::HandlerResponse::Unhandled;
    WebRequest r = ToWebRequest(req);
    Answer(app->Handle(r), res);
    // a body of another method is never read: close after the answer
    if (tls_connection && ((req.has_header("Content-Length") && req.get_header_value("Content-Length") != "0") ||
                           req.has_header("Transfer-Encoding"))) {
      res.set_header("Connection", "close");
      tls_connection->close_after = true;
    }
    return httplib::Server::HandlerResponse::Handled;
  });
  // POST: the body read as it streams (and as it inflates), never more than max_body_bytes
  s.Post(".*", [app](const httplib::Request& req, httplib::Response& res, const httplib::ContentReader& reader) {
    const std::size_t max = app->options().max_body_bytes;
    WebRequest r = ToWebRequest(req);
    bool too_large = false;
    const bool read = reader([&](const char* data, size_t n) {
      if (r.body.size() + n > max) {
        too_large = true;
        return false;
      }
      r.body.append(data, n);
      return true;
    });
    if (too_large) {
      const bool encoded = req.has_header("Content-Encoding");
      Refuse(res, 413, std::string("the request body is over the limit of ") + std::to_string(max) + " bytes" +
                           (encoded ? " once inflated" : "") + " (max_body_bytes)",
             "", true);
      return;
    }
    if (!read) {
      Refuse(res, 400, "the request body could not be read (it ended early, or its chunks or compressed data are malformed)", "", true);
      return;
    }
    Answer(app->Handle(r), res);
  });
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
                 : res.status == 414 ? "the request's URI is too long"
                                     : "bad request (HTTP " + std::to_string(res.status) + ")";
    j["field"] = "";
    res.set_content(j.dump(), "application/json");
  });
}

WebServer::~WebServer() {
  Stop();
  impl_->server.Shutdown();
}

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
    return MakeError(ErrorCode::kIo, "cannot listen on " + o.host + ":" + std::to_string(o.port) + ": " + BindFailure(o.host, o.port));
  }
  impl_->server.RaiseBacklog();
  return Status::Ok();
}

int WebServer::port() const { return impl_->port; }

std::string WebServer::url() const {
  const std::string& host = impl_->app.options().host;
  const std::string h = host.find(':') != std::string::npos ? "[" + host + "]" : host;
  return "http://" + h + ":" + std::to_string(impl_->port) + "/";
}

void WebServer::Run() {
  // running first, then the stop check: a Stop() in between either sees running (and waits for
  // the listener) or is seen here, so no stop is lost
  impl_->running = true;
  if (impl_->port <= 0 || impl_->stop_requested) {
    impl_->running = false;
    return;
  }
  if (impl_->server.Start()) impl_->server.listen_after_bind();
  impl_->server.Shutdown();
  impl_->running = false;
}

void WebServer::Stop() {
  impl_->stop_requested = true;
  // listen_after_bind may not have marked itself running yet (httplib's stop() is a no-op until
  // then): wait for it, or for Run to give up, however long a loaded machine takes
  while (impl_->running && !impl_->server.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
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
