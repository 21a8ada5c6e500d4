// Admission: the bounded queue in front of the workers.
#include "server/admission.h"

#include <gtest/gtest.h>

#include <future>
#include <thread>

namespace lightcast::server {
namespace {

using namespace std::chrono_literals;
auto soon() {
  return std::chrono::steady_clock::now() + 5s;
}

TEST(Admission, WorkersThenQueueThenRefusal) {
  Admission a(2, 1);
  Admission::Ticket t1, t2, t3, t4;
  EXPECT_EQ(a.enter(soon(), t1), Admission::Outcome::admitted);
  EXPECT_EQ(a.enter(soon(), t2), Admission::Outcome::admitted);
  EXPECT_TRUE(a.ready());  // the queue has room
  auto waiting = std::async(std::launch::async, [&] { return a.enter(soon(), t3); });
  while (a.waiting() != 1) std::this_thread::yield();
  EXPECT_FALSE(a.ready());
  EXPECT_EQ(a.enter(soon(), t4), Admission::Outcome::overloaded);
  t1.release();  // a worker frees up: the waiting request runs
  EXPECT_EQ(waiting.get(), Admission::Outcome::admitted);
  EXPECT_EQ(a.running(), 2u);
  EXPECT_EQ(a.waiting(), 0u);
}

TEST(Admission, WaitingPastTheDeadlineTimesOut) {
  Admission a(1, 1);
  Admission::Ticket t1, t2;
  ASSERT_EQ(a.enter(soon(), t1), Admission::Outcome::admitted);
  EXPECT_EQ(a.enter(std::chrono::steady_clock::now() + 20ms, t2), Admission::Outcome::timed_out);
  EXPECT_FALSE(t2);
  EXPECT_EQ(a.waiting(), 0u);
}

TEST(Admission, QueueOfZeroRefusesAsSoonAsWorkersAreBusy) {
  Admission a(1, 0);
  Admission::Ticket t1, t2;
  ASSERT_EQ(a.enter(soon(), t1), Admission::Outcome::admitted);
  EXPECT_FALSE(a.ready());
  EXPECT_EQ(a.enter(soon(), t2), Admission::Outcome::overloaded);
}

TEST(Admission, DrainingRefusesNewWorkAndWaitsForTheRest) {
  Admission a(1, 4);
  Admission::Ticket t1, t2;
  ASSERT_EQ(a.enter(soon(), t1), Admission::Outcome::admitted);
  a.start_draining();
  EXPECT_FALSE(a.ready());
  EXPECT_EQ(a.enter(soon(), t2), Admission::Outcome::draining);
  EXPECT_FALSE(a.wait_idle(20ms));
  std::thread later([&] {
    std::this_thread::sleep_for(30ms);
    t1.release();
  });
  EXPECT_TRUE(a.wait_idle(5s));
  later.join();
}

}  // namespace
}  // namespace lightcast::server
