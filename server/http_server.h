// cpp-httplib's Server with lightcast's own connection loop: each connection is served through a
// GuardedStream (total time and byte bounds per request phase, see guarded_stream.h) instead of
// cpp-httplib's SocketStream, idle keep-alive connections give their thread up as soon as other
// connections wait for one, and connections beyond the bounded queue (ConnectionPool) get a
// 503 at once. Routing, parsing and answers stay cpp-httplib's.
#pragma once

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>

#include "server/guarded_stream.h"

namespace lightcast::server {

class ConnectionPool;

class HttpServer final : public httplib::Server {
 public:
  explicit HttpServer(StreamLimits limits) : limits_(limits) {}

  // Keep-alive: requests per connection and how long an idle one is kept.
  void set_keep_alive(size_t max_requests, std::chrono::milliseconds idle);
  // The pool serving connections (to see whether others wait for a thread); set before listen.
  void set_pool(ConnectionPool* pool) { pool_ = pool; }
  // Called for every request once its headers are read (the body phase begins).
  void on_headers(std::function<void(httplib::Request&)> hook) { on_headers_ = std::move(hook); }

  // Stop waiting for further requests on idle connections (a drain has begun).
  void close_idle() { closing_ = true; }
  // Fail every read and write now (the drain ran out of time): connection threads end soon.
  void abort_io() { abort_ = true; }
  // Waits until no connection is being served, at most until `until`; false if some still are.
  bool wait_connections(std::chrono::steady_clock::time_point until);

  // The status line, headers and body of the answer a connection refused for overload gets.
  static const std::string& overloaded_answer();

 private:
  bool process_and_close_socket(socket_t sock) override;
  void refuse(socket_t sock);

  StreamLimits limits_;
  size_t keep_alive_max_ = 1000;
  std::chrono::milliseconds keep_alive_idle_{5000};
  ConnectionPool* pool_ = nullptr;
  std::function<void(httplib::Request&)> on_headers_;
  std::atomic<bool> closing_{false};
  std::atomic<bool> abort_{false};
  std::mutex connections_mutex_;
  std::condition_variable connections_changed_;
  size_t connections_ = 0;
};

// The stream of the request being handled on this thread (null outside a request): the service
// asks it why a body read failed.
GuardedStream* current_stream();

}  // namespace lightcast::server
