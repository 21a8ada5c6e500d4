// GuardedStream: each request phase has a total time and byte budget, whatever the client's pace.
#include "server/guarded_stream.h"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>

namespace lightcast::server {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

struct SocketPair {
  int server = -1, client = -1;
  SocketPair() {
    int fds[2];
    EXPECT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, fds), 0);
    server = fds[0];
    client = fds[1];
  }
  ~SocketPair() {
    ::close(server);
    ::close(client);
  }
  void send(const std::string& s) const {
    ASSERT_EQ(::write(client, s.data(), s.size()), ssize_t(s.size()));
  }
};

// Reads until the stream fails; the bytes read.
size_t read_all(GuardedStream& stream) {
  size_t total = 0;
  char buffer[100];
  for (;;) {
    const ssize_t n = stream.read(buffer, sizeof buffer);
    if (n <= 0) return total;
    total += size_t(n);
  }
}

TEST(GuardedStream, HeadersMustArriveWithinTheirTotalTimeEvenIfBytesKeepComing) {
  SocketPair pair;
  StreamLimits limits;
  limits.pause = 5000ms;  // each byte comes well within the pause
  limits.header_timeout = 300ms;
  std::atomic<bool> abort{false}, stop{false};
  GuardedStream stream(pair.server, limits, abort);
  std::thread trickle([&] {
    for (int i = 0; i < 40 && !stop; ++i) {
      pair.send("x");
      std::this_thread::sleep_for(20ms);
    }
  });
  const auto start = Clock::now();
  stream.begin_request();
  const size_t got = read_all(stream);
  const auto took = Clock::now() - start;
  stop = true;
  trickle.join();
  EXPECT_GE(took, 280ms);
  EXPECT_LT(took, 600ms);  // not the 800 ms the trickle would last
  EXPECT_GT(got, 5u);
  EXPECT_TRUE(stream.must_close());
  EXPECT_FALSE(stream.body_timed_out());
}

TEST(GuardedStream, HeaderBytesAreBounded) {
  SocketPair pair;
  StreamLimits limits;
  limits.max_header_bytes = 1000;
  std::atomic<bool> abort{false};
  GuardedStream stream(pair.server, limits, abort);
  pair.send(std::string(5000, 'h'));
  stream.begin_request();
  EXPECT_EQ(read_all(stream), 1000u);
  EXPECT_TRUE(stream.must_close());
}

TEST(GuardedStream, BodyTimeoutIsTotalAndSaysSo) {
  SocketPair pair;
  StreamLimits limits;
  limits.body_timeout = 200ms;
  std::atomic<bool> abort{false};
  GuardedStream stream(pair.server, limits, abort);
  stream.begin_request();
  stream.begin_body();
  pair.send("{}");
  const auto start = Clock::now();
  EXPECT_EQ(read_all(stream), 2u);
  EXPECT_LT(Clock::now() - start, 500ms);
  EXPECT_TRUE(stream.body_timed_out());
}

TEST(GuardedStream, BodyBytesAreBoundedByTheLimitPlusWhatIsDroppedAndFraming) {
  SocketPair pair;
  StreamLimits limits;
  limits.max_body_bytes = 4096;
  std::atomic<bool> abort{false};
  GuardedStream stream(pair.server, limits, abort);
  stream.begin_request();
  stream.begin_body();
  std::thread sender([&] {
    const std::string chunk(4096, 'b');
    for (int i = 0; i < 64; ++i)
      if (::send(pair.client, chunk.data(), chunk.size(), MSG_NOSIGNAL) < 0) break;
    ::shutdown(pair.client, SHUT_WR);
  });
  // The limit, the same again that the service reads and drops, an eighth for framing, 64 KiB.
  EXPECT_EQ(read_all(stream), 4096u + 4096u + 512u + 65536u);
  ::shutdown(pair.server, SHUT_RDWR);
  sender.join();
}

TEST(GuardedStream, AbortEndsAWaitAtOnce) {
  SocketPair pair;
  StreamLimits limits;
  limits.header_timeout = 10s;
  std::atomic<bool> abort{false};
  GuardedStream stream(pair.server, limits, abort);
  std::thread aborter([&] {
    std::this_thread::sleep_for(100ms);
    abort = true;
  });
  const auto start = Clock::now();
  stream.begin_request();
  char c;
  EXPECT_EQ(stream.read(&c, 1), -1);
  EXPECT_LT(Clock::now() - start, 1s);
  aborter.join();
}

TEST(GuardedStream, AnswerTimeIsTotal) {
  SocketPair pair;
  StreamLimits limits;
  limits.answer_timeout = 200ms;
  std::atomic<bool> abort{false};
  GuardedStream stream(pair.server, limits, abort);
  // Nobody reads: the socket buffer fills, then the write waits until the answer's time is up.
  const std::string big(8 << 20, 'a');
  const auto start = Clock::now();
  const ssize_t n = stream.write(big.data(), big.size());
  EXPECT_LT(n, ssize_t(big.size()));
  EXPECT_LT(Clock::now() - start, 600ms);
}

TEST(GuardedStream, WaitForRequestGivesUpWhenAsked) {
  SocketPair pair;
  StreamLimits limits;
  std::atomic<bool> abort{false};
  GuardedStream stream(pair.server, limits, abort);
  const auto start = Clock::now();
  int asked = 0;
  EXPECT_FALSE(stream.wait_for_request(5s, [&] { return ++asked > 2; }));
  EXPECT_LT(Clock::now() - start, 1s);
  pair.send("G");
  EXPECT_TRUE(stream.wait_for_request(5s, [] { return false; }));
}

}  // namespace
}  // namespace lightcast::server
