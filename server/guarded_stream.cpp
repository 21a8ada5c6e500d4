#include "server/guarded_stream.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace lightcast::server {
namespace {

using Clock = GuardedStream::Clock;

// How often a wait wakes to see whether the server aborts all I/O.
constexpr auto kSlice = std::chrono::milliseconds(100);

void address_of(const sockaddr_storage& address, socklen_t length, std::string& ip, int& port) {
  char host[NI_MAXHOST] = {};
  if (getnameinfo(reinterpret_cast<const sockaddr*>(&address), length, host, sizeof host, nullptr,
                  0, NI_NUMERICHOST) == 0)
    ip = host;
  if (address.ss_family == AF_INET)
    port = ntohs(reinterpret_cast<const sockaddr_in*>(&address)->sin_port);
  else if (address.ss_family == AF_INET6)
    port = ntohs(reinterpret_cast<const sockaddr_in6*>(&address)->sin6_port);
}

}  // namespace

GuardedStream::GuardedStream(int fd, const StreamLimits& limits, const std::atomic<bool>& abort)
    : fd_(fd), limits_(limits), abort_(abort) {
  begin_request();
}

void GuardedStream::begin_request() {
  phase_ = Phase::headers;
  read_deadline_ = Clock::now() + limits_.header_timeout;
  read_budget_ = limits_.max_header_bytes;
  writing_ = false;
  body_timed_out_ = false;
  must_close_ = false;
}

void GuardedStream::begin_body() {
  phase_ = Phase::body;
  read_deadline_ = Clock::now() + limits_.body_timeout;
  // The body's bytes, what the service reads and drops past its limit so that the client sees
  // its 413 (request_body.cpp: up to the limit again, at most 64 MiB), and framing (chunk sizes,
  // multipart boundaries and part headers); what is stored is counted again, exactly, where it
  // is stored.
  const size_t body = limits_.max_body_bytes;
  read_budget_ = body + std::min(body, size_t{64} << 20) + body / 8 + 64 * 1024;
  // Bytes already buffered beyond the headers belong to the body.
  read_budget_ -= std::min(read_budget_, buffer_end_ - buffer_begin_);
}

bool GuardedStream::wait(short events, Clock::time_point deadline) const {
  const auto limit = std::min(deadline, Clock::now() + limits_.pause);
  for (;;) {
    if (abort_.load(std::memory_order_relaxed)) return false;
    const auto now = Clock::now();
    if (now >= limit) return false;
    const auto slice = std::min<Clock::duration>(limit - now, kSlice);
    pollfd p{fd_, events, 0};
    const int ms = static_cast<int>(std::chrono::ceil<std::chrono::milliseconds>(slice).count());
    const int n = ::poll(&p, 1, ms);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return false;
    if (n > 0) return (p.revents & (events | POLLHUP | POLLERR)) != 0;
  }
}

bool GuardedStream::wait_for_request(std::chrono::milliseconds timeout,
                                     const std::function<bool()>& give_up) {
  if (buffer_end_ > buffer_begin_) return true;
  const auto until = Clock::now() + timeout;
  for (;;) {
    if (give_up() || abort_.load(std::memory_order_relaxed)) return false;
    const auto now = Clock::now();
    if (now >= until) return false;
    pollfd p{fd_, POLLIN, 0};
    const auto slice = std::min<Clock::duration>(until - now, kSlice);
    const int n = ::poll(
        &p, 1, static_cast<int>(std::chrono::ceil<std::chrono::milliseconds>(slice).count()));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return false;
    if (n == 0) continue;
    if (p.revents & (POLLERR | POLLNVAL)) return false;
    // Readable or hung up: a peer that closed reads 0 bytes and the connection ends there.
    return true;
  }
}

bool GuardedStream::is_readable() const {
  return buffer_end_ > buffer_begin_ || wait(POLLIN, read_deadline_);
}

bool GuardedStream::is_writable() const {
  const auto deadline = writing_ ? write_deadline_ : Clock::now() + limits_.answer_timeout;
  if (!wait(POLLOUT, deadline)) return false;
  // As cpp-httplib's is_socket_alive: a peer that has gone is not worth writing to.
  char byte;
  const ssize_t n = ::recv(fd_, &byte, 1, MSG_PEEK | MSG_DONTWAIT);
  return n != 0 && !(n < 0 && errno != EAGAIN && errno != EWOULDBLOCK);
}

ssize_t GuardedStream::read(char* ptr, size_t size) {
  if (size == 0) return 0;
  if (buffer_end_ == buffer_begin_) {
    if (read_budget_ == 0) {  // the phase's bytes are used up: the connection ends
      must_close_ = true;
      return -1;
    }
    if (!wait(POLLIN, read_deadline_)) {
      if (phase_ == Phase::body) body_timed_out_ = true;
      must_close_ = true;
      return -1;
    }
    ssize_t n;
    do {
      n = ::recv(fd_, buffer_, std::min(kBufferSize, read_budget_), MSG_DONTWAIT);
    } while (n < 0 && errno == EINTR);
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      // poll said readable but nothing came (a spurious wake-up): report no progress as an
      // error only once the deadline is past.
      return Clock::now() < read_deadline_ ? read(ptr, size) : -1;
    }
    if (n <= 0) return n;
    read_budget_ -= static_cast<size_t>(n);
    buffer_begin_ = 0;
    buffer_end_ = static_cast<size_t>(n);
  }
  const size_t n = std::min(size, buffer_end_ - buffer_begin_);
  std::memcpy(ptr, buffer_ + buffer_begin_, n);
  buffer_begin_ += n;
  return static_cast<ssize_t>(n);
}

ssize_t GuardedStream::write(const char* ptr, size_t size) {
  if (!writing_) {
    writing_ = true;
    write_deadline_ = Clock::now() + limits_.answer_timeout;
  }
  size_t written = 0;
  while (written < size) {
    if (!wait(POLLOUT, write_deadline_)) return written ? static_cast<ssize_t>(written) : -1;
    const ssize_t n = ::send(fd_, ptr + written, size - written, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0 && (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK)) continue;
    if (n < 0) return written ? static_cast<ssize_t>(written) : -1;
    written += static_cast<size_t>(n);
  }
  return static_cast<ssize_t>(written);
}

void GuardedStream::get_remote_ip_and_port(std::string& ip, int& port) const {
  sockaddr_storage address{};
  socklen_t length = sizeof address;
  if (::getpeername(fd_, reinterpret_cast<sockaddr*>(&address), &length) == 0)
    address_of(address, length, ip, port);
}

void GuardedStream::get_local_ip_and_port(std::string& ip, int& port) const {
  sockaddr_storage address{};
  socklen_t length = sizeof address;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&address), &length) == 0)
    address_of(address, length, ip, port);
}

}  // namespace lightcast::server
