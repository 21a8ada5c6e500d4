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

TEST(ConnectionPool, GrowsWhileEveryThreadIsBusyUpToItsBound) {
  ConnectionPool pool(2, /*max_waiting=*/100, /*max_threads=*/5);
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::atomic<int> started{0};
  for (int i = 0; i < 5; ++i)
    pool.enqueue([&, released] {
      ++started;
      released.wait();
    });
  // Five jobs run at once on 2 + 3 grown threads; a sixth waits for one of them.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (started < 5 && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_EQ(started.load(), 5);
  std::promise<void> sixth;
  pool.enqueue([&] { sixth.set_value(); });
  EXPECT_TRUE(pool.has_waiting());
  auto sixth_done = sixth.get_future();
  EXPECT_EQ(sixth_done.wait_for(std::chrono::milliseconds(100)), std::future_status::timeout);
  release.set_value();
  EXPECT_EQ(sixth_done.wait_for(std::chrono::seconds(5)), std::future_status::ready);
}

TEST(ConnectionPool, JobsBeyondTheWaitingBoundRunAtOnceAsRefusals) {
  ConnectionPool pool(1, /*max_waiting=*/2, /*max_threads=*/1);
  wait_all_idle(pool, 1);
  std::promise<void> release, holding;
  std::shared_future<void> released = release.get_future().share();
  pool.enqueue([&holding, released] {
    holding.set_value();
    released.wait();
  });
  holding.get_future().wait();  // the one thread is taken: what follows waits or is refused
  std::atomic<int> waited{0}, refused{0}, served_as_refusal{0};
  for (int i = 0; i < 2; ++i)
    pool.enqueue([&] {
      ++waited;
      if (ConnectionPool::rejecting()) ++served_as_refusal;
    });
  std::promise<void> refusals_done;
  std::atomic<int> left{3};
  for (int i = 0; i < 3; ++i)
    pool.enqueue([&] {
      if (ConnectionPool::rejecting()) ++refused;
      if (--left == 0) refusals_done.set_value();
    });
  // The three beyond the bound ran, on the refusing thread, while the one thread is held.
  EXPECT_EQ(refusals_done.get_future().wait_for(std::chrono::seconds(5)),
            std::future_status::ready);
  EXPECT_EQ(refused.load(), 3);
  EXPECT_EQ(waited.load(), 0);
  release.set_value();
  pool.shutdown();
  EXPECT_EQ(waited.load(), 2);
  EXPECT_EQ(served_as_refusal.load(), 0);
}

}  // namespace
}  // namespace lightcast::server
