#include "imhap/core/recycling_allocator.h"

#include <algorithm>
#include <cstdint>
#include <new>
#include <vector>

#if defined(__SANITIZE_ADDRESS__)
#define IMHAP_KEEP_BUFFERS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define IMHAP_KEEP_BUFFERS 0
#endif
#endif
#ifndef IMHAP_KEEP_BUFFERS
#define IMHAP_KEEP_BUFFERS 1
#endif

namespace imhap::detail {
namespace {

// every buffer starts with a header that records its usable size
constexpr std::size_t kHeader = 16;
constexpr std::size_t kMinKept = 64 * 1024;          // smaller buffers go straight back
constexpr std::size_t kMaxKeptBytes = 64u << 20;     // per thread
constexpr std::size_t kMaxKeptBuffers = 32;

std::size_t& SizeOf(void* raw) { return *static_cast<std::size_t*>(raw); }

// 0 before the thread's cache exists, 1 while it does, 2 after it was destroyed (at thread or
// program exit, possibly before static clips are freed): trivially destructible, so it can be
// read at any time
thread_local int cache_state = 0;

struct Kept {
  std::vector<void*> buffers;  // raw pointers (header first)
  std::size_t bytes = 0;
  Kept() { cache_state = 1; }
  ~Kept() {
    cache_state = 2;
    for (void* raw : buffers) ::operator delete(raw);
  }
};

Kept& ThreadKept() {
  thread_local Kept kept;
  return kept;
}

bool CacheUsable() { return cache_state != 2; }

}  // namespace

void* RecyclingAllocate(std::size_t bytes) {
  if (IMHAP_KEEP_BUFFERS && bytes >= kMinKept && CacheUsable()) {
    Kept& kept = ThreadKept();
    // the smallest kept buffer that fits, if it is not more than twice too big
    auto best = kept.buffers.end();
    for (auto it = kept.buffers.begin(); it != kept.buffers.end(); ++it) {
      const std::size_t size = SizeOf(*it);
      if (size >= bytes && size <= 2 * bytes && (best == kept.buffers.end() || size < SizeOf(*best))) best = it;
    }
    if (best != kept.buffers.end()) {
      void* raw = *best;
      kept.bytes -= SizeOf(raw);
      kept.buffers.erase(best);
      return static_cast<char*>(raw) + kHeader;
    }
  }
  void* raw = ::operator new(bytes + kHeader);
  SizeOf(raw) = bytes;
  return static_cast<char*>(raw) + kHeader;
}

void RecyclingFree(void* pointer) {
  if (pointer == nullptr) return;
  void* raw = static_cast<char*>(pointer) - kHeader;
  const std::size_t size = SizeOf(raw);
  if (IMHAP_KEEP_BUFFERS && size >= kMinKept && CacheUsable()) {
    Kept& kept = ThreadKept();
    if (kept.buffers.size() < kMaxKeptBuffers && kept.bytes + size <= kMaxKeptBytes) {
      kept.buffers.push_back(raw);
      kept.bytes += size;
      return;
    }
  }
  ::operator delete(raw);
}

void ReleaseRecycledBuffers() {
  if (!CacheUsable() || cache_state == 0) return;
  Kept& kept = ThreadKept();
  for (void* raw : kept.buffers) ::operator delete(raw);
  kept.buffers.clear();
  kept.bytes = 0;
}

}  // namespace imhap::detail
