#include "imhap/io/scene_json.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <span>

#include "imhap/core/format.h"
#include "imhap/motion/motion.h"
#include "json_util.h"

namespace imhap {

namespace {

using detail::FieldError;
using detail::Json;
using detail::Member;

// allowed ranges (docs/scenes.md)
constexpr double kMinMargin = 0.0, kMaxMargin = 0.5;          // m
constexpr double kMaxSeatHeight = 1.5;                        // m, and > 0
constexpr double kMinSeatDepth = 0.2, kMaxSeatDepth = 1.0;    // m
constexpr double kMinSeatWidth = 0.2, kMaxSeatWidth = 2.0;    // m
constexpr double kMinBackHeight = 0.0, kMaxBackHeight = 1.5;  // m

using Keys = std::span<const std::string_view>;

constexpr std::array<std::string_view, 10> kSceneKeys = {"body",      "fps",       "margin", "start",   "goal",
                                                         "waypoints", "obstacles", "chairs", "motions", "description"};
constexpr std::array<std::string_view, 3> kStartKeys = {"seated_on", "position", "heading"};
constexpr std::array<std::string_view, 3> kGoalKeys = {"sit_on", "position", "heading"};
constexpr std::array<std::string_view, 5> kObstacleKeys = {"name", "kind", "center", "size", "yaw"};
constexpr std::array<std::string_view, 7> kChairKeys = {"name",       "position",   "facing",     "seat_height",
                                                        "seat_depth", "seat_width", "back_height"};

std::string Join(Keys names) {
  std::string text;
  for (std::string_view name : names) text += (text.empty() ? "" : ", ") + std::string(name);
  return text;
}

std::string Child(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

std::string ItemPath(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

// "found string", "found an array of 3"
std::string Found(const Json& j) {
  if (j.is_array()) return j.empty() ? "found an empty array" : "found an array of " + std::to_string(j.size());
  return "found " + std::string(j.type_name());
}

// every key of the object j is one of `keys`
Status CheckKeys(const Json& j, Keys keys, const std::string& source, const std::string& path) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (std::find(keys.begin(), keys.end(), it.key()) == keys.end()) {
      return FieldError(source, Child(path, it.key()), "unknown key (keys: " + Join(keys) + ")");
    }
  }
  return Status::Ok();
}

// a number in [lo, hi] (or (lo, hi] when lo_open), else an error naming the value and the range
Expected<double> GetInRange(const Json& j, const std::string& source, const std::string& path, double lo, double hi,
                            bool lo_open, const std::string& unit) {
  auto v = detail::GetNumber(j, source, path);
  if (!v) return v.error();
  if ((lo_open ? *v <= lo : *v < lo) || *v > hi) {
    const std::string u = unit.empty() ? "" : " " + unit;
    return FieldError(source, path,
                      FormatExact(*v) + u + " is outside " + (lo_open ? "(" : "[") + FormatNumber(lo) + ", " +
                          FormatNumber(hi) + "]" + u);
  }
  return *v;
}

// an angle in degrees, returned in radians
Expected<double> GetAngle(const Json& j, const std::string& source, const std::string& path) {
  auto v = detail::GetNumber(j, source, path);
  if (!v) return v.error();
  return DegreesToRadians(*v);
}

// a ground position [x, z]
Expected<Vec2> GetPosition(const Json& j, const std::string& source, const std::string& path) {
  if (!j.is_array() || j.size() != 2) return FieldError(source, path, "expected [x, z] (2 numbers), " + Found(j));
  Vec2 p;
  for (int i = 0; i < 2; ++i) {
    auto x = detail::GetNumber(j[i], source, ItemPath(path, i));
    if (!x) return x.error();
    p[i] = *x;
  }
  return p;
}

// a box centre or size [x, y, z]
Expected<Vec3> GetTriple(const Json& j, const std::string& source, const std::string& path) {
  if (!j.is_array() || j.size() != 3) return FieldError(source, path, "expected [x, y, z] (3 numbers), " + Found(j));
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    auto x = detail::GetNumber(j[i], source, ItemPath(path, i));
    if (!x) return x.error();
    v[i] = *x;
  }
  return v;
}

Expected<std::string> GetName(const Json& j, const std::string& source, const std::string& path, const char* what) {
  if (!j.is_string()) return FieldError(source, path, std::string("expected ") + what + ", " + Found(j));
  std::string name = j.get<std::string>();
  if (name.empty()) return FieldError(source, path, std::string("expected ") + what + ", found an empty string");
  return name;
}

// the member `key` of j, which must be there
Expected<const Json*> Require(const Json& j, const char* key, const std::string& source, const std::string& path,
                              const std::string& expected) {
  const Json* member = Member(j, key);
  if (member == nullptr) return FieldError(source, Child(path, key), "missing: expected " + expected);
  return member;
}

// names are unique across obstacles and chairs; `names` maps each name to its item's path
Status CheckUnique(const std::string& name, const std::string& path, std::map<std::string, std::string>* names,
                   const std::string& source) {
  auto [it, inserted] = names->emplace(name, path);
  if (!inserted) {
    return FieldError(
        source, path + ".name",
        "'" + name + "' is already the name of " + it->second + " (names must be unique across obstacles and chairs)");
  }
  return Status::Ok();
}

Expected<Obstacle> ParseObstacle(const Json& j, const std::string& source, const std::string& path) {
  const Keys kKeys = kObstacleKeys;
  if (!j.is_object()) return FieldError(source, path, "expected an object (keys: " + Join(kKeys) + "), " + Found(j));
  if (Status s = CheckKeys(j, kKeys, source, path); !s) return s.error();
  Obstacle obstacle;
  auto name = Require(j, "name", source, path, "a non-empty name");
  if (!name) return name.error();
  auto name_text = GetName(**name, source, path + ".name", "a non-empty name");
  if (!name_text) return name_text.error();
  obstacle.name = *name_text;
  auto kind = Require(j, "kind", source, path, "\"blocking\" or \"overhead\"");
  if (!kind) return kind.error();
  const std::string kind_text = (*kind)->is_string() ? (*kind)->get<std::string>() : std::string();
  if (kind_text == "blocking") {
    obstacle.kind = ObstacleKind::kBlocking;
  } else if (kind_text == "overhead") {
    obstacle.kind = ObstacleKind::kOverhead;
  } else {
    if (!(*kind)->is_string()) {
      return FieldError(source, path + ".kind", "expected \"blocking\" or \"overhead\", " + Found(**kind));
    }
    return FieldError(source, path + ".kind", "'" + kind_text + "' is not a kind (kinds: blocking, overhead)");
  }
  auto center = Require(j, "center", source, path, "[x, y, z] (3 numbers)");
  if (!center) return center.error();
  auto center_value = GetTriple(**center, source, path + ".center");
  if (!center_value) return center_value.error();
  obstacle.box.center = *center_value;
  auto size = Require(j, "size", source, path, "[x, y, z] (3 numbers)");
  if (!size) return size.error();
  auto size_value = GetTriple(**size, source, path + ".size");
  if (!size_value) return size_value.error();
  for (int i = 0; i < 3; ++i) {
    if (!((*size_value)[i] > 0.0)) {
      return FieldError(source, ItemPath(path + ".size", i), FormatExact((*size_value)[i]) + " m must be > 0");
    }
  }
  obstacle.box.size = *size_value;
  if (const Json* yaw = Member(j, "yaw")) {
    auto v = GetAngle(*yaw, source, path + ".yaw");
    if (!v) return v.error();
    obstacle.box.yaw = *v;
  }
  // a box wholly under the floor is a mistake (a sign, or a centre given at the top)
  const double top = obstacle.box.center.y() + 0.5 * obstacle.box.size.y();
  if (!(top > 0.0)) {
    return FieldError(source, path,
                      "'" + obstacle.name + "' is entirely below the floor: its top is at y = " + FormatExact(top) +
                          " m (center[1] + size[1] / 2 must be > 0)");
  }
  obstacle.where = source + ": " + path + " ('" + obstacle.name + "')";
  return obstacle;
}

Expected<SceneChair> ParseChair(const Json& j, const std::string& source, const std::string& path) {
  const Keys kKeys = kChairKeys;
  if (!j.is_object()) return FieldError(source, path, "expected an object (keys: " + Join(kKeys) + "), " + Found(j));
  if (Status s = CheckKeys(j, kKeys, source, path); !s) return s.error();
  SceneChair chair;
  auto name = Require(j, "name", source, path, "a non-empty name");
  if (!name) return name.error();
  auto name_text = GetName(**name, source, path + ".name", "a non-empty name");
  if (!name_text) return name_text.error();
  chair.name = *name_text;
  auto position = Require(j, "position", source, path, "[x, z] (2 numbers), the seat's centre on the floor");
  if (!position) return position.error();
  auto position_value = GetPosition(**position, source, path + ".position");
  if (!position_value) return position_value.error();
  chair.position = *position_value;
  if (const Json* facing = Member(j, "facing")) {
    auto v = GetAngle(*facing, source, path + ".facing");
    if (!v) return v.error();
    chair.facing = *v;
  }
  struct Dimension {
    const char* key;
    double* value;
    double lo, hi;
    bool lo_open;
  };
  const Dimension dimensions[] = {
      {"seat_height", &chair.seat_height, 0.0, kMaxSeatHeight, true},
      {"seat_depth", &chair.seat_depth, kMinSeatDepth, kMaxSeatDepth, false},
      {"seat_width", &chair.seat_width, kMinSeatWidth, kMaxSeatWidth, false},
      {"back_height", &chair.back_height, kMinBackHeight, kMaxBackHeight, false},
  };
  for (const Dimension& d : dimensions) {
    if (const Json* member = Member(j, d.key)) {
      auto v = GetInRange(*member, source, path + "." + d.key, d.lo, d.hi, d.lo_open, "m");
      if (!v) return v.error();
      *d.value = *v;
    }
  }
  chair.where = source + ": " + path + " ('" + chair.name + "')";
  return chair;
}

// "(chairs: a, b)" or "(the scene has no chairs)"
std::string ChairNames(const Scene& scene) {
  if (scene.chairs.empty()) return "(the scene has no chairs)";
  std::string names;
  for (const SceneChair& chair : scene.chairs) names += (names.empty() ? "" : ", ") + chair.name;
  return "(chairs: " + names + ")";
}

Expected<std::string> GetChairReference(const Json& j, const Scene& scene, const std::string& source,
                                        const std::string& path) {
  auto name = GetName(j, source, path, "a chair's name");
  if (!name) return name.error();
  if (scene.FindChair(*name) == nullptr)
    return FieldError(source, path, "no chair named '" + *name + "' " + ChairNames(scene));
  return *name;
}

// The start or the goal: a chair (`chair_key`) or a position with an optional heading. `forms` and
// `seated` are the texts of their messages.
struct EndForm {
  const char* field;      // "start"
  const char* chair_key;  // "seated_on"
  std::string forms;
  const char* seated;     // why a heading is refused with a chair
};

Status ParseEnd(const Json& j, const EndForm& form, std::span<const std::string_view> keys, const Scene& scene,
                const std::string& source, std::optional<std::string>* chair, Vec2* position_out,
                std::optional<double>* heading_out) {
  const std::string field = form.field, chair_key = form.chair_key;
  const Json* end = Member(j, form.field);
  if (end == nullptr) return FieldError(source, field, "missing: expected " + form.forms);
  if (!end->is_object()) return FieldError(source, field, "expected " + form.forms + ", " + Found(*end));
  if (Status s = CheckKeys(*end, keys, source, field); !s) return s;
  const Json* seated = Member(*end, form.chair_key);
  const Json* position = Member(*end, "position");
  const Json* heading = Member(*end, "heading");
  if (seated && position) {
    return FieldError(source, field, "give either \"" + chair_key + "\" or \"position\", not both");
  }
  if (!seated && !position) {
    return FieldError(source, field, "expected \"" + chair_key + "\" or \"position\": " + form.forms);
  }
  if (seated) {
    if (heading) return FieldError(source, field + ".heading", std::string("only with \"position\" (") + form.seated + ")");
    auto name = GetChairReference(*seated, scene, source, field + "." + chair_key);
    if (!name) return name.error();
    *chair = *name;
    return Status::Ok();
  }
  auto p = GetPosition(*position, source, field + ".position");
  if (!p) return p.error();
  *position_out = *p;
  if (heading) {
    auto v = GetAngle(*heading, source, field + ".heading");
    if (!v) return v.error();
    *heading_out = *v;
  }
  return Status::Ok();
}

Status ParseStart(const Json& j, Scene* scene, const std::string& source) {
  const EndForm form{"start", "seated_on", "{\"seated_on\": \"<chair>\"} or {\"position\": [x, z], \"heading\": degrees}",
                     "seated, the character faces the way its chair faces"};
  std::optional<double> heading;
  if (Status s = ParseEnd(j, form, kStartKeys, *scene, source, &scene->start.seated_on, &scene->start.position, &heading); !s) {
    return s;
  }
  if (heading) scene->start.heading = *heading;
  return Status::Ok();
}

Status ParseGoal(const Json& j, Scene* scene, const std::string& source) {
  const EndForm form{"goal", "sit_on",
                     "{\"sit_on\": \"<chair>\"} or {\"position\": [x, z]} with an optional \"heading\": degrees",
                     "seated, the character faces the way the chair faces"};
  return ParseEnd(j, form, kGoalKeys, *scene, source, &scene->goal.sit_on, &scene->goal.position, &scene->goal.heading);
}

Status ParseMotions(const Json& motions, Scene* scene, const std::string& source) {
  if (!motions.is_object()) {
    return FieldError(source, "motions",
                      "expected an object of motions, e.g. {\"walk\": {\"step_length\": 0.7}}, " + Found(motions));
  }
  for (auto it = motions.begin(); it != motions.end(); ++it) {
    const std::string path = "motions." + it.key();
    const MotionInfo* motion = FindMotion(it.key());
    if (motion == nullptr) return FieldError(source, path, UnknownMotion(it.key()).message);
    if (!it->is_object()) {
      return FieldError(source, path,
                        "expected an object of the motion's parameters, e.g. {\"step_length\": 0.7}, " + Found(*it));
    }
    std::vector<ParamSetting> settings;
    for (auto field = it->begin(); field != it->end(); ++field) {
      std::string value;
      if (field->is_number()) {
        value = FormatExact(field->get<double>());
      } else if (field->is_string()) {
        value = field->get<std::string>();
      } else if (field->is_boolean()) {
        value = field->get<bool>() ? "true" : "false";
      } else {
        return FieldError(source, path + "." + field.key(), "expected a number, a name or true/false");
      }
      settings.push_back({field.key(), value});
    }
    scene->motion_settings.emplace_back(std::string(motion->name), std::move(settings));
  }
  return Status::Ok();
}

// ---- writing

// rounded to 1e-9 (beyond 1e6 a double has no digits left to drop there, and rounding could
// overflow)
double Rounded(double v) { return std::abs(v) < 1e6 ? detail::Round9(v) : v; }

// a value that must stay > 0: rounded unless rounding makes it 0
double RoundedPositive(double v) {
  const double r = Rounded(v);
  return r > 0.0 || !(v > 0.0) ? r : v;
}

Json Degrees(double radians) {
  const double d = Rounded(RadiansToDegrees(radians));
  constexpr double kMax = std::numeric_limits<double>::max();
  return std::isfinite(d) ? d : std::clamp(d, -kMax, kMax);
}

Json PositionJson(const Vec2& p) { return Json::array({Rounded(p.x()), Rounded(p.y())}); }

// a setting's text as JSON: a number or true/false when that reads back to the same text
Json SettingJson(const std::string& text) {
  if (text == "true") return true;
  if (text == "false") return false;
  if (!text.empty()) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str() + text.size() && std::isfinite(v) && FormatExact(v) == text) return v;
  }
  return text;
}

