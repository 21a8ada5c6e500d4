#include "server/service.h"

#include <httplib.h>

#include <algorithm>
#include <thread>

#include "api/api_error.h"
#include "server/admission.h"
#include "server/body_memory.h"
#include "server/compression.h"
#include "server/compute.h"
#include "server/connection_pool.h"
#include "server/cors.h"
#include "server/deadline_watch.h"
#include "server/http_headers.h"
#include "server/http_server.h"
#include "server/info.h"
#include "server/log.h"
#include "server/metrics.h"
#include "server/routes.h"

namespace lightcast::server {
namespace {

using Clock = std::chrono::steady_clock;

// When the request in the connection thread's hands arrived, for the latency of its log line.
struct RequestClock {
  const httplib::Request* request = nullptr;
  Clock::time_point start;
  bool accepts_gzip = false;
};
thread_local RequestClock t_clock;

StreamLimits stream_limits(const ServerConfig& c) {
  StreamLimits l;
  l.pause = c.read_timeout;
  l.header_timeout = c.header_timeout;
  l.body_timeout = c.body_timeout;
  l.answer_timeout = c.answer_timeout;
  l.max_header_bytes = c.max_header_bytes;
  l.max_body_bytes = c.max_body_bytes;
  return l;
}

// Connection threads: at first the compute workers, the queue, and room for cheap requests
// (health, metrics) and idle keep-alive connections, so that those answer while renders run;
// more start while all are busy (slow uploads), up to max-connections, within the HTTP
// library's socket limit (config.cpp checks the configured values).
size_t max_connection_threads(const ServerConfig& c);
size_t warm_connection_threads(const ServerConfig& c) {
  return std::clamp<size_t>(c.workers + c.queue + 16, 8, max_connection_threads(c));
}
size_t max_connection_threads(const ServerConfig& c) {
  const size_t wanted = c.max_connections != 0 ? c.max_connections : 512;
  return std::clamp<size_t>(wanted, 8, 960 - std::min<size_t>(c.max_waiting_connections, 900));
}

}  // namespace

Service::Service(ServerConfig config, Log& log)
    : config_(std::move(config)),
      log_(log),
      http_(std::make_unique<HttpServer>(stream_limits(config_))),
      body_memory_(std::make_unique<BodyMemory>(config_.max_body_memory)),
      admission_(std::make_unique<Admission>(config_.workers, config_.queue)),
      metrics_(std::make_unique<Metrics>()),
      cors_(std::make_unique<Cors>(config_.cors_origins)),
      deadlines_(std::make_unique<DeadlineWatch>()),
      arena_(std::make_unique<ComputeArena>(config_.render_threads)),
      store_(std::make_unique<api::GeometryStore>(config_.store_bytes)),
      info_(info_json(config_)) {
  const size_t threads = warm_connection_threads(config_);
  const size_t max_threads = max_connection_threads(config_);
  const size_t waiting = config_.max_waiting_connections;
  http_->new_task_queue = [this, threads, waiting, max_threads] {
    auto* pool = new ConnectionPool(threads, waiting, max_threads);
    http_->set_pool(pool);
    return pool;
  };
  http_->set_payload_max_length(config_.max_body_bytes);
  http_->set_keep_alive(1000, config_.keep_alive_timeout);
  http_->set_tcp_nodelay(true);
  // API answers are whole documents: a Range header is ignored (a list of ranges would make one
  // answer many times its size), and so is an unreadable one.
  http_->on_headers([](httplib::Request& req) {
    req.ranges.clear();
    req.headers.erase("Range");
  });
  install_hooks();
  install_routes();
}

Service::~Service() = default;

void Service::send_error(httplib::Response& res, int status, const std::string& code,
                         const std::string& message, const std::string& path) {
  res.status = status;
  res.set_content(api::error_json({status, code, message, path}), "application/json");
}

// cpp-httplib 0.11 has no set_content() taking the string by value: the body is moved in and
// the header set as set_content() sets it.
void Service::move_content(httplib::Response& res, std::string body, const std::string& type) {
  res.body = std::move(body);
  res.headers.erase("Content-Type");
  res.set_header("Content-Type", type);
}

void Service::add_vary(httplib::Response& res, const std::string& field) {
  std::string vary;
  for (size_t i = 0, n = res.get_header_value_count("Vary"); i < n; ++i) {
    const std::string value = res.get_header_value("Vary", i);
    for (size_t a = 0; a <= value.size();) {
      size_t b = value.find(',', a);
      if (b == std::string::npos) b = value.size();
      std::string token = value.substr(a, b - a);
      token.erase(0, token.find_first_not_of(" \t"));
      token.erase(token.find_last_not_of(" \t") + 1);
      if (!token.empty()) vary = vary_with(vary, token);
      a = b + 1;
    }
  }
  res.headers.erase("Vary");
  res.set_header("Vary", vary_with(vary, field));
}

bool Service::compressible(const std::string& type) {
  return type == "application/json" || type.rfind("text/", 0) == 0;
}

bool Service::gzips(size_t size, const std::string& type) {
  return compressible(type) && t_clock.accepts_gzip && size >= kCompressMinBytes &&
         size < (size_t{1} << 31);
}

void Service::send_body(httplib::Response& res, std::string body, const std::string& type) {
  // Moved in, not a content provider: cpp-httplib stops writing provider content once the server
  // is stopping, which would cut the answers a drain must deliver.
  if (!compressible(type)) return move_content(res, std::move(body), type);
  res.set_header("Vary", res.has_header("Vary") ? "Origin, Accept-Encoding" : "Accept-Encoding");
  if (gzips(body.size(), type)) {
    res.set_header("Content-Encoding", "gzip");
    return move_content(res, gzip(body), type);
  }
  move_content(res, std::move(body), type);
}

void Service::install_hooks() {
  auto& http = *http_;

  http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    // The server compresses itself (compression.h); cpp-httplib must not see what the client
    // accepts, or it would compress again with brotli. The request object is cpp-httplib's own,
    // non-const one, handed to handlers as const.
    t_clock = {&req, Clock::now(), accepts_gzip(req.get_header_value("Accept-Encoding"))};
    const_cast<httplib::Request&>(req).headers.erase("Accept-Encoding");
    res.set_header("X-Request-Id", request_id(req.get_header_value("X-Request-Id")));
    if (auto origin = cors_->allow_origin(req.get_header_value("Origin"))) {
      res.set_header("Access-Control-Allow-Origin", *origin);
      res.set_header("Access-Control-Expose-Headers", Cors::kExposeHeaders);
      // The Resource Timing API (PerformanceResourceTiming.serverTiming) gives a cross-origin
      // page the Server-Timing entries only with this.
      res.set_header("Timing-Allow-Origin", *origin);
    }
    if (!config_.cors_origins.empty() && !cors_->any()) res.set_header("Vary", "Origin");
    return httplib::Server::HandlerResponse::Unhandled;
  });

  // A body announced over the limit is refused before the client sends it.
  http.set_expect_100_continue_handler([this](const httplib::Request& req, httplib::Response& res) {
    const auto length = req.get_header_value<uint64_t>("Content-Length");
    if (length > config_.max_body_bytes) {
      send_error(res, 413, "too_large",
                 "the body of " + std::to_string(length) + " bytes is over the limit of " +
                     std::to_string(config_.max_body_bytes));
      res.set_header("Connection", "close");
      return 413;
    }
    return 100;
  });

  // Answers of cpp-httplib itself (404, 413 on a body over the limit, 400 on a broken request)
  // become JSON errors too; a known path with the wrong method is a 405.
  http.set_error_handler(httplib::Server::HandlerWithResponse(
      [this](const httplib::Request& req, httplib::Response& res) {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        // A body-less POST/PUT/PATCH to a GET route fails in cpp-httplib's body reader with a 400
        // before routing; the method is what is wrong.
        if (res.status == 404 ||
            (res.status == 400 && method_not_allowed(req.method, req.path, config_.playground))) {
          send_no_route(req, res, NotFoundNames::path);
        } else if (res.status == 413) {
          send_error(
              res, 413, "too_large",
              "the body is over the limit of " + std::to_string(config_.max_body_bytes) + " bytes");
        } else if (res.status == 400) {
          send_error(res, 400, "bad_request", "the HTTP request is malformed");
        } else {
          send_error(res, res.status, "http_error", "HTTP status " + std::to_string(res.status));
        }
        return httplib::Server::HandlerResponse::Handled;
      }));

  // An exception escaping a handler is a bug; the client gets a JSON 500 without the
  // exception's text (internal detail), the log gets the text.
  http.set_exception_handler(
      [this](const httplib::Request&, httplib::Response& res, std::exception_ptr error) {
        std::string what = "unknown exception";
        try {
          std::rethrow_exception(error);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        log_.write(LogLevel::error, "internal_error",
                   {{"request_id", log_string(res.get_header_value("X-Request-Id"))},
                    {"message", log_string(what)}});
        res.headers.erase("EXCEPTION_WHAT");
        send_error(res, 500, "internal_error",
                   "the server failed on this request (a bug: its log names the request id)");
      });

  http.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
    // cpp-httplib keeps the connection open whatever the answer's Connection header says; an
    // answer that did not read the whole body says close, and means it.
    if (GuardedStream* stream = current_stream();
        stream && res.get_header_value("Connection") == "close")
      stream->close_after_answer();
    const auto now = Clock::now();
    const auto start = t_clock.request == &req ? t_clock.start : now;
    t_clock.request = nullptr;  // the next request may sit at the same address
    const double seconds = std::chrono::duration<double>(now - start).count();
    const size_t bytes_in = req.body.empty()
                                ? size_t(req.get_header_value<uint64_t>("Content-Length"))
                                : req.body.size();
    size_t bytes_out = res.body.size();
    if (res.has_header("Content-Length") && res.body.empty())
      bytes_out = size_t(res.get_header_value<uint64_t>("Content-Length"));
    const std::string route = route_label(req.path, config_.playground);
    metrics_->request(route, req.method, res.status, seconds, bytes_in, bytes_out);
    if (!log_.enabled(LogLevel::info)) return;
    log_.write(res.status >= 500 ? LogLevel::warn : LogLevel::info, "request",
               {{"request_id", log_string(res.get_header_value("X-Request-Id"))},
                {"method", log_string(req.method)},
                {"path", log_string(req.path)},
                {"route", log_string(route)},
                {"status", log_number(static_cast<long long>(res.status))},
                {"bytes_in", log_number(static_cast<long long>(bytes_in))},
                {"bytes", log_number(static_cast<long long>(bytes_out))},
                {"ms", log_number(seconds * 1000.0)},
                {"remote", log_string(req.remote_addr)}});
  });
}

