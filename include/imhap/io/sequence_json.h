// Sequence files (docs/sequences.md):
//   {"body": "adult-male", "fps": 60, "sequence": [{"motion": "stand-up", "chair_height": 0.45},
//    {"motion": "squat", "hip_height": 0.45}, {"motion": "rise"}]}
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "imhap/core/body.h"
#include "imhap/motion/sequence.h"

namespace imhap {

struct SequenceFile {
  std::string body = "adult-male";           // preset name, or a body file's path
  std::optional<BodyDescription> inline_body;  // when "body" is an object (a body file's content)
  std::optional<double> fps;                 // frames per second, when given
  std::vector<SequenceStep> steps;
  SequenceOptions options;                   // "insert_transitions"
};

// Parses a sequence file's text. A body path is taken relative to `folder`. Errors name the
// file and the line and column (syntax) or the field ("sequence[2].hip_height").
Expected<SequenceFile> SequenceFromJson(std::string_view text, const std::string& source, const std::string& folder);

// Reads and parses a sequence file.
Expected<SequenceFile> LoadSequenceFile(const std::string& path);

}  // namespace imhap