// an inline body as a body object: the preset of the same name (or mass table), the stature its
// proportions were built for, and every segment length and mass that differs from that preset,
// exactly (a body file's values are few, a rounded preset value would be a different body)
Json BodyJson(const BodyDescription& body) {
  const BodyPreset* preset = nullptr;
  for (const BodyPreset& p : BodyPresets()) {
    if (p.mass_table != body.mass_table) continue;
    if (preset == nullptr || p.name == body.name) preset = &p;
  }
  if (preset == nullptr) preset = &BodyPresets()[0];
  auto reference = MakePresetBody(preset->name);
  double stature = preset->stature;
  if (reference && reference->foot_breadth > 0.0 && body.foot_breadth > 0.0) {
    // the foot breadth scales with the stature a preset is built for and no segment sets it
    const double built_for = Rounded(body.foot_breadth / reference->foot_breadth * preset->stature);
    if (auto scaled = MakePresetBody(preset->name, built_for)) {
      stature = built_for;
      reference = std::move(scaled);
    }
  }
  Json j;
  j["preset"] = preset->name;
  j["name"] = body.name;
  if (!body.description.empty()) j["description"] = body.description;
  if (stature != preset->stature) j["stature"] = stature;
  Json segments = Json::object();
  for (int i = 0; i < kJointCount; ++i) {
    const SegmentSpec& s = body.segments[i];
    Json fields = Json::object();
    if (!reference || s.length != reference->segments[i].length) fields["length"] = s.length;
    if (!reference || s.mass != reference->segments[i].mass) fields["mass"] = s.mass;
    if (!fields.empty()) segments[std::string(kSegmentNames[i])] = fields;
  }
  if (!segments.empty()) j["segments"] = segments;
  return j;
}

