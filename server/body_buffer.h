// A request body as it arrives, in memory of its own mapping that grows with mremap: growing
// never copies, and what a body held goes back to the system the moment it is released. A
// std::string growing by doubling from the heap leaves the freed smaller buffers in the
// allocator's heap (glibc raises its mmap threshold after each freed block), so a 64 MiB body
// of unknown length cost twice that in resident memory. Pages are resident only once written.
#pragma once

#include <cstddef>
#include <string_view>

namespace lightcast::server {

class BodyBuffer {
 public:
  BodyBuffer() = default;
  ~BodyBuffer();
  BodyBuffer(BodyBuffer&& other) noexcept;
  BodyBuffer& operator=(BodyBuffer&& other) noexcept;
  BodyBuffer(const BodyBuffer&) = delete;
  BodyBuffer& operator=(const BodyBuffer&) = delete;

  // Room for at least `bytes` in all (rounded up to pages); false when the system refuses.
  bool reserve(size_t bytes);
  // Appends within the capacity (reserve first).
  void append(const char* data, size_t n);

  const char* data() const { return data_; }
  size_t size() const { return size_; }
  size_t capacity() const { return capacity_; }
  std::string_view view() const { return {data_ ? data_ : "", size_}; }

 private:
  char* data_ = nullptr;
  size_t size_ = 0;
  size_t capacity_ = 0;
};

}  // namespace lightcast::server
