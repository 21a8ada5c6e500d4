// Back-pressure: at most `workers` requests compute at once, at most `queue` more wait for a
// slot; anything beyond is refused at once (503 + Retry-After) instead of piling up. Cheap
// endpoints (health, metrics, ...) never pass through here, so they answer while renders run.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <mutex>

namespace lightcast::server {

class Admission {
 public:
  Admission(size_t workers, size_t queue) : workers_(workers), queue_(queue) {}

  enum class Outcome { admitted, overloaded, draining, timed_out };

  // A worker slot, held while the ticket lives.
  class Ticket {
   public:
    Ticket() = default;
    explicit Ticket(Admission* owner) : owner_(owner) {}
    Ticket(Ticket&& other) noexcept : owner_(other.owner_) { other.owner_ = nullptr; }
    Ticket& operator=(Ticket&& other) noexcept;
    Ticket(const Ticket&) = delete;
    Ticket& operator=(const Ticket&) = delete;
    ~Ticket() { release(); }
    void release();
    explicit operator bool() const { return owner_ != nullptr; }

   private:
    Admission* owner_ = nullptr;
  };

  // Takes a free slot, or waits in the queue (until `deadline`) when there is room there.
  Outcome enter(std::chrono::steady_clock::time_point deadline, Ticket& ticket);

  // From now on every enter() is refused with `draining`; requests already waiting still run.
  void start_draining();
  // Waits until nothing runs or waits; false when `timeout` passed first.
  bool wait_idle(std::chrono::milliseconds timeout);

  bool ready() const;  // not draining and the queue has room
  size_t running() const;
  size_t waiting() const;
  size_t workers() const { return workers_; }
  size_t queue_capacity() const { return queue_; }

 private:
  void leave();

  const size_t workers_;
  const size_t queue_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  size_t running_ = 0;
  size_t waiting_ = 0;
  bool draining_ = false;
};

}  // namespace lightcast::server