// one line for a value when it fits, else one member or element per line
std::string Inline(const Json& j) {
  if (j.is_number_float()) {
    const double v = j.get<double>();
    if (v == 0.0 && std::signbit(v)) return "-0.0";  // "-0" would read back as the integer 0
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
    return std::string(buffer, result.ptr);
  }
  if (j.is_array()) {
    std::string text = "[";
    for (std::size_t i = 0; i < j.size(); ++i) text += (i ? ", " : "") + Inline(j[i]);
    return text + "]";
  }
  if (j.is_object()) {
    std::string text = "{";
    for (auto it = j.begin(); it != j.end(); ++it) {
      text += (it == j.begin() ? "" : ", ") + Json(it.key()).dump(-1, ' ', false, Json::error_handler_t::replace) +
              ": " + Inline(*it);
    }
    return text + "}";
  }
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

void Write(const Json& j, int indent, int used, std::string* out) {
  constexpr int kColumns = 120;  // as .clang-format
  const std::string one_line = Inline(j);
  if (!j.is_structured() || j.empty() || (indent > 0 && indent + used + int(one_line.size()) <= kColumns)) {
    *out += one_line;
    return;
  }
  const std::string pad(std::size_t(indent) + 2, ' ');
  *out += j.is_object() ? "{\n" : "[\n";
  std::size_t i = 0;
  for (auto it = j.begin(); it != j.end(); ++it, ++i) {
    *out += pad;
    int key_width = 0;
    if (j.is_object()) {
      const std::string key = Json(it.key()).dump(-1, ' ', false, Json::error_handler_t::replace) + ": ";
      *out += key;
      key_width = int(key.size());
    }
    Write(*it, indent + 2, key_width + 1, out);
    *out += i + 1 < j.size() ? ",\n" : "\n";
  }
  *out += std::string(std::size_t(indent), ' ') + (j.is_object() ? "}" : "]");
}

}  // namespace

