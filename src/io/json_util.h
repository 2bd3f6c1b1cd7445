// Private helpers for reading JSON with messages that name the file and the field.
#pragma once

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "imhap/core/body.h"
#include "imhap/core/clip.h"
#include "imhap/core/expected.h"
#include "imhap/core/types.h"
#include "imhap/io/atomic_file.h"
#include "imhap/io/body_json.h"
#include "imhap/io/limits.h"

namespace imhap::detail {

using Json = nlohmann::ordered_json;

// parses text, turning a syntax error into "source: line L, column C: reason"
// after checking it against imhap's JSON limits (size, nesting, members, values: see
// imhap/io/limits.h), so that no text can exhaust the stack, the memory or the time
inline Expected<Json> ParseJson(std::string_view text, const std::string& source) {
  if (text.size() > kMaxJsonFileBytes) {
    return MakeError(ErrorCode::kLimit, source + ": " + ByteCount(text.size()) + " of JSON, more than the " +
                                            ByteCount(kMaxJsonFileBytes) + " imhap reads");
  }
  if (Status limits = CheckJsonLimits(text, source); !limits) return limits.error();
  try {
    return Json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    const std::size_t offset = e.byte > 0 ? e.byte - 1 : 0;
    // nlohmann says "[json.exception.parse_error.101] parse error at line 2, column 21: why";
    // keep "why", the position is given in our own form
    std::string what = e.what();
    const std::size_t at = what.find("parse error");
    if (at != std::string::npos) what = what.substr(at);
    if (what.rfind("parse error at line", 0) == 0) {
      const std::size_t colon = what.find(": ");
      if (colon != std::string::npos) what = "parse error: " + what.substr(colon + 2);
    }
    return MakeError(ErrorCode::kParse, source + ": " + TextPosition(text, offset) + ": " + what);
  } catch (const nlohmann::json::exception& e) {
    // e.g. a number too large for a double
    return MakeError(ErrorCode::kParse, source + ": " + e.what());
  }
}

inline Error FieldError(const std::string& source, const std::string& path, const std::string& what) {
  return MakeError(ErrorCode::kParse, source + ": " + path + ": " + what);
}

// a finite number at j, else an error naming the field
inline Expected<double> GetNumber(const Json& j, const std::string& source, const std::string& path) {
  if (!j.is_number()) return FieldError(source, path, "expected a number, found " + std::string(j.type_name()));
  const double v = j.get<double>();
  if (!std::isfinite(v)) return FieldError(source, path, "the number is not finite");
  return v;
}

inline Expected<Vec3> GetVec3(const Json& j, const std::string& source, const std::string& path) {
  if (!j.is_array() || j.size() != 3) return FieldError(source, path, "expected an array of 3 numbers");
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    auto x = GetNumber(j[i], source, path + "[" + std::to_string(i) + "]");
    if (!x) return x.error();
    v[i] = *x;
  }
  return v;
}

inline const Json* Member(const Json& j, const char* key) {
  if (!j.is_object()) return nullptr;
  auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

// the "body" field of sequence and scene files: a preset name, a body file's path (taken
// relative to `folder`) or a body object in the body-file format
inline Status ParseBodyField(const Json& j, const std::string& source, const std::string& folder, std::string* body,
                             std::optional<BodyDescription>* inline_body) {
  if (j.is_string()) {
    *body = j.get<std::string>();
    const bool is_path = body->find('/') != std::string::npos || body->ends_with(".json");
    if (is_path && std::filesystem::path(*body).is_relative()) {
      *body = (std::filesystem::path(folder) / *body).string();
    }
  } else if (j.is_object()) {
    auto parsed = BodyFromJson(j.dump(), source + ": body");
    if (!parsed) return parsed.error();
    *inline_body = *parsed;
  } else {
    return FieldError(source, "body", "expected a preset name, a body file's path or a body object");
  }
  return Status::Ok();
}

// rounds to 1e-9 so that files are compact and stable
inline double Round9(double v) {
  const double r = std::round(v * 1e9) / 1e9;
  return r == 0.0 ? 0.0 : r;  // no "-0"
}

// a motion's "parameters" (values, choices by name) and "parameter_units" in `motion`; both start
// as `empty` (the clip format writes null for none, the plan file {})
inline void WriteParameters(Json* motion, const std::vector<RecordedParameter>& parameters, const Json& empty) {
  Json values = empty, units = empty;
  for (const RecordedParameter& p : parameters) {
    values[p.name] = p.choice.empty() ? Json(Round9(p.value)) : Json(p.choice);
    if (!p.unit.empty()) units[p.name] = p.unit;
  }
  (*motion)["parameters"] = values;
  (*motion)["parameter_units"] = units;
}

inline Json Vec3Json(const Vec3& v) { return Json::array({Round9(v.x()), Round9(v.y()), Round9(v.z())}); }

}  // namespace imhap::detail
