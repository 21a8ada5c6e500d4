// Large buffers: uninitialised on resize, backed by transparent huge pages, faulted in at once.
//
// The renderer's and loaders' outputs are tens of megabytes written in full right after they are
// sized. Three costs of that are avoidable: std::vector's zero-fill before the real values, the
// first touch of every 4 KB page (a trap of several microseconds each on a VM), and the TLB misses
// of 4 KB pages. docs/PERFORMANCE.md has the figures of the benchmarks that measure them.
#pragma once

#include <cstddef>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

namespace lightcast {

// An allocator whose construct() default-initialises (nothing for float) rather than
// value-initialises (zero), so that resize() leaves new elements of trivial types uninitialised.
template <class T>
struct DefaultInitAllocator : std::allocator<T> {
  using value_type = T;
  template <class U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  DefaultInitAllocator() = default;
  template <class U>
  DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}

  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

// A vector for outputs written in full right after they are sized.
template <class T>
using Buffer = std::vector<T, DefaultInitAllocator<T>>;

// Asks the kernel to back [data, data + bytes) with transparent huge pages (madvise
// MADV_HUGEPAGE, THP mode "madvise" as Debian ships it). Only whole 2 MB pages inside the range
// are advised, only for ranges of several MB, and any failure is ignored: it is a hint.
void advise_huge_pages(void* data, size_t bytes);

// Makes the pages of [data, data + bytes) present and writable now (madvise
// MADV_POPULATE_WRITE, Linux 5.14), without touching their contents: one system call instead of
// a fault per page. Only for buffers that are about to be written in full. Ranges under 256 KB
// are left alone; any failure is ignored.
void prefault(void* data, size_t bytes);

// reserve(n), then the huge-page hint, before anything touches the memory.
template <class T, class A>
void reserve_huge(std::vector<T, A>& v, size_t n) {
  const bool fresh = v.capacity() < n;
  v.reserve(n);
  if (fresh) advise_huge_pages(v.data(), n * sizeof(T));
}

// reserve_huge(v, n), then prefault the new storage.
template <class T, class A>
void reserve_prefaulted(std::vector<T, A>& v, size_t n) {
  const bool fresh = v.capacity() < n;
  reserve_huge(v, n);
  if (fresh) prefault(v.data(), n * sizeof(T));
}

}  // namespace lightcast
