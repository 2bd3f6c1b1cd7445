// Motion parameters: specs with unit, default, range and meaning; parsing and validation of
// user settings against them.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "imhap/core/clip.h"
#include "imhap/core/expected.h"

namespace imhap {

enum class ParamKind { kNumber, kInteger, kBoolean, kChoice };

// One parameter of a motion. Values are in user units: metres, seconds, degrees. Choice
// parameters store the index of the chosen name; booleans store 0 or 1.
struct ParamSpec {
  std::string_view name;
  ParamKind kind = ParamKind::kNumber;
  std::string_view unit;         // "m", "s", "deg", "" for pure numbers
  double default_value = 0.0;
  double min_value = 0.0;        // inclusive
  double max_value = 0.0;        // inclusive
  std::string_view description;
  std::span<const std::string_view> choices = {};
};

// A setting as a user wrote it: --set name=value.
struct ParamSetting {
  std::string name;
  std::string value;
};

// Parses and range-checks one value; the error names the motion, the field, the value and the
// allowed range or choices.
Expected<double> ParseParamValue(std::string_view motion, const ParamSpec& spec, std::string_view text);

// Resolves settings against specs: defaults first, then each setting in order. Fails on an
// unknown name (listing the known ones) or a bad value. Returns values in spec order.
Expected<std::vector<double>> ResolveParams(std::string_view motion, std::span<const ParamSpec> specs,
                                            std::span<const ParamSetting> settings);

// A decimal number as people write it, the whole text: an optional '-', digits, an optional
// fraction and exponent ("0.45", "-90", "1e-3", ".5"). No hex ("0x10", "0x1p-1"), no spaces, no
// '+', no inf or nan, nothing after the number; nullopt otherwise (std::from_chars, so the locale
// does not matter).
std::optional<double> ParseDecimal(std::string_view text);

// A whole number in decimal digits with an optional '-', within the int64 range; nullopt otherwise.
std::optional<std::int64_t> ParseWholeNumber(std::string_view text);

// Splits "name=value"; fails naming the malformed text.
Expected<ParamSetting> ParseSetting(std::string_view text);

// Checks values (in spec order) against the specs' ranges, for typed API calls; the error is
// the one ParseParamValue gives for the same value.
Status CheckRanges(std::string_view motion, std::span<const ParamSpec> specs, std::span<const double> values);

// The values (in spec order) as a clip records them: user units, choices by name.
std::vector<RecordedParameter> RecordParameters(std::span<const ParamSpec> specs, std::span<const double> values);

// "[0.2, 1] m" or "one of linear, ease-in-out" for messages.
std::string DescribeRange(const ParamSpec& spec);

// A value as the user would write it ("0.45", "true", "ease-in-out").
std::string FormatParamValue(const ParamSpec& spec, double value);

}  // namespace imhap
