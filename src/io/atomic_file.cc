#include "imhap/io/atomic_file.h"
#include "imhap/io/limits.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/stat.h>
#include <unistd.h>

namespace imhap {

// regular files only, at most a JSON file's limit (see imhap/io/limits.h and src/io/limits.cc)
Expected<std::string> ReadFile(const std::string& path) { return ReadFile(path, kMaxJsonFileBytes, "a JSON file"); }

Status WriteFileAtomically(const std::string& path, std::string_view content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    return MakeError(ErrorCode::kIo, path + ": the folder " + folder.string() + " does not exist");
  }
  if (fs::is_directory(target, ec)) {
    return MakeError(ErrorCode::kIo, path + ": is a folder, not a file");
  }
  std::string temporary = (folder / ("." + target.filename().string() + ".XXXXXX")).string();
  const int fd = mkstemp(temporary.data());
  if (fd < 0) return MakeError(ErrorCode::kIo, path + ": cannot create a temporary file (" + std::strerror(errno) + ")");
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string reason = std::strerror(errno);
      ::close(fd);
      ::unlink(temporary.c_str());
      return MakeError(ErrorCode::kIo, path + ": write failed (" + reason + ")");
    }
    written += std::size_t(n);
  }
  // the rename is atomic; mkstemp's 0600 becomes the usual 0644
  ::fchmod(fd, 0644);
  if (::close(fd) != 0 || std::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(temporary.c_str());
    return MakeError(ErrorCode::kIo, path + ": cannot be written (" + reason + ")");
  }
  return Status::Ok();
}

std::string TextPosition(std::string_view text, std::size_t offset) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

}  // namespace imhap
