// A connection's socket as cpp-httplib reads and writes it, with bounds that cpp-httplib's own
// SocketStream lacks: its timeouts are per receive, so a client trickling a byte a second holds a
// connection thread for ever, and nothing bounds how many header lines it may send. Here each
// phase of a request has a total time and a byte budget:
//   headers: the request line and headers within `header_timeout` and `max_header_bytes`;
//   body:    the body (raw, as framed on the wire) within `body_timeout` and `max_body_bytes`;
//   answer:  the answer written within `answer_timeout` of its first byte.
// A phase over its time or bytes fails the read or write, which ends the connection. Every wait
// is also cut short when the server aborts all I/O (a drain that ran out of time).
#pragma once

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <functional>
#include <string>

namespace lightcast::server {

struct StreamLimits {
  std::chrono::milliseconds pause{30000};  // longest wait for any one receive or send
  std::chrono::milliseconds header_timeout{10000};
  std::chrono::milliseconds body_timeout{60000};
  std::chrono::milliseconds answer_timeout{60000};
  size_t max_header_bytes = 64 * 1024;
  size_t max_body_bytes = size_t{256} << 20;
};

class GuardedStream final : public httplib::Stream {
 public:
  using Clock = std::chrono::steady_clock;

  // `abort` (owned by the server) set: every wait ends at once with a failure.
  GuardedStream(int fd, const StreamLimits& limits, const std::atomic<bool>& abort);

  // A request starts: its first byte is here (or expected); the headers phase begins.
  void begin_request();
  // The headers have been read: the body phase begins.
  void begin_body();
  // Why the last read failed, for the answer: the body took too long or was too large.
  bool body_timed_out() const { return body_timed_out_; }
  // The connection cannot go on: a read ran out of time or bytes (the request's rest is still
  // on the wire), or the answer said Connection: close.
  bool must_close() const { return must_close_; }
  void close_after_answer() { must_close_ = true; }

  // Waits until a byte is readable (or the peer closed), at most `timeout`, waking every 100 ms
  // to ask `give_up`; false on timeout, giving up, abort or a broken socket.
  bool wait_for_request(std::chrono::milliseconds timeout, const std::function<bool()>& give_up);

  bool is_readable() const override;
  bool is_writable() const override;
  ssize_t read(char* ptr, size_t size) override;
  ssize_t write(const char* ptr, size_t size) override;
  void get_remote_ip_and_port(std::string& ip, int& port) const override;
  void get_local_ip_and_port(std::string& ip, int& port) const override;
  socket_t socket() const override { return fd_; }

 private:
  enum class Phase { headers, body };
  // poll() for `events` until `deadline` (and at most `pause`), in slices that check abort_.
  bool wait(short events, Clock::time_point deadline) const;

  int fd_;
  const StreamLimits& limits_;
  const std::atomic<bool>& abort_;
  Phase phase_ = Phase::headers;
  Clock::time_point read_deadline_;
  size_t read_budget_ = 0;  // bytes the phase may still receive
  bool writing_ = false;
  Clock::time_point write_deadline_;
  bool body_timed_out_ = false;
  bool must_close_ = false;

  // Buffered reads: cpp-httplib reads request lines a byte at a time.
  static constexpr size_t kBufferSize = 4096;
  char buffer_[kBufferSize];
  size_t buffer_begin_ = 0, buffer_end_ = 0;
};

}  // namespace lightcast::server
