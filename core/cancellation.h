// Cooperative cancellation. The server runs each request under a TBB task group context that
// its deadline cancels; a cancelled context stops parallel loops from taking more work, but
// whatever the loop was filling is then incomplete. Every stage that hands a parallel loop's
// result to the next checks here first, so incomplete data (half-culled index lists, unfilled
// vertex buffers) never reaches Embree or an encoder.
#pragma once

#include <tbb/task_group.h>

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

}  // namespace lightcast
