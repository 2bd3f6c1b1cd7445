#include "imhap/io/atomic_file.h"
#include "imhap/io/limits.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <mutex>
#include <utility>
#include <vector>

#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

namespace imhap {

// regular files only, at most a JSON file's limit (see imhap/io/limits.h and src/io/limits.cc)
Expected<std::string> ReadFile(const std::string& path) { return ReadFile(path, kMaxJsonFileBytes, "a JSON file"); }

namespace {

// --- the signal handler's registry of temporary files ---------------------------------------
// Fixed storage, written before a slot is marked used, so that the handler reads only complete
// paths and calls only async-signal-safe functions (unlink, sigaction, raise).
constexpr int kSlots = 64;
constexpr std::size_t kSlotBytes = 4096;
char g_slot_paths[kSlots][kSlotBytes];
volatile std::sig_atomic_t g_slot_used[kSlots];
std::mutex g_slot_mutex;
constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};
struct sigaction g_previous[3];
bool g_chain[3];

extern "C" void RemoveTemporariesAndEnd(int signal) {
  const int saved_errno = errno;  // (the interrupted code may read errno after a chained handler)
  for (int i = 0; i < kSlots; ++i) {
    if (g_slot_used[i]) ::unlink(g_slot_paths[i]);
  }
  for (int k = 0; k < 3; ++k) {
    if (kSignals[k] != signal) continue;
    if (g_chain[k] && g_previous[k].sa_handler != SIG_DFL && g_previous[k].sa_handler != SIG_IGN &&
        (g_previous[k].sa_flags & SA_SIGINFO) == 0) {
      g_previous[k].sa_handler(signal);  // a handler the program had before: it decides
      errno = saved_errno;
      return;
    }
  }
  // end as the signal would have: its default action, raised again (it is delivered once this
  // handler returns)
  struct sigaction default_action {};
  default_action.sa_handler = SIG_DFL;
  sigemptyset(&default_action.sa_mask);
  ::sigaction(signal, &default_action, nullptr);
  ::raise(signal);
}

void InstallHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int k = 0; k < 3; ++k) {
      struct sigaction current {};
      ::sigaction(kSignals[k], nullptr, &current);
      if (current.sa_handler == SIG_IGN) continue;  // (nohup: stays ignored)
      g_previous[k] = current;
      g_chain[k] = current.sa_handler != SIG_DFL;
      struct sigaction action {};
      action.sa_handler = &RemoveTemporariesAndEnd;
      sigemptyset(&action.sa_mask);
      for (int signal : kSignals) sigaddset(&action.sa_mask, signal);
      ::sigaction(kSignals[k], &action, nullptr);
    }
  });
}

int Register(const std::string& path) {
  if (path.size() >= kSlotBytes) return -1;
  std::lock_guard<std::mutex> lock(g_slot_mutex);
  for (int i = 0; i < kSlots; ++i) {
    if (g_slot_used[i]) continue;
    std::memcpy(g_slot_paths[i], path.c_str(), path.size() + 1);
    std::atomic_signal_fence(std::memory_order_seq_cst);
    g_slot_used[i] = 1;
    return i;
  }
  return -1;  // (more than kSlots at once: removed on errors, not on signals)
}

void Unregister(int slot) {
  if (slot < 0) return;
  std::lock_guard<std::mutex> lock(g_slot_mutex);
  g_slot_used[slot] = 0;
}

// SIGINT, SIGTERM and SIGHUP held back while in scope (a temporary being made and registered,
// the renames of a commit)
class BlockSignals {
 public:
  BlockSignals() {
    sigset_t set;
    sigemptyset(&set);
    for (int signal : kSignals) sigaddset(&set, signal);
    ::pthread_sigmask(SIG_BLOCK, &set, &old_);
  }
  ~BlockSignals() { ::pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  BlockSignals(const BlockSignals&) = delete;
  BlockSignals& operator=(const BlockSignals&) = delete;

 private:
  sigset_t old_;
};

std::string Reason() { return std::strerror(errno); }

// a fresh name beside `target` for a temporary (created, 0600) and its descriptor
Expected<std::pair<std::string, int>> MakeTemporary(const std::string& target, const std::string& shown) {
  namespace fs = std::filesystem;
  const fs::path t(target);
  const fs::path folder = t.has_parent_path() ? t.parent_path() : fs::path(".");
  std::string name = (folder / ("." + t.filename().string() + ".XXXXXX")).string();
  const int fd = ::mkstemp(name.data());
  if (fd < 0) return MakeError(ErrorCode::kIo, shown + ": cannot create a temporary file (" + Reason() + ")");
  return std::pair{name, fd};
}

}  // namespace

