// Size, nesting and count limits of imhap's readers (include/imhap/io/limits.h).
#include "imhap/io/limits.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "imhap/io/atomic_file.h"

namespace imhap {

std::string ByteCount(std::uint64_t bytes) {
  constexpr std::uint64_t kKiB = 1024, kMiB = kKiB * 1024, kGiB = kMiB * 1024;
  if (bytes < kKiB) return std::to_string(bytes) + (bytes == 1 ? " byte" : " bytes");
  if (bytes % kGiB == 0) return std::to_string(bytes / kGiB) + " GiB";
  if (bytes % kMiB == 0) return std::to_string(bytes / kMiB) + " MiB";
  if (bytes < kMiB && bytes % kKiB == 0) return std::to_string(bytes / kKiB) + " KiB";
  char shown[32];
  if (bytes >= kGiB) {
    std::snprintf(shown, sizeof shown, "%.1f GiB", double(bytes) / double(kGiB));
  } else if (bytes >= kMiB) {
    std::snprintf(shown, sizeof shown, "%.1f MiB", double(bytes) / double(kMiB));
  } else {
    std::snprintf(shown, sizeof shown, "%.1f KiB", double(bytes) / double(kKiB));
  }
  return std::to_string(bytes) + " bytes (" + shown + ")";
}

namespace {

const char* FileTypeName(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

}  // namespace

Expected<std::string> ReadFile(const std::string& path, std::uint64_t max_bytes, std::string_view kind) {
  // O_NONBLOCK: opening a FIFO without a writer must not wait; fstat then refuses it
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) return MakeError(ErrorCode::kIo, path + ": cannot be read (" + std::strerror(errno) + ")");
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) return MakeError(ErrorCode::kIo, path + ": cannot be read (" + std::strerror(errno) + ")");
  if (S_ISDIR(st.st_mode)) return MakeError(ErrorCode::kIo, path + ": is a folder, not a file");
  if (!S_ISREG(st.st_mode)) {
    return MakeError(ErrorCode::kIo, path + ": is " + FileTypeName(st.st_mode) +
                                         ", not a regular file (imhap reads regular files only)");
  }
  const std::string limit_text = "the " + ByteCount(max_bytes) + " imhap reads from " + std::string(kind);
  if (st.st_size < 0 || std::uint64_t(st.st_size) > max_bytes) {
    return MakeError(ErrorCode::kLimit, path + ": " + ByteCount(std::uint64_t(st.st_size)) + ", more than " + limit_text);
  }
  std::string out;
  out.reserve(std::size_t(st.st_size));
  std::vector<char> buffer(std::size_t(1) << 16);
  for (;;) {
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return MakeError(ErrorCode::kIo, path + ": read failed (" + std::strerror(errno) + ")");
    }
    if (n == 0) break;
    // a file that grows while it is read is held to the same limit
    if (out.size() + std::size_t(n) > max_bytes) {
      return MakeError(ErrorCode::kLimit, path + ": more than " + limit_text + " (the file grew while it was read)");
    }
    out.append(buffer.data(), std::size_t(n));
  }
  return out;
}

Status CheckJsonLimits(std::string_view text, const std::string& source, int max_depth) {
  struct Open {
    bool object = false;
    std::size_t members = 0;  // commas + 1 so far (an upper bound until the closing brace)
  };
  std::vector<Open> stack;
  stack.reserve(std::size_t(max_depth) + 1);
  std::size_t values = 1;  // the top-level value
  bool in_string = false, escaped = false;
  auto fail = [&](std::size_t at, const std::string& what) {
    return MakeError(ErrorCode::kLimit, source + ": " + TextPosition(text, at) + ": " + what);
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    switch (c) {
      case '"': in_string = true; break;
      case '[':
      case '{':
        if (stack.size() >= std::size_t(max_depth)) {
          return fail(i, "arrays and objects nested deeper than " + std::to_string(max_depth) +
                             " levels (imhap's limit for JSON)");
        }
        stack.push_back({c == '{', 1});
        if (++values > kMaxJsonValues) {
          return fail(i, "more than " + std::to_string(kMaxJsonValues) + " values (imhap's limit for one JSON text)");
        }
        break;
      case ']':
      case '}':
        if (!stack.empty()) stack.pop_back();
        break;
      case ',':
        if (++values > kMaxJsonValues) {
          return fail(i, "more than " + std::to_string(kMaxJsonValues) + " values (imhap's limit for one JSON text)");
        }
        if (!stack.empty() && stack.back().object && ++stack.back().members > kMaxJsonObjectMembers) {
          return fail(i, "an object with more than " + std::to_string(kMaxJsonObjectMembers) +
                             " members (imhap's limit for JSON objects)");
        }
        break;
      default: break;
    }
  }
  return Status::Ok();
}

Status CheckXmlLimits(std::string_view text, const std::string& source) {
  std::size_t nodes = 0, attributes = 0;
  auto fail = [&](std::size_t at, const std::string& what) {
    // "source:line:column", as the XML readers give positions
    std::size_t line = 1, line_start = 0;
    for (std::size_t i = 0; i < at; ++i) {
      if (text[i] == '\n') {
        ++line;
        line_start = i + 1;
      }
    }
    return MakeError(ErrorCode::kLimit,
                     source + ":" + std::to_string(line) + ":" + std::to_string(at - line_start + 1) + ": " + what);
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '<' && ++nodes > kMaxXmlNodes) {
      return fail(i, "more than " + std::to_string(kMaxXmlNodes) + " XML elements (imhap's limit)");
    }
    if (text[i] == '=' && ++attributes > kMaxXmlAttributes) {
      return fail(i, "more than " + std::to_string(kMaxXmlAttributes) + " XML attributes (imhap's limit)");
    }
  }
  return Status::Ok();
}

}  // namespace imhap
