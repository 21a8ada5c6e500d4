// The threads that serve cpp-httplib's connections, handing each new connection to the thread
// that went idle last. Why: cpp-httplib's own ThreadPool wakes whichever thread a condition
// variable picks, which in practice rotates through all of them (the pool has workers + queue +
// 16 threads), so a client opening a connection per request (curl in a loop) met a thread whose
// caches, TBB arena slot and allocator arena were cold, or had never run, and such requests took
// much longer than on a kept-alive connection (bench/http_bench). Most recently idle first keeps
// the same few threads busy and warm, and the rest asleep.
#pragma once

#include <httplib.h>

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace lightcast::server {

class ConnectionPool final : public httplib::TaskQueue {
 public:
  // `threads` start at once; while all are busy, more start, up to `max_threads` (threads
  // blocked on slow clients cost little but their stacks). `max_waiting`: connections that may
  // wait for a thread beyond those; each further one is handed to a thread of its own that
  // refuses it (rejecting() is true there) and closes it at once.
  explicit ConnectionPool(size_t threads, size_t max_waiting = SIZE_MAX, size_t max_threads = 0);
  ~ConnectionPool() override;
  ConnectionPool(const ConnectionPool&) = delete;
  ConnectionPool& operator=(const ConnectionPool&) = delete;

  // Runs `fn` on the most recently idle thread, or, when every thread is busy, queues it for
  // the first to finish (first come, first served).
  void enqueue(std::function<void()> fn) override;
  // Runs what is queued, then joins every thread. Idempotent.
  void shutdown() override;
  // Threads waiting for a job now.
  size_t idle_threads();
  // Connections waiting for a thread now (lock-free: asked by every idle connection).
  bool has_waiting() const { return waiting_.load(std::memory_order_relaxed) > 0; }
  // True on the thread that runs refused connections' jobs.
  static bool rejecting();

 private:
  struct Worker {
    std::condition_variable wake;
    std::function<void()> job;  // handed over by enqueue() while the worker was idle
  };
  void run(Worker& worker);
  void run_rejects();

  std::mutex mutex_;
  std::vector<std::unique_ptr<Worker>> workers_;
  std::vector<Worker*> idle_;  // the most recently idle last
  std::deque<std::function<void()>> queued_;
  const size_t max_waiting_;
  const size_t max_threads_;
  std::atomic<size_t> waiting_{0};
  std::deque<std::function<void()>> rejects_;
  std::condition_variable rejects_wake_;
  std::thread reject_thread_;
  bool shutdown_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace lightcast::server
