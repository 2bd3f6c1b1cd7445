// Whole-file reads and atomic writes: a file is written to a temporary name beside the target
// and renamed over it, so a failed run never leaves a half-written output.
#pragma once

#include <string>
#include <string_view>

#include "imhap/core/expected.h"

namespace imhap {

// Reads a whole regular file of at most kMaxJsonFileBytes (imhap/io/limits.h: the other limits,
// and ReadFile with a limit); the error names the path and the system's reason.
Expected<std::string> ReadFile(const std::string& path);

// Writes `content` to `path` through a temporary file in the same folder and a rename.
Status WriteFileAtomically(const std::string& path, std::string_view content);

// "line L, column C" of a byte offset in `text` (1-based), for parse errors.
std::string TextPosition(std::string_view text, std::size_t offset);

}  // namespace imhap
