// Whole-file reads and atomic writes: a file is written to a temporary name beside the target
// and renamed over it, so a failed run never leaves a half-written output; several files are
// written all or nothing (AtomicFileSet).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "imhap/core/expected.h"

namespace imhap {

// Reads a whole regular file of at most kMaxJsonFileBytes (imhap/io/limits.h: the other limits,
// and ReadFile with a limit); the error names the path and the system's reason.
Expected<std::string> ReadFile(const std::string& path);

// Writes `content` to `path` through a temporary file in the same folder and a rename (an
// AtomicFileSet of one file: a symlink is written through, the temporary goes on SIGINT/SIGTERM).
Status WriteFileAtomically(const std::string& path, std::string_view content);

// Several files written all or nothing. Stage() writes each file's content to a temporary file
// beside its target (`.<name>.XXXXXX`) at once, so that the caller can free the content before
// the next; Commit() then renames every temporary over its target. If a Stage() or the Commit()
// fails, or the set is destroyed without a Commit(), every temporary is removed and every old
// file is left as it was (a commit that fails half-way puts the files it replaced back).
//
// A path that is a symbolic link is written through: the file the link points to is replaced and
// the link stays (the temporary goes beside that file). While a set holds temporaries, SIGINT,
// SIGTERM and SIGHUP remove them (an async-signal-safe handler) and then end the process as the
// signal would; the renames of Commit() run with those signals blocked.
class AtomicFileSet {
 public:
  AtomicFileSet() = default;
  AtomicFileSet(const AtomicFileSet&) = delete;
  AtomicFileSet& operator=(const AtomicFileSet&) = delete;
  ~AtomicFileSet();

  Status Stage(const std::string& path, std::string_view content);
  Status Commit();

  // the files staged, as given, and the files their renames will replace (links followed)
  const std::vector<std::string>& paths() const { return paths_; }
  const std::vector<std::string>& targets() const { return targets_; }

 private:
  void RemoveTemporaries();

  std::vector<std::string> paths_, targets_, temporaries_;
  std::vector<int> slots_;  // the signal handler's registrations of the temporaries
};

// Where a write to `path` lands: `path` itself, or, when it is a symbolic link (or a chain of
// them, dangling or not), the file the last link names. Fails on a loop of links.
Expected<std::string> ResolveWriteTarget(const std::string& path);

// "line L, column C" of a byte offset in `text` (1-based), for parse errors.
std::string TextPosition(std::string_view text, std::size_t offset);

}  // namespace imhap
