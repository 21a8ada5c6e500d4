// Abandons requests that run past their deadline: one thread cancels the TBB context a request
// computes in, so its parallel loops stop taking work and its worker is freed; the handler then
// answers 504. Serial stretches (parsing, one tile) finish first, so abandoning takes at most
// about one such stretch.
#pragma once

#include <tbb/task_group.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <thread>

namespace lightcast::server {

class DeadlineWatch {
 public:
  using Clock = std::chrono::steady_clock;
  using Context = tbb::task_group_context;

  DeadlineWatch();
  ~DeadlineWatch();
  DeadlineWatch(const DeadlineWatch&) = delete;
  DeadlineWatch& operator=(const DeadlineWatch&) = delete;

  // Cancels `context` at `deadline` unless remove()d first.
  uint64_t add(Context* context, Clock::time_point deadline);
  void remove(uint64_t id);

  // add() for as long as it lives: however the computation ends (an exception included), the
  // watch never keeps a context that has gone.
  class Registration {
   public:
    Registration(DeadlineWatch& watch, Context* context, Clock::time_point deadline)
        : watch_(watch), id_(watch.add(context, deadline)) {}
    ~Registration() { watch_.remove(id_); }
    Registration(const Registration&) = delete;
    Registration& operator=(const Registration&) = delete;

   private:
    DeadlineWatch& watch_;
    uint64_t id_;
  };
  // Cancels everything watched now (the drain timeout ran out).
  void cancel_all();
  // Computations cancelled more than `grace` ago that still have not ended: a stage that does
  // not poll for cancellation (a bug). Readiness reports them, so that an orchestrator can
  // replace the replica instead of sending it more work.
  size_t stuck(std::chrono::milliseconds grace);

 private:
  void run();

  struct Entry {
    Context* context;
    Clock::time_point deadline;
    bool cancelled = false;  // then `deadline` is when it was cancelled
  };
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<uint64_t, Entry> entries_;
  uint64_t next_id_ = 1;
  // When the watcher wakes next (max: it waits for a change). add() wakes it only for an
  // earlier deadline: with one configured deadline every new one is later than those watched,
  // so a busy server's requests do not each wake this thread (a context switch on the cores
  // the renders use).
  Clock::time_point wake_at_ = Clock::time_point::max();
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace lightcast::server
