// The bytes of request bodies the server holds at once, all connections together. A body is
// read before its request waits for a worker (so that a slow upload holds no worker), which
// means many bodies can be in memory at once; this bounds them. Each body takes what its
// buffers allocate as they grow; one that does not fit is refused (503) and its connection
// closed, and what it held is given back when its request ends.
#pragma once

#include <atomic>
#include <cstddef>

namespace lightcast::server {

class BodyMemory {
 public:
  explicit BodyMemory(size_t capacity) : capacity_(capacity) {}
  size_t capacity() const { return capacity_; }
  size_t used() const { return used_.load(std::memory_order_relaxed); }

  // What one request holds; given back when it goes.
  class Hold {
   public:
    explicit Hold(BodyMemory& owner) : owner_(owner) {}
    ~Hold() { owner_.used_.fetch_sub(held_, std::memory_order_relaxed); }
    Hold(const Hold&) = delete;
    Hold& operator=(const Hold&) = delete;
    // Takes `bytes` more; false (nothing taken) when they do not fit.
    bool take(size_t bytes) {
      size_t used = owner_.used_.load(std::memory_order_relaxed);
      do {
        if (bytes > owner_.capacity_ || used > owner_.capacity_ - bytes) return false;
      } while (!owner_.used_.compare_exchange_weak(used, used + bytes, std::memory_order_relaxed));
      held_ += bytes;
      return true;
    }
    // Gives `bytes` of what it holds back (a buffer that went).
    void give(size_t bytes) {
      bytes = bytes < held_ ? bytes : held_;
      owner_.used_.fetch_sub(bytes, std::memory_order_relaxed);
      held_ -= bytes;
    }
    size_t held() const { return held_; }

   private:
    BodyMemory& owner_;
    size_t held_ = 0;
  };

 private:
  const size_t capacity_;
  std::atomic<size_t> used_{0};
};

}  // namespace lightcast::server