Expected<std::string> ResolveWriteTarget(const std::string& path) {
  namespace fs = std::filesystem;
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return path;
  // a link to an existing file: its real path
  if (char* real = ::realpath(path.c_str(), nullptr)) {
    std::string resolved(real);
    std::free(real);
    return resolved;
  }
  // a dangling link (the write creates the file it names): follow the chain by hand
  std::string current = path;
  for (int hops = 0; hops < 40; ++hops) {
    if (::lstat(current.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return current;
    std::string link(std::size_t(st.st_size > 0 ? st.st_size : 255) + 1, '\0');
    const ssize_t n = ::readlink(current.c_str(), link.data(), link.size());
    if (n < 0) return MakeError(ErrorCode::kIo, path + ": cannot read the link " + current + " (" + Reason() + ")");
    link.resize(std::size_t(n));
    fs::path next(link);
    if (next.is_relative()) next = fs::path(current).parent_path() / next;
    current = next.string();
  }
  return MakeError(ErrorCode::kIo, path + ": too many levels of symbolic links");
}

AtomicFileSet::~AtomicFileSet() { RemoveTemporaries(); }

void AtomicFileSet::RemoveTemporaries() {
  for (std::size_t i = 0; i < temporaries_.size(); ++i) {
    ::unlink(temporaries_[i].c_str());
    Unregister(slots_[i]);
  }
  temporaries_.clear();
  slots_.clear();
  paths_.clear();
  targets_.clear();
}

Status AtomicFileSet::Stage(const std::string& path, std::string_view content) {
  namespace fs = std::filesystem;
  auto fail = [&](Error e) {
    RemoveTemporaries();
    return Status(std::move(e));
  };
  auto resolved = ResolveWriteTarget(path);
  if (!resolved) return fail(resolved.error());
  const std::string& target = *resolved;
  const fs::path t(target);
  const fs::path folder = t.has_parent_path() ? t.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    return fail(MakeError(ErrorCode::kIo, path + ": the folder " + folder.string() + " does not exist"));
  }
  if (fs::is_directory(t, ec)) return fail(MakeError(ErrorCode::kIo, path + ": is a folder, not a file"));
  const fs::path normal = fs::absolute(t, ec).lexically_normal();
  for (const std::string& other : targets_) {
    if (fs::absolute(other, ec).lexically_normal() == normal) {
      return fail(MakeError(ErrorCode::kIo, path + ": is given twice (" + target + ")"));
    }
  }
  // the usual 0644, or the mode of the file it replaces
  mode_t mode = 0644;
  struct stat st {};
  if (::stat(target.c_str(), &st) == 0 && S_ISREG(st.st_mode)) mode = st.st_mode & 07777;
  InstallHandlers();
  int fd = -1;
  {
    BlockSignals blocked;  // (made and registered as one step)
    auto made = MakeTemporary(target, path);
    if (!made) return fail(made.error());
    fd = made->second;
    temporaries_.push_back(made->first);
    slots_.push_back(Register(made->first));
    paths_.push_back(path);
    targets_.push_back(target);
  }
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string reason = Reason();
      ::close(fd);
      return fail(MakeError(ErrorCode::kIo, path + ": write failed (" + reason + ")"));
    }
    written += std::size_t(n);
  }
  ::fchmod(fd, mode);
  if (::close(fd) != 0) {
    const std::string reason = Reason();
    return fail(MakeError(ErrorCode::kIo, path + ": cannot be written (" + reason + ")"));
  }
  return Status::Ok();
}

Status AtomicFileSet::Commit() {
  BlockSignals blocked;  // the renames as one step
  // hard links to the files about to be replaced, to put them back if a later rename fails
  std::vector<std::string> backups(targets_.size());
  std::vector<bool> existed(targets_.size(), false);
  for (std::size_t i = 0; i < targets_.size(); ++i) {
    struct stat st {};
    existed[i] = ::lstat(targets_[i].c_str(), &st) == 0;
    if (!existed[i] || targets_.size() == 1) continue;  // (one file: nothing to put back)
    auto made = MakeTemporary(targets_[i], paths_[i]);
    if (!made) continue;
    ::close(made->second);
    ::unlink(made->first.c_str());
    if (::link(targets_[i].c_str(), made->first.c_str()) == 0) backups[i] = made->first;
  }
  auto drop_backups = [&] {
    for (const std::string& b : backups) {
      if (!b.empty()) ::unlink(b.c_str());
    }
  };
  for (std::size_t i = 0; i < targets_.size(); ++i) {
    if (std::rename(temporaries_[i].c_str(), targets_[i].c_str()) == 0) continue;
    const std::string reason = Reason();
    // put back what the renames before it replaced
    for (std::size_t k = 0; k < i; ++k) {
      if (!backups[k].empty()) {
        std::rename(backups[k].c_str(), targets_[k].c_str());
        backups[k].clear();
      } else if (!existed[k]) {
        ::unlink(targets_[k].c_str());
      }
    }
    drop_backups();
    const std::string path = paths_[i];
    for (std::size_t k = 0; k < i; ++k) temporaries_[k].clear();  // (already renamed)
    RemoveTemporaries();
    return MakeError(ErrorCode::kIo, path + ": cannot be written (" + reason + ")");
  }
  drop_backups();
  for (int slot : slots_) Unregister(slot);
  temporaries_.clear();
  slots_.clear();
  paths_.clear();
  targets_.clear();
  return Status::Ok();
}

Status WriteFileAtomically(const std::string& path, std::string_view content) {
  AtomicFileSet set;
  if (Status staged = set.Stage(path, content); !staged) return staged;
  return set.Commit();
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
