// An allocator that keeps freed large buffers for reuse, for clip frames.
//
// A clip frame is about 2 KB and a clip holds hundreds of them; interactive use makes and drops
// clips many times a second. Fresh memory from the operating system costs a page fault per 4 KB
// the first time it is written, and on virtual machines that dominated generation time (several
// times the cost of computing the frames). This allocator keeps up to 64 MB of freed buffers per
// thread and hands them out again, so a program that regenerates clips writes into memory it
// already has (detail::ReleaseRecycledBuffers gives them back). Buffers freed after the thread's
// cache is gone (static clips at program exit) go straight back to the system. Under
// AddressSanitizer buffers are not kept (so use-after-free is still caught).
#pragma once

#include <cstddef>

namespace imhap {
namespace detail {
void* RecyclingAllocate(std::size_t bytes);
void RecyclingFree(void* pointer);
// Frees the calling thread's kept buffers (a long-running program that is done with clips).
void ReleaseRecycledBuffers();
}  // namespace detail

template <class T>
struct RecyclingAllocator {
  using value_type = T;
  static_assert(alignof(T) <= 16, "the buffers are 16-byte aligned");

  RecyclingAllocator() = default;
  template <class U>
  RecyclingAllocator(const RecyclingAllocator<U>&) {}  // NOLINT: allocators convert implicitly

  T* allocate(std::size_t n) { return static_cast<T*>(detail::RecyclingAllocate(n * sizeof(T))); }
  void deallocate(T* pointer, std::size_t) { detail::RecyclingFree(pointer); }

  template <class U>
  bool operator==(const RecyclingAllocator<U>&) const { return true; }
};

}  // namespace imhap
