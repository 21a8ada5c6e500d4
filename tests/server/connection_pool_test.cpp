// The connection pool: every job runs once, jobs beyond the threads wait their turn, shutdown
// runs what is queued, and a thread that just went idle is the one that takes the next job.
#include "server/connection_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <set>
#include <thread>

namespace lightcast::server {
namespace {

TEST(ConnectionPool, RunsEveryJobOnceEvenWithMoreJobsThanThreads) {
  std::atomic<int> ran{0};
  {
    ConnectionPool pool(3);
    for (int i = 0; i < 200; ++i)
      pool.enqueue([&] {
        std::this_thread::sleep_for(std::chrono::microseconds(50));
        ++ran;
      });
    pool.shutdown();  // runs what is still queued first
    EXPECT_EQ(ran.load(), 200);
  }
  EXPECT_EQ(ran.load(), 200);
}

// Waits until all `n` threads of the pool wait for work (as between two connections).
void wait_all_idle(ConnectionPool& pool, size_t n) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (pool.idle_threads() != n && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  ASSERT_EQ(pool.idle_threads(), n);
}

TEST(ConnectionPool, JobsOneAfterAnotherRunOnTheThreadThatWentIdleLast) {
  ConnectionPool pool(16);
  std::set<std::thread::id> threads;
  for (int i = 0; i < 50; ++i) {
    wait_all_idle(pool, 16);
    std::promise<std::thread::id> id;
    pool.enqueue([&] { id.set_value(std::this_thread::get_id()); });
    threads.insert(id.get_future().get());
  }
  // cpp-httplib's ThreadPool spreads such a sequence over all 16 threads.
  EXPECT_EQ(threads.size(), 1u);
}

TEST(ConnectionPool, BusyThreadsDoNotBlockTheOthers) {
  ConnectionPool pool(2);
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  pool.enqueue([released] { released.wait(); });  // one thread held, as by a slow render
  std::promise<void> second;
  pool.enqueue([&] { second.set_value(); });
  EXPECT_EQ(second.get_future().wait_for(std::chrono::seconds(5)), std::future_status::ready);
  release.set_value();
}

}  // namespace
}  // namespace lightcast::server
