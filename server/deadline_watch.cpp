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
  const auto now = Clock::now();
  for (auto& [id, entry] : entries_) {
    if (entry.cancelled) continue;
    entry.context->cancel_group_execution();
    entry = {entry.context, now, true};
  }
}

size_t DeadlineWatch::stuck(std::chrono::milliseconds grace) {
  std::lock_guard lock(mutex_);
  const auto now = Clock::now();
  size_t n = 0;
  for (const auto& [id, entry] : entries_)
    if (entry.cancelled && now - entry.deadline > grace) ++n;
  return n;
}

void DeadlineWatch::run() {
  std::unique_lock lock(mutex_);
  while (!stop_) {
    auto next = Clock::time_point::max();
    const auto now = Clock::now();
    for (auto& [id, entry] : entries_) {
      if (entry.cancelled) continue;
      if (entry.deadline <= now) {
        // Under the lock: remove() cannot return (and the context die) while this runs. The
        // entry stays until remove(), so that stuck() sees a computation that does not stop.
        entry.context->cancel_group_execution();
        entry = {entry.context, now, true};
      } else {
        next = std::min(next, entry.deadline);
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