Expected<Scene> SceneFromJson(std::string_view text, const std::string& source, const std::string& folder) {
  auto parsed = detail::ParseJson(text, source);
  if (!parsed) return parsed.error();
  const Json& j = *parsed;
  if (!j.is_object()) return FieldError(source, "(top level)", "expected an object with \"start\" and \"goal\"");
  if (Status s = CheckKeys(j, kSceneKeys, source, ""); !s) return s.error();
  Scene scene;
  scene.source = source;
  if (const Json* body = Member(j, "body")) {
    Status status = detail::ParseBodyField(*body, source, folder, &scene.body, &scene.inline_body);
    if (!status) return status.error();
  }
  if (const Json* fps = Member(j, "fps")) {
    auto v = GetInRange(*fps, source, "fps", kMinFps, kMaxFps, false, "");
    if (!v) return v.error();
    scene.fps = *v;
  }
  if (const Json* margin = Member(j, "margin")) {
    auto v = GetInRange(*margin, source, "margin", kMinMargin, kMaxMargin, false, "m");
    if (!v) return v.error();
    scene.margin = *v;
  }
  if (const Json* description = Member(j, "description")) {
    if (!description->is_string())
      return FieldError(source, "description", "expected a string, " + Found(*description));
    scene.description = description->get<std::string>();
  }

  // obstacles and chairs, whose names the start and the goal refer to
  std::map<std::string, std::string> names;
  if (const Json* obstacles = Member(j, "obstacles")) {
    if (!obstacles->is_array())
      return FieldError(source, "obstacles", "expected an array of boxes, " + Found(*obstacles));
    for (std::size_t i = 0; i < obstacles->size(); ++i) {
      const std::string path = ItemPath("obstacles", i);
      auto obstacle = ParseObstacle((*obstacles)[i], source, path);
      if (!obstacle) return obstacle.error();
      if (Status s = CheckUnique(obstacle->name, path, &names, source); !s) return s.error();
      scene.obstacles.push_back(std::move(*obstacle));
    }
  }
  if (const Json* chairs = Member(j, "chairs")) {
    if (!chairs->is_array()) return FieldError(source, "chairs", "expected an array of chairs, " + Found(*chairs));
    for (std::size_t i = 0; i < chairs->size(); ++i) {
      const std::string path = ItemPath("chairs", i);
      auto chair = ParseChair((*chairs)[i], source, path);
      if (!chair) return chair.error();
      if (Status s = CheckUnique(chair->name, path, &names, source); !s) return s.error();
      scene.chairs.push_back(std::move(*chair));
    }
  }
  if (Status s = ParseStart(j, &scene, source); !s) return s.error();
  if (Status s = ParseGoal(j, &scene, source); !s) return s.error();
  if (const Json* waypoints = Member(j, "waypoints")) {
    if (!waypoints->is_array()) {
      return FieldError(source, "waypoints", "expected an array of [x, z] positions, " + Found(*waypoints));
    }
    for (std::size_t i = 0; i < waypoints->size(); ++i) {
      auto p = GetPosition((*waypoints)[i], source, ItemPath("waypoints", i));
      if (!p) return p.error();
      scene.waypoints.push_back(*p);
    }
  }
  if (const Json* motions = Member(j, "motions")) {
    if (Status s = ParseMotions(*motions, &scene, source); !s) return s.error();
  }
  return scene;
}

