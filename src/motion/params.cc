#include "imhap/motion/params.h"

#include <charconv>
#include <cmath>

#include "imhap/core/format.h"

namespace imhap {

std::string DescribeRange(const ParamSpec& spec) {
  switch (spec.kind) {
    case ParamKind::kBoolean:
      return "true or false";
    case ParamKind::kChoice: {
      std::string s = "one of ";
      for (std::size_t i = 0; i < spec.choices.size(); ++i) {
        if (i) s += ", ";
        s += spec.choices[i];
      }
      return s;
    }
    case ParamKind::kInteger:
    case ParamKind::kNumber: {
      std::string s = "[";
      s += FormatNumber(spec.min_value);
      s += ", ";
      s += FormatNumber(spec.max_value);
      s += "]";
      if (!spec.unit.empty()) {
        s += " ";
        s += spec.unit;
      }
      return s;
    }
  }
  return "";
}

std::string FormatParamValue(const ParamSpec& spec, double value) {
  switch (spec.kind) {
    case ParamKind::kBoolean:
      return value != 0.0 ? "true" : "false";
    case ParamKind::kChoice: {
      const auto i = std::size_t(value);
      return i < spec.choices.size() ? std::string(spec.choices[i]) : "?";
    }
    default:
      // NaN: a default derived from the body (and other parameters) when left out
      return std::isnan(value) ? "auto" : FormatNumber(value);
  }
}

Expected<double> ParseParamValue(std::string_view motion, const ParamSpec& spec, std::string_view text) {
  const std::string field = std::string(motion) + ": " + std::string(spec.name);
  const std::string quoted = "'" + std::string(text) + "'";
  switch (spec.kind) {
    case ParamKind::kBoolean:
      if (text == "true" || text == "1" || text == "yes" || text == "on") return 1.0;
      if (text == "false" || text == "0" || text == "no" || text == "off") return 0.0;
      return MakeError(ErrorCode::kInvalidArgument, field + " = " + quoted + " is not true or false");
    case ParamKind::kChoice:
      for (std::size_t i = 0; i < spec.choices.size(); ++i) {
        if (spec.choices[i] == text) return double(i);
      }
      return MakeError(ErrorCode::kInvalidArgument, field + " = " + quoted + " is not " + DescribeRange(spec));
    case ParamKind::kInteger:
    case ParamKind::kNumber: {
      const std::optional<double> parsed = ParseDecimal(text);
      if (!parsed) {
        return MakeError(ErrorCode::kInvalidArgument, field + " = " + quoted + " is not a number (allowed: " +
                                                          DescribeRange(spec) + ")");
      }
      const double value = *parsed;
      if (spec.kind == ParamKind::kInteger && value != std::floor(value)) {
        return MakeError(ErrorCode::kInvalidArgument, field + " = " + quoted + " is not a whole number (allowed: " +
                                                          DescribeRange(spec) + ")");
      }
      // (the value as given: "1000.0001" must not read "1000")
      if (value < spec.min_value || value > spec.max_value) {
        return MakeError(ErrorCode::kOutOfRange, field + " = " + std::string(text) +
                                                     (spec.unit.empty() ? "" : " " + std::string(spec.unit)) +
                                                     " is outside " + DescribeRange(spec));
      }
      return value;
    }
  }
  return MakeError(ErrorCode::kInvalidArgument, field + ": unsupported parameter kind");
}

Expected<std::vector<double>> ResolveParams(std::string_view motion, std::span<const ParamSpec> specs,
                                            std::span<const ParamSetting> settings) {
  std::vector<double> values;
  values.reserve(specs.size());
  for (const ParamSpec& spec : specs) values.push_back(spec.default_value);
  for (const ParamSetting& setting : settings) {
    std::size_t index = specs.size();
    for (std::size_t i = 0; i < specs.size(); ++i) {
      if (specs[i].name == setting.name) index = i;
    }
    if (index == specs.size()) {
      std::string names;
      for (const ParamSpec& spec : specs) names += (names.empty() ? "" : ", ") + std::string(spec.name);
      return MakeError(ErrorCode::kNotFound, std::string(motion) + " has no parameter '" + setting.name +
                                                 "' (parameters: " + names + ")");
    }
    auto value = ParseParamValue(motion, specs[index], setting.value);
    if (!value) return value.error();
    values[index] = *value;
  }
  return values;
}

Status CheckRanges(std::string_view motion, std::span<const ParamSpec> specs, std::span<const double> values) {
  for (std::size_t i = 0; i < specs.size() && i < values.size(); ++i) {
    const ParamSpec& spec = specs[i];
    if (!(values[i] >= spec.min_value && values[i] <= spec.max_value)) {
      return MakeError(ErrorCode::kOutOfRange, std::string(motion) + ": " + std::string(spec.name) + " = " +
                                                   FormatParamValue(spec, values[i]) +
                                                   (spec.unit.empty() ? "" : " " + std::string(spec.unit)) +
                                                   " is outside " + DescribeRange(spec));
    }
  }
  return Status::Ok();
}

std::vector<RecordedParameter> RecordParameters(std::span<const ParamSpec> specs, std::span<const double> values) {
  std::vector<RecordedParameter> recorded;
  for (std::size_t i = 0; i < specs.size() && i < values.size(); ++i) {
    const ParamSpec& spec = specs[i];
    recorded.push_back({std::string(spec.name), values[i], std::string(spec.unit),
                        spec.kind == ParamKind::kChoice ? FormatParamValue(spec, values[i]) : ""});
  }
  return recorded;
}

std::optional<double> ParseDecimal(std::string_view text) {
  // std::from_chars: no leading spaces or '+', no hex (chars_format::general), the locale ignored
  if (text.empty()) return std::nullopt;
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value, std::chars_format::general);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::optional<std::int64_t> ParseWholeNumber(std::string_view text) {
  if (text.empty()) return std::nullopt;
  std::int64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value, 10);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

Expected<ParamSetting> ParseSetting(std::string_view text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "--set '" + std::string(text) + "' is malformed: expected name=value");
  }
  return ParamSetting{std::string(text.substr(0, eq)), std::string(text.substr(eq + 1))};
}

}  // namespace imhap
