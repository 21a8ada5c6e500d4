// The byte-budget LRU behind the geometry store: order of eviction, accounting, one build per
// key under concurrency, failed builds, values in use outliving their eviction.
#include "core/byte_budget_cache.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

namespace lightcast {
namespace {

std::shared_ptr<const int> boxed(int v) {
  return std::make_shared<const int>(v);
}

TEST(ByteBudgetCache, EvictsLeastRecentlyUsedFirstAndCountsBytes) {
  ByteBudgetCache cache(100);
  ASSERT_TRUE(cache.put<int>("a:1", boxed(1), 40));
  ASSERT_TRUE(cache.put<int>("a:2", boxed(2), 40));
  EXPECT_EQ(cache.bytes(), 80u);
  ASSERT_TRUE(cache.find<int>("a:1"));  // a:1 is now the most recent: a:2 goes first
  ASSERT_TRUE(cache.put<int>("b:3", boxed(3), 40));
  EXPECT_EQ(cache.find<int>("a:2"), nullptr);
  ASSERT_TRUE(cache.find<int>("a:1"));
  EXPECT_EQ(*cache.find<int>("b:3"), 3);
  EXPECT_EQ(cache.bytes(), 80u);
  const CacheKindStats a = cache.stats("a");
  EXPECT_EQ(a.entries, 1u);
  EXPECT_EQ(a.bytes, 40u);
  EXPECT_EQ(a.evictions, 1u);
  EXPECT_EQ(a.hits, 2u);
  EXPECT_EQ(a.misses, 1u);
  EXPECT_EQ(cache.stats("b").entries, 1u);
  EXPECT_EQ(cache.stats("b").hits, 1u);
}

TEST(ByteBudgetCache, PeekNeitherCountsNorTouches) {
  ByteBudgetCache cache(100);
  cache.put<int>("a:1", boxed(1), 50);
  cache.put<int>("a:2", boxed(2), 50);
  ASSERT_TRUE(cache.peek<int>("a:1"));  // not made recent: still the first to go
  EXPECT_EQ(cache.stats("a").hits, 0u);
  cache.put<int>("a:3", boxed(3), 50);
  EXPECT_EQ(cache.peek<int>("a:1"), nullptr);
  EXPECT_TRUE(cache.peek<int>("a:2"));
}

TEST(ByteBudgetCache, AValueOverTheBudgetIsNotKeptAndEvictsNothing) {
  ByteBudgetCache cache(100);
  cache.put<int>("a:1", boxed(1), 60);
  EXPECT_FALSE(cache.put<int>("a:big", boxed(2), 101));
  EXPECT_TRUE(cache.peek<int>("a:1"));
  bool hit = true;
  const auto v = cache.get_or_build<int>(
      "a:big2",
      [] {
        return std::pair{boxed(7), size_t{500}};
      },
      &hit);
  EXPECT_FALSE(hit);
  EXPECT_EQ(*v, 7);  // returned to its caller, not kept
  EXPECT_EQ(cache.peek<int>("a:big2"), nullptr);
  EXPECT_TRUE(cache.peek<int>("a:1"));
  EXPECT_EQ(cache.bytes(), 60u);
}

TEST(ByteBudgetCache, ReplacingAKeyReplacesItsBytes) {
  ByteBudgetCache cache(100);
  cache.put<int>("a:1", boxed(1), 60);
  cache.put<int>("a:1", boxed(2), 30);
  EXPECT_EQ(cache.bytes(), 30u);
  EXPECT_EQ(*cache.peek<int>("a:1"), 2);
  EXPECT_EQ(cache.stats("a").entries, 1u);
  EXPECT_TRUE(cache.erase("a:1"));
  EXPECT_FALSE(cache.erase("a:1"));
  EXPECT_EQ(cache.bytes(), 0u);
}

TEST(ByteBudgetCache, WhatARequestHoldsOutlivesItsEviction) {
  ByteBudgetCache cache(100);
  cache.put<std::vector<int>>("a:1", std::make_shared<const std::vector<int>>(1000, 42), 100);
  const auto held = cache.find<std::vector<int>>("a:1");
  cache.put<int>("a:2", boxed(2), 100);  // evicts a:1
  EXPECT_EQ(cache.peek<std::vector<int>>("a:1"), nullptr);
  ASSERT_EQ(held->size(), 1000u);
  EXPECT_EQ((*held)[999], 42);
}

TEST(ByteBudgetCache, ConcurrentCallersBuildOnce) {
  ByteBudgetCache cache(1000);
  std::atomic<int> builds{0};
  std::atomic<int> hits{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&] {
      bool hit = false;
      const auto v = cache.get_or_build<int>(
          "a:x",
          [&] {
            builds += 1;
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
            return std::pair{boxed(5), size_t{10}};
          },
          &hit);
      EXPECT_EQ(*v, 5);
      hits += hit ? 1 : 0;
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(builds.load(), 1);
  EXPECT_EQ(hits.load(), 7);
  EXPECT_EQ(cache.stats("a").misses, 1u);
  EXPECT_EQ(cache.stats("a").hits, 7u);
}

TEST(ByteBudgetCache, AFailedBuildIsRetriedByAWaiter) {
  ByteBudgetCache cache(1000);
  std::atomic<int> builds{0};
  std::thread first([&] {
    EXPECT_THROW(
        cache.get_or_build<int>("a:x",
                                [&]() -> std::pair<std::shared_ptr<const int>, size_t> {
                                  builds += 1;
                                  std::this_thread::sleep_for(std::chrono::milliseconds(100));
                                  throw std::runtime_error("no");
                                }),
        std::runtime_error);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const auto v = cache.get_or_build<int>("a:x", [&] {
    builds += 1;
    return std::pair{boxed(9), size_t{1}};
  });
  first.join();
  EXPECT_EQ(*v, 9);
  EXPECT_EQ(builds.load(), 2);
  EXPECT_EQ(*cache.peek<int>("a:x"), 9);
}

}  // namespace
}  // namespace lightcast
