// Body files (docs/body.md): a preset, optionally another stature and mass, and per-segment
// overrides, e.g. {"preset": "adult-male", "stature": 1.8, "segments": {"pelvis": {"mass": 40}}}.
#pragma once

#include <string>
#include <string_view>

#include "imhap/core/body.h"

namespace imhap {

// Parses a body file's text; `source` names it in messages (with line and column for syntax
// errors, the field for bad values).
Expected<BodyDescription> BodyFromJson(std::string_view text, const std::string& source);

// Reads and parses a body file.
Expected<BodyDescription> LoadBodyFile(const std::string& path);

}  // namespace imhap
