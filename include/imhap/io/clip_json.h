// The imhap JSON clip format (docs/clip-format.md): skeleton, motions, keyframes, chairs and
// per frame the time, root translation, local rotations, world positions of every joint and
// site, the CoM, the planted sites and the motion and phase.
#pragma once

#include <string>
#include <string_view>

#include "imhap/core/clip.h"
#include "imhap/core/expected.h"

namespace imhap {

// Serialises a clip. Deterministic: the same clip gives the same bytes. Numbers are rounded to
// 1e-9 (lengths in metres, quaternion components).
std::string ClipToJson(const Clip& clip);

// Parses a clip written by ClipToJson. `source` names the file in messages, which give the
// line and column of syntax errors and the path of missing or mistyped fields.
Expected<Clip> ClipFromJson(std::string_view text, const std::string& source);

}  // namespace imhap
