// Large output buffers faulted in before they are written, in one system call.
#pragma once

#include <cstddef>
#include <vector>

#include "core/huge_pages.h"

namespace lightcast {

// Makes the pages of [data, data + bytes) present and writable now (madvise
// MADV_POPULATE_WRITE, Linux 5.14), without touching their contents. Why: on the VMs we run on,
// every page fault is a trap costing several microseconds; the kernel faults a whole range in for a
// small fraction of that (24 MB: 90 ms by first touch, 2.5 ms populated). Only for buffers that
// are about to be written in full. Ranges under 256 KB are left alone; any failure is ignored.
void prefault(void* data, size_t bytes);

// reserve_huge(v, n) (huge_pages.h), then prefault the new storage.
template <class T, class A>
void reserve_prefaulted(std::vector<T, A>& v, size_t n) {
  const bool fresh = v.capacity() < n;
  reserve_huge(v, n);
  if (fresh) prefault(v.data(), n * sizeof(T));
}

}  // namespace lightcast
