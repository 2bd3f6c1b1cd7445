#include "imhap/io/body_json.h"

#include "json_util.h"

namespace imhap {

using detail::FieldError;
using detail::GetNumber;
using detail::Json;
using detail::Member;

Expected<BodyDescription> BodyFromJson(std::string_view text, const std::string& source) {
  auto parsed = detail::ParseJson(text, source);
  if (!parsed) return parsed.error();
  const Json& j = *parsed;
  if (!j.is_object()) return FieldError(source, "(top level)", "expected an object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& key = it.key();
    if (key != "preset" && key != "name" && key != "stature" && key != "mass" && key != "segments" && key != "description") {
      return FieldError(source, key, "unknown key (keys: preset, name, description, stature, mass, segments)");
    }
  }
  std::string preset = "adult-male";
  if (const Json* p = Member(j, "preset")) {
    if (!p->is_string()) return FieldError(source, "preset", "expected a preset name");
    preset = p->get<std::string>();
  }
  std::optional<double> stature, mass;
  if (const Json* s = Member(j, "stature")) {
    auto v = GetNumber(*s, source, "stature");
    if (!v) return v.error();
    stature = *v;
  }
  if (const Json* m = Member(j, "mass")) {
    auto v = GetNumber(*m, source, "mass");
    if (!v) return v.error();
    mass = *v;
  }
  auto body = MakePresetBody(preset, stature, mass);
  if (!body) return MakeError(body.error().code, source + ": " + body.error().message);
  body->name = preset;
  if (const Json* n = Member(j, "name")) {
    if (!n->is_string()) return FieldError(source, "name", "expected a string");
    body->name = n->get<std::string>();
  }
  if (const Json* d = Member(j, "description")) {
    if (!d->is_string()) return FieldError(source, "description", "expected a string");
    body->description = d->get<std::string>();
  }
  if (const Json* segments = Member(j, "segments")) {
    if (!segments->is_object()) return FieldError(source, "segments", "expected an object of segment names");
    for (auto it = segments->begin(); it != segments->end(); ++it) {
      const std::string path = "segments." + it.key();
      if (!it->is_object()) return FieldError(source, path, "expected an object with length and/or mass");
      for (auto field = it->begin(); field != it->end(); ++field) {
        auto v = GetNumber(*field, source, path + "." + field.key());
        if (!v) return v.error();
        Status status = SetBodyValue(&*body, it.key() + "." + field.key(), *v);
        if (!status) return MakeError(status.error().code, source + ": " + status.error().message);
      }
    }
  }
  return body;
}

Expected<BodyDescription> LoadBodyFile(const std::string& path) {
  auto text = ReadFile(path);
  if (!text) return text.error();
  return BodyFromJson(*text, path);
}

}  // namespace imhap
