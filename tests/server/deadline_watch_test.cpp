// DeadlineWatch: cancels at the deadline, keeps a cancelled computation visible until it ends.
#include "server/deadline_watch.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace lightcast::server {
namespace {

using namespace std::chrono_literals;

TEST(DeadlineWatch, CancelsAtTheDeadlineAndReportsWhatDoesNotStop) {
  DeadlineWatch watch;
  tbb::task_group_context context;
  {
    DeadlineWatch::Registration registration(watch, &context, DeadlineWatch::Clock::now() + 50ms);
    EXPECT_FALSE(context.is_group_execution_cancelled());
    const auto give_up = DeadlineWatch::Clock::now() + 5s;
    while (!context.is_group_execution_cancelled() && DeadlineWatch::Clock::now() < give_up)
      std::this_thread::sleep_for(1ms);
    EXPECT_TRUE(context.is_group_execution_cancelled());
    EXPECT_EQ(watch.stuck(10s), 0u);  // cancelled only just now
    std::this_thread::sleep_for(30ms);
    EXPECT_EQ(watch.stuck(10ms), 1u);  // still registered: it has not ended
  }
  EXPECT_EQ(watch.stuck(0ms), 0u);  // ended: the registration went
}

TEST(DeadlineWatch, CancelAllCancelsEveryComputationNow) {
  DeadlineWatch watch;
  tbb::task_group_context a, b;
  DeadlineWatch::Registration ra(watch, &a, DeadlineWatch::Clock::now() + 1h);
  DeadlineWatch::Registration rb(watch, &b, DeadlineWatch::Clock::now() + 1h);
  watch.cancel_all();
  EXPECT_TRUE(a.is_group_execution_cancelled());
  EXPECT_TRUE(b.is_group_execution_cancelled());
}

}  // namespace
}  // namespace lightcast::server
