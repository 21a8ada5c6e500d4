// Large geometry buffers backed by transparent huge pages where Linux allows it.
#pragma once

#include <cstddef>
#include <vector>

namespace lightcast {

// Asks the kernel to back [data, data + bytes) with transparent huge pages (madvise
// MADV_HUGEPAGE, THP mode "madvise" as Debian ships it). Only whole 2 MB pages inside the range
// are advised, only for ranges of several MB, and any failure is ignored: it is a hint.
void advise_huge_pages(void* data, size_t bytes);

// reserve(n), then the hint above, before anything touches the memory. Why: on the VMs we run
// on a page fault costs several microseconds, and first-touching 4 KB pages was ~85% of the
// time to tessellate a 1024 x 512 sphere (95 ms; 15 ms with huge pages).
template <class T, class A>
void reserve_huge(std::vector<T, A>& v, size_t n) {
  const bool fresh = v.capacity() < n;
  v.reserve(n);
  if (fresh) advise_huge_pages(v.data(), n * sizeof(T));
}

}  // namespace lightcast
