// A multipart/form-data body to a scene as the server does it: cpp-httplib's multipart parser
// (inside Debian's compiled library, so not instrumented, but every part it hands over is), the
// part bookkeeping of server/request_body.cpp, attach_parts, and the scene and its files. An
// in-process lightcast-server on a 127.0.0.1 port is started once; each input is POSTed as the
// body to /v1/validate, then to /v1/render or /v1/vertex-colors. The boundary is the input's
// first line when that is "--" and a valid boundary, else a fixed one. Any 5xx but 503 and 504
// (the server's own back-pressure and deadline) is a bug, as is no answer at all.
#include <httplib.h>

#include <memory>
#include <thread>

#include "fuzz/fuzz_common.h"
#include "server/config.h"
#include "server/log.h"
#include "server/service.h"

using namespace lightcast;

namespace {

constexpr std::string_view kBoundary = "lightcast-fuzz-boundary";

struct InProcessServer {
  server::Log log{server::LogLevel::error, stderr};
  std::unique_ptr<server::Service> service;
  int port = -1;

  InProcessServer() {
    server::ServerConfig c;
    c.host = "127.0.0.1";
    c.port = 0;
    c.workers = 1;
    c.render_threads = 1;
    c.queue = 4;
    c.max_body_bytes = size_t{4} << 20;
    c.max_body_memory = size_t{64} << 20;
    c.max_parts = 64;
    c.limits = fuzz::small_limits();
    // Longer than libFuzzer's -timeout=10: a slow input is a hang, not a 504.
    c.deadline = std::chrono::milliseconds(30000);
    c.max_connections = 8;
    service = std::make_unique<server::Service>(c, log);
    port = service->bind();
    if (port < 0) fuzz::fail("the in-process server cannot bind 127.0.0.1");
    thread = std::thread([this] { service->listen(); });
  }
  // Before exit destroys the statics the connection threads use (route tables, metric
  // families), as lightcast-server's main() stops its Service before it returns.
  void stop() {
    service->stop();
    thread.join();
  }

  std::thread thread;
};

InProcessServer* in_process = nullptr;  // never destroyed: stopped at exit

// RFC 2046: 1..70 characters of bchars, not ending in a space.
bool valid_boundary(std::string_view b) {
  if (b.empty() || b.size() > 70 || b.back() == ' ') return false;
  for (char c : b) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    std::string_view("'()+_,-./:=? ").find(c) != std::string_view::npos;
    if (!ok) return false;
  }
  return true;
}

std::string boundary_of(std::string_view body) {
  if (body.substr(0, 2) == "--") {
    const size_t end = body.find("\r\n");
    if (end != std::string_view::npos && valid_boundary(body.substr(2, end - 2)))
      return std::string(body.substr(2, end - 2));
  }
  return std::string(kBoundary);
}

void post(httplib::Client& client, const char* path, std::string_view body,
          const std::string& content_type) {
  auto r = client.Post(path, body.data(), body.size(), content_type);
  if (!r) fuzz::fail(std::string(path) + ": no answer (" + httplib::to_string(r.error()) + ")");
  const int s = r->status;
  if (fuzz::verbose())
    std::fprintf(stderr, "  %s: %d %.200s\n", path, s, s == 200 ? "" : r->body.c_str());
  if (s >= 500 && s != 503 && s != 504)
    fuzz::fail(std::string(path) + ": status " + std::to_string(s) + " " + r->body);
  if (s < 200) fuzz::fail(std::string(path) + ": status " + std::to_string(s));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (!in_process) in_process = new InProcessServer();
  static httplib::Client* client = [] {
    auto* c = new httplib::Client("127.0.0.1", in_process->port);
    c->set_keep_alive(true);
    c->set_tcp_nodelay(true);
    c->set_connection_timeout(5);
    c->set_read_timeout(60);
    c->set_write_timeout(60);
    return c;
  }();
  const std::string_view body = fuzz::as_text(data, size);
  const std::string content_type = "multipart/form-data; boundary=" + boundary_of(body);
  post(*client, "/v1/validate", body, content_type);
  post(*client, size % 2 == 0 ? "/v1/render" : "/v1/vertex-colors", body, content_type);
  // Registered once the first requests have made the statics they use, so that it runs before
  // their destructors (atexit runs the last registered first).
  static const bool stopped_at_exit = std::atexit([] { in_process->stop(); }) == 0;
  (void)stopped_at_exit;
  return 0;
}
