// Cooperative cancellation. The server runs each request under a TBB task group context that
// its deadline cancels; a cancelled context stops parallel loops from taking more work, but
// whatever the loop was filling is then incomplete. Every stage that hands a parallel loop's
// result to the next checks here first, so incomplete data (half-culled index lists, unfilled
// vertex buffers) never reaches Embree or an encoder. Serial loops whose length a client
// controls poll with CancelPoll, so that a cancelled request stops within a bounded stretch of
// work wherever it is (the server answers 504 about a second after the deadline at most).
#pragma once

#include <tbb/task_group.h>

#include <cstdint>
#include <stdexcept>

namespace lightcast {

// Thrown when the computation was cancelled; callers above core turn it into a 504.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("the computation was cancelled (deadline or shutdown)") {}
};

inline void throw_if_cancelled() {
  if (tbb::is_current_task_group_canceling()) throw Cancelled();
}

// For serial loops: tick() once per step; every `interval` steps it checks for cancellation.
// The check reads the current task's context (a thread-local lookup), so the interval only
// needs to keep that out of the innermost loops; 4096 cheap steps take microseconds.
class CancelPoll {
 public:
  explicit CancelPoll(uint32_t interval = 4096) : interval_(interval), left_(interval) {}
  void tick() {
    if (--left_ == 0) {
      left_ = interval_;
      throw_if_cancelled();
    }
  }
  // Counts `steps` at once (a step of known cost, e.g. a row of n items).
  void tick(uint64_t steps) {
    if (steps >= left_) {
      left_ = interval_;
      throw_if_cancelled();
    } else {
      left_ -= static_cast<uint32_t>(steps);
    }
  }

 private:
  uint32_t interval_;
  uint32_t left_;
};

}  // namespace lightcast
