#include "server/connection_pool.h"

#include <algorithm>
#include <utility>

namespace lightcast::server {

namespace {
thread_local bool t_rejecting = false;
}  // namespace

bool ConnectionPool::rejecting() {
  return t_rejecting;
}

ConnectionPool::ConnectionPool(size_t threads, size_t max_waiting, size_t max_threads)
    : max_waiting_(max_waiting), max_threads_(std::max(threads, max_threads)) {
  workers_.reserve(threads);
  for (size_t i = 0; i < threads; ++i) workers_.push_back(std::make_unique<Worker>());
  threads_.reserve(threads);
  for (auto& w : workers_) threads_.emplace_back([this, w = w.get()] { run(*w); });
  reject_thread_ = std::thread([this] { run_rejects(); });
}

ConnectionPool::~ConnectionPool() {
  shutdown();
}

void ConnectionPool::enqueue(std::function<void()> fn) {
  if (!fn) return;  // an empty job would leave its worker waiting for good
  std::unique_lock lock(mutex_);
  if (shutdown_) {
    // cpp-httplib enqueues and shuts down from its one listening thread, so this does not
    // happen; should it, the job (a connection to close) runs here rather than being dropped.
    lock.unlock();
    fn();
    return;
  }
  if (idle_.empty() && workers_.size() < max_threads_) {
    // Every thread is busy (slow uploads, say): one more, up to the bound, rather than a wait.
    workers_.push_back(std::make_unique<Worker>());
    Worker* w = workers_.back().get();
    w->job = std::move(fn);
    threads_.emplace_back([this, w] { run(*w); });
    return;
  }
  if (idle_.empty()) {
    if (queued_.size() >= max_waiting_) {
      rejects_.push_back(std::move(fn));
      lock.unlock();
      rejects_wake_.notify_one();
      return;
    }
    queued_.push_back(std::move(fn));
    waiting_.store(queued_.size(), std::memory_order_relaxed);
    return;
  }
  Worker* w = idle_.back();
  idle_.pop_back();
  w->job = std::move(fn);
  lock.unlock();
  w->wake.notify_one();
}

size_t ConnectionPool::idle_threads() {
  std::lock_guard lock(mutex_);
  return idle_.size();
}

void ConnectionPool::shutdown() {
  {
    std::lock_guard lock(mutex_);
    if (shutdown_) return;
    shutdown_ = true;
  }
  for (auto& w : workers_) w->wake.notify_one();
  rejects_wake_.notify_one();
  for (auto& t : threads_) t.join();
  reject_thread_.join();
}

void ConnectionPool::run_rejects() {
  t_rejecting = true;
  std::unique_lock lock(mutex_);
  for (;;) {
    rejects_wake_.wait(lock, [&] { return !rejects_.empty() || shutdown_; });
    if (rejects_.empty()) return;  // shut down with nothing left to refuse
    auto fn = std::move(rejects_.front());
    rejects_.pop_front();
    lock.unlock();
    fn();
    lock.lock();
  }
}

void ConnectionPool::run(Worker& w) {
  std::unique_lock lock(mutex_);
  for (;;) {
    std::function<void()> fn;
    if (w.job) {
      fn = std::exchange(w.job, nullptr);
    } else if (!queued_.empty()) {
      fn = std::move(queued_.front());
      queued_.pop_front();
      waiting_.store(queued_.size(), std::memory_order_relaxed);
    } else if (shutdown_) {
      return;
    } else {
      idle_.push_back(&w);
      w.wake.wait(lock, [&] { return w.job || shutdown_; });
      // Woken for the shutdown with no job: still listed as idle.
      if (!w.job) idle_.erase(std::find(idle_.begin(), idle_.end(), &w));
      continue;
    }
    lock.unlock();
    fn();
    lock.lock();
  }
}

}  // namespace lightcast::server
