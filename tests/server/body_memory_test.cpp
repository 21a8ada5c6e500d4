// BodyMemory and the bounded server state: what bodies hold together, metric labels.
#include "server/body_memory.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "server/metrics.h"

namespace lightcast::server {
namespace {

TEST(BodyMemory, HoldsTakeUpToTheCapacityAndGiveBackWhenTheyGo) {
  BodyMemory memory(1000);
  {
    BodyMemory::Hold a(memory);
    EXPECT_TRUE(a.take(600));
    BodyMemory::Hold b(memory);
    EXPECT_FALSE(b.take(401));  // would be 1001
    EXPECT_TRUE(b.take(400));
    EXPECT_EQ(memory.used(), 1000u);
    EXPECT_FALSE(b.take(1));
    EXPECT_FALSE(b.take(SIZE_MAX));  // no wrap-around
  }
  EXPECT_EQ(memory.used(), 0u);
}

TEST(BodyMemory, ConcurrentHoldsNeverExceedTheCapacity) {
  BodyMemory memory(10'000);
  std::atomic<size_t> over{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 2000; ++i) {
        BodyMemory::Hold hold(memory);
        for (int k = 0; k < 5; ++k) hold.take(700);
        if (memory.used() > memory.capacity()) ++over;
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(over.load(), 0u);
  EXPECT_EQ(memory.used(), 0u);
}

TEST(MetricsLabels, MethodsAndStatusesComeFromFixedSets) {
  EXPECT_EQ(Metrics::method_label("GET"), "GET");
  EXPECT_EQ(Metrics::method_label("OPTIONS"), "OPTIONS");
  EXPECT_EQ(Metrics::method_label("XM00001"), "other");
  EXPECT_EQ(Metrics::method_label("get"), "other");
  EXPECT_EQ(Metrics::method_label(""), "other");
  EXPECT_EQ(Metrics::status_label(200), "200");
  EXPECT_EQ(Metrics::status_label(-1), "other");
  EXPECT_EQ(Metrics::status_label(1000), "other");
}

TEST(MetricsLabels, MadeUpMethodsAddNoSeries) {
  Metrics metrics;
  metrics.request("unmatched", "XM00000", 400, 0.001, 0, 10);
  const size_t one = metrics.text(0, 0, 2, 64, true).size();
  for (int i = 1; i < 400; ++i)
    metrics.request("unmatched", "XM" + std::to_string(i), 400, 0.001, 0, 10);
  const std::string text = metrics.text(0, 0, 2, 64, true);
  EXPECT_EQ(text.find("XM"), std::string::npos);
  EXPECT_LT(text.size(), one + 200);  // counters grow digits, not lines
}

}  // namespace
}  // namespace lightcast::server
