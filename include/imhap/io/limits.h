// What imhap's readers accept: the documented size, nesting, count and work limits of every
// input file, so that reading any accepted input stays well under 1 GB of memory and seconds of
// work. Over a limit, a reader fails with ErrorCode::kLimit and a message that names the file,
// the position (line and column, a field or a byte offset) and the limit. See docs/formats/limits.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "imhap/core/expected.h"

namespace imhap {

// --- files --------------------------------------------------------------------------------
// ReadFile reads regular files only (a FIFO, a device such as /dev/zero or a folder is refused
// before anything is read) of at most these sizes:
inline constexpr std::uint64_t kMaxJsonFileBytes = std::uint64_t(64) << 20;        // clip, body, sequence, scene, mapping
inline constexpr std::uint64_t kMaxCharacterFileBytes = std::uint64_t(256) << 20;  // .bvh .glb .gltf .fbx .dae .x3d

// Reads a whole regular file of at most `max_bytes`; `kind` names the kind of file in the error
// ("a JSON file", "a character file"). Never blocks on a FIFO and never reads past the limit.
Expected<std::string> ReadFile(const std::string& path, std::uint64_t max_bytes, std::string_view kind);

// "64 MiB", "1.5 KiB", "12 bytes"
std::string ByteCount(std::uint64_t bytes);

// --- JSON (clip, body, sequence, scene, plan, mapping files, the server's request bodies, the
// JSON of glTF files) ------------------------------------------------------------------------
inline constexpr int kMaxJsonDepth = 64;                   // arrays and objects inside each other
inline constexpr std::size_t kMaxJsonObjectMembers = 256;  // keys of one object
inline constexpr std::size_t kMaxJsonValues = 8'000'000;   // values in one text (numbers, strings, ...)

// Checks a JSON text against kMaxJsonDepth, kMaxJsonObjectMembers and kMaxJsonValues without
// parsing it (one pass, strings skipped): "source: line L, column C: ..." at the first bracket,
// member or value over a limit. A malformed text passes (the parser then reports it).
Status CheckJsonLimits(std::string_view text, const std::string& source, int max_depth = kMaxJsonDepth);

// --- XML (X3D, Collada) -------------------------------------------------------------------
inline constexpr std::size_t kMaxXmlNodes = 1'000'000;       // '<': elements, comments, ...
inline constexpr std::size_t kMaxXmlAttributes = 4'000'000;  // '=': attributes (an upper bound)

// Checks an XML text against kMaxXmlNodes and kMaxXmlAttributes before a DOM is built:
// "source:line:column: ..." at the first '<' or '=' over a limit.
Status CheckXmlLimits(std::string_view text, const std::string& source);

// --- BVH -----------------------------------------------------------------------------------
inline constexpr std::size_t kMaxBvhFrames = 1'000'000;      // "Frames:" (2.3 hours at 120 fps)
inline constexpr std::size_t kMaxBvhValues = 16'000'000;     // frames x channels
inline constexpr std::size_t kMaxBvhJoints = 10'000;

// --- X3D -----------------------------------------------------------------------------------
inline constexpr std::size_t kMaxX3dRoutes = 100'000;
inline constexpr std::size_t kMaxX3dKeys = 20'000'000;       // keys of all distinct interpolators

// --- glTF ----------------------------------------------------------------------------------
// the buffers' byteLengths together, and the external files (buffers, images) read together
inline constexpr std::uint64_t kMaxGltfBufferBytes = std::uint64_t(256) << 20;

// --- FBX -----------------------------------------------------------------------------------
inline constexpr std::size_t kMaxFbxRecords = 2'000'000;
inline constexpr std::size_t kMaxFbxProperties = 4'000'000;

}  // namespace imhap
