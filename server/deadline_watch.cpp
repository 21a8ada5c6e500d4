#include "server/deadline_watch.h"

namespace lightcast::server {

DeadlineWatch::DeadlineWatch() : thread_([this] { run(); }) {}

DeadlineWatch::~DeadlineWatch() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

uint64_t DeadlineWatch::add(Context* context, Clock::time_point deadline) {
  uint64_t id;
  bool earlier;
  {
    std::lock_guard lock(mutex_);
    id = next_id_++;
    entries_[id] = {context, deadline};
    earlier = deadline < wake_at_;
    if (earlier) wake_at_ = deadline;
  }
  if (earlier) changed_.notify_all();
  return id;
}

void DeadlineWatch::remove(uint64_t id) {
  std::lock_guard lock(mutex_);
  entries_.erase(id);
}

void DeadlineWatch::cancel_all() {
  std::lock_guard lock(mutex_);
  for (auto& [id, entry] : entries_) entry.context->cancel_group_execution();
  entries_.clear();
}

void DeadlineWatch::run() {
  std::unique_lock lock(mutex_);
  while (!stop_) {
    auto next = Clock::time_point::max();
    const auto now = Clock::now();
    for (auto it = entries_.begin(); it != entries_.end();) {
      if (it->second.deadline <= now) {
        // Under the lock: remove() cannot return (and the context die) while this runs.
        it->second.context->cancel_group_execution();
        it = entries_.erase(it);
      } else {
        next = std::min(next, it->second.deadline);
        ++it;
      }
    }
    // A removed entry may leave wake_at_ earlier than needed: one spurious wake-up, no harm.
    wake_at_ = next;
    if (next == Clock::time_point::max())
      changed_.wait(lock);
    else
      changed_.wait_until(lock, next);
  }
}

}  // namespace lightcast::server