int Service::bind() {
  if (config_.port == 0) return http_->bind_to_any_port(config_.host);
  return http_->bind_to_port(config_.host, config_.port) ? config_.port : -1;
}

bool Service::listen() {
  if (stopping_) return true;  // stopped before it started
  return http_->listen_after_bind();
}

void Service::stop() {
  if (stopping_.exchange(true)) return;
  const auto drain_end = Clock::now() + config_.drain_timeout;
  admission_->start_draining();
  log_.write(
      LogLevel::info, "draining",
      {{"in_flight", log_number(static_cast<long long>(admission_->running()))},
       {"queued", log_number(static_cast<long long>(admission_->waiting()))},
       {"drain_timeout_ms", log_number(static_cast<long long>(config_.drain_timeout.count()))}});
  // cpp-httplib's stop() does nothing until listen() runs: a signal right after start must wait
  // for it (or for listen() to see stopping_ and return at once).
  for (int i = 0; i < 5000 && !http_->is_running(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  http_->close_idle();  // kept-alive connections waiting for a request close now
  http_->stop();        // closes the listening socket; listen() returns once connections are done
  if (!admission_->wait_idle(std::chrono::duration_cast<std::chrono::milliseconds>(
          std::max(drain_end - Clock::now(), Clock::duration::zero())))) {
    log_.write(LogLevel::warn, "drain_timeout",
               {{"cancelled", log_number(static_cast<long long>(admission_->running()))}});
    deadlines_->cancel_all();
  }
  // Uploads still arriving and answers still being written (the 504s of what was just
  // cancelled among them) get what is left of the drain time, at least a second; then every
  // read and write fails, and the connection threads end.
  if (!http_->wait_connections(std::max(drain_end, Clock::now() + std::chrono::seconds(1))))
    http_->abort_io();
}

}  // namespace lightcast::server