Expected<Scene> LoadSceneFile(const std::string& path) {
  auto text = ReadFile(path);
  if (!text) return text.error();
  const std::filesystem::path p(path);
  return SceneFromJson(*text, path, p.has_parent_path() ? p.parent_path().string() : ".");
}

std::string SceneToJson(const Scene& scene) {
  Json j = Json::object();
  if (!scene.description.empty()) j["description"] = scene.description;
  j["body"] = scene.inline_body ? BodyJson(*scene.inline_body) : Json(scene.body);
  j["fps"] = Rounded(scene.fps);
  j["margin"] = Rounded(scene.margin);
  if (scene.start.seated_on) {
    j["start"] = Json{{"seated_on", *scene.start.seated_on}};
  } else {
    j["start"] = Json{{"position", PositionJson(scene.start.position)}, {"heading", Degrees(scene.start.heading)}};
  }
  if (scene.goal.sit_on) {
    j["goal"] = Json{{"sit_on", *scene.goal.sit_on}};
  } else {
    j["goal"] = Json{{"position", PositionJson(scene.goal.position)}};
    if (scene.goal.heading) j["goal"]["heading"] = Degrees(*scene.goal.heading);
  }
  Json waypoints = Json::array();
  for (const Vec2& p : scene.waypoints) waypoints.push_back(PositionJson(p));
  j["waypoints"] = waypoints;
  Json obstacles = Json::array();
  for (const Obstacle& o : scene.obstacles) {
    Vec3 center(Rounded(o.box.center.x()), Rounded(o.box.center.y()), Rounded(o.box.center.z()));
    Vec3 size(RoundedPositive(o.box.size.x()), RoundedPositive(o.box.size.y()), RoundedPositive(o.box.size.z()));
    // rounding must not sink a box that is just above the floor
    if (!(center.y() + 0.5 * size.y() > 0.0)) {
      center.y() = o.box.center.y();
      size.y() = o.box.size.y();
    }
    obstacles.push_back(Json{{"name", o.name},
                             {"kind", o.kind == ObstacleKind::kOverhead ? "overhead" : "blocking"},
                             {"center", Json::array({center.x(), center.y(), center.z()})},
                             {"size", Json::array({size.x(), size.y(), size.z()})},
                             {"yaw", Degrees(o.box.yaw)}});
  }
  j["obstacles"] = obstacles;
  Json chairs = Json::array();
  for (const SceneChair& c : scene.chairs) {
    chairs.push_back(Json{{"name", c.name},
                          {"position", PositionJson(c.position)},
                          {"facing", Degrees(c.facing)},
                          {"seat_height", RoundedPositive(c.seat_height)},
                          {"seat_depth", Rounded(c.seat_depth)},
                          {"seat_width", Rounded(c.seat_width)},
                          {"back_height", Rounded(c.back_height)}});
  }
  j["chairs"] = chairs;
  if (!scene.motion_settings.empty()) {
    Json motions = Json::object();
    for (const auto& [motion, settings] : scene.motion_settings) {
      Json values = Json::object();
      for (const ParamSetting& s : settings) values[s.name] = SettingJson(s.value);
      motions[motion] = values;
    }
    j["motions"] = motions;
  }
  std::string out;
  Write(j, 0, 0, &out);
  return out + "\n";
}

}  // namespace imhap
