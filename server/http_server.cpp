#include "server/http_server.h"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>

#include "server/connection_pool.h"

namespace lightcast::server {
namespace {

thread_local GuardedStream* t_stream = nullptr;

// Clears t_stream however the connection's loop ends.
struct StreamScope {
  explicit StreamScope(GuardedStream* s) { t_stream = s; }
  ~StreamScope() { t_stream = nullptr; }
};

}  // namespace

GuardedStream* current_stream() {
  return t_stream;
}

void HttpServer::set_keep_alive(size_t max_requests, std::chrono::milliseconds idle) {
  keep_alive_max_ = max_requests == 0 ? 1 : max_requests;
  keep_alive_idle_ = idle;
}

const std::string& HttpServer::overloaded_answer() {
  static const std::string answer = [] {
    const std::string body =
        R"({"error":{"code":"overloaded","message":"too many connections are waiting for the )"
        R"(server; retry after a second","path":""}})";
    return "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\n"
           "Retry-After: 1\r\nConnection: close\r\nContent-Length: " +
           std::to_string(body.size()) + "\r\n\r\n" + body;
  }();
  return answer;
}

void HttpServer::refuse(socket_t sock) {
  const std::string& answer = overloaded_answer();
  (void)::send(sock, answer.data(), answer.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
  ::shutdown(sock, SHUT_WR);
  // What the client already sent is read (briefly, without waiting for more), so that closing
  // does not reset the connection before the client has read the answer.
  char sink[4096];
  pollfd p{sock, POLLIN, 0};
  for (int i = 0; i < 4 && ::poll(&p, 1, 5) > 0; ++i)
    if (::recv(sock, sink, sizeof sink, MSG_DONTWAIT) <= 0) break;
  ::close(sock);
}

bool HttpServer::wait_connections(std::chrono::steady_clock::time_point until) {
  std::unique_lock lock(connections_mutex_);
  return connections_changed_.wait_until(lock, until, [&] { return connections_ == 0; });
}

bool HttpServer::process_and_close_socket(socket_t sock) {
  if (ConnectionPool::rejecting()) {
    refuse(sock);
    return false;
  }
  {
    std::lock_guard lock(connections_mutex_);
    ++connections_;
  }
  struct Leave {
    HttpServer& s;
    ~Leave() {
      {
        std::lock_guard lock(s.connections_mutex_);
        --s.connections_;
      }
      s.connections_changed_.notify_all();
    }
  } leave{*this};
  GuardedStream stream(sock, limits_, abort_);
  StreamScope scope(&stream);
  bool ret = false;
  for (size_t left = keep_alive_max_; left > 0; --left) {
    const bool first = left == keep_alive_max_;
    // An idle kept-alive connection gives its thread up at once when other connections wait
    // for one, or when the server is stopping.
    const bool arrived = stream.wait_for_request(keep_alive_idle_, [&] {
      return closing_.load(std::memory_order_relaxed) || svr_sock_ == INVALID_SOCKET ||
             (!first && pool_ && pool_->has_waiting());
    });
    if (!arrived) break;
    stream.begin_request();
    bool connection_closed = false;
    ret = process_request(stream, left == 1, connection_closed, [&](httplib::Request& req) {
      stream.begin_body();
      if (on_headers_) on_headers_(req);
    });
    if (!ret || connection_closed || stream.must_close()) break;
  }
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return ret;
}

}  // namespace lightcast::server
