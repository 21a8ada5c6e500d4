#include "server/service.h"

#include <httplib.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <map>
#include <thread>
#include <variant>

#include "api/api_error.h"
#include "api/requests.h"
#include "api/scene_hash.h"
#include "core/cancellation.h"
#include "lightcast/version.h"
#include "server/admission.h"
#include "server/body_buffer.h"
#include "server/body_memory.h"
#include "server/compression.h"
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

// res.set_content() without its copy: cpp-httplib 0.11 has no overload taking the string by
// value, so the body is moved in and the header set as set_content() sets it.
void move_content(httplib::Response& res, std::string body, const std::string& type) {
  res.body = std::move(body);
  res.headers.erase("Content-Type");
  res.set_header("Content-Type", type);
}

}  // namespace

// Every request computes in one fixed arena, so that concurrent requests share the cores
// instead of oversubscribing them; each runs under a TBB context its deadline can cancel.
struct Service::Arena {
  tbb::task_arena arena;
  explicit Arena(unsigned threads) : arena(static_cast<int>(threads)) {}

  // Runs `f` in the arena; false when the deadline cancelled it (its result is then garbage).
  // Exceptions other than cancellation come out of here, after the watch has let go.
  template <class F>
  bool run(DeadlineWatch& watch, Clock::time_point deadline, F&& f) {
    bool cancelled = false;
    arena.execute([&] {
      tbb::task_group_context context;
      DeadlineWatch::Registration registration(watch, &context, deadline);
      tbb::task_group group(context);
      try {
        // The status, not the context: wait() resets a cancelled context before it returns.
        cancelled = group.run_and_wait([&] { f(); }) == tbb::task_group_status::canceled;
      } catch (const Cancelled&) {
        cancelled = true;
      }
    });
    return !cancelled;
  }
};

namespace {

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
      arena_(std::make_unique<Arena>(config_.render_threads)),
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

void Service::send_body(httplib::Response& res, std::string body, const std::string& type) {
  // Moved in, not a content provider: cpp-httplib stops writing provider content once the server
  // is stopping, which would cut the answers a drain must deliver.
  const bool text = type == "application/json" || type.rfind("text/", 0) == 0;
  if (!text) return move_content(res, std::move(body), type);
  res.set_header("Vary", res.has_header("Vary") ? "Origin, Accept-Encoding" : "Accept-Encoding");
  if (t_clock.accepts_gzip && body.size() >= kCompressMinBytes && body.size() < (size_t{1} << 31)) {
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
        if (res.status == 404 || (res.status == 400 && method_not_allowed(req.method, req.path))) {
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
    const std::string route = route_label(req.path);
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

void Service::compute(Kind kind, const httplib::Request& req, httplib::Response& res,
                      const httplib::ContentReader& reader) {
  const auto deadline = Clock::now() + config_.deadline;
  auto refuse_draining = [&] {
    metrics_->rejected("draining");
    res.set_header("Retry-After", "5");
    res.set_header("Connection", "close");
    send_error(res, 503, "overloaded", "the server is shutting down; try another replica");
  };
  if (stopping_) return refuse_draining();
  const bool multipart = req.is_multipart_form_data();
  if (!multipart && !is_json(req.get_header_value("Content-Type"))) {
    res.set_header("Connection", "close");  // the body is not read: the connection cannot go on
    return send_error(res, 415, "unsupported_media_type",
                      "Content-Type \"" + req.get_header_value("Content-Type") +
                          "\" is not accepted; send application/json (curl: -H 'Content-Type: "
                          "application/json') or multipart/form-data");
  }
  const size_t limit = config_.max_body_bytes;
  auto too_large = [&] {
    res.set_header("Connection", "close");
    send_error(res, 413, "too_large",
               "the body is over the limit of " + std::to_string(limit) + " bytes");
  };
  // Past the limit a plain body's rest is read and dropped, up to a bound, so that a client
  // still sending gets to read the 413 instead of a reset connection; a body announced beyond
  // the bound is refused without reading it, and beyond it the connection is cut. A compressed
  // body stops at the limit: inflating more is only work.
  const size_t discard_bound = limit + std::min<size_t>(limit, size_t{64} << 20);
  const size_t announced = size_t(req.get_header_value<uint64_t>("Content-Length"));
  if (announced > discard_bound) return too_large();

  // The body is read before the request waits for a worker, so that a slow upload holds a
  // connection thread but no worker; what bodies hold together is bounded (BodyMemory).
  // Counted here too, because chunked or compressed bodies have no usable length: what is
  // counted is what the HTTP library hands over, decompressed.
  const bool compressed = is_compressed(req.get_header_value("Content-Encoding"));
  BodyMemory::Hold hold(*body_memory_);
  enum class Stop { none, too_large, no_memory, too_many_parts, duplicate_part, long_part_header };
  Stop stop = Stop::none;
  BodyBuffer body;
  std::map<std::string, BodyBuffer, std::less<>> received_parts;
  size_t received = 0;
  bool over_limit = false;
  auto count = [&](size_t n) {
    received += n;
    if (received > limit) {
      over_limit = true;
      if (compressed) {
        stop = Stop::too_large;
        return false;
      }
    }
    return received <= discard_bound;
  };
  // Appends to a buffer whose growth is taken from the bodies' memory first.
  auto append = [&](BodyBuffer& to, const char* data, size_t n) {
    const size_t need = to.size() + n + api::kBodyPadding;
    if (to.capacity() < need) {
      const size_t grown = std::max(need, std::min(to.capacity() * 2, limit + api::kBodyPadding));
      const size_t old_capacity = to.capacity();
      if (!hold.take(grown - old_capacity) || !to.reserve(grown)) {
        stop = Stop::no_memory;
        return false;
      }
      // Pages are rounded up: what the mapping has beyond `grown` is held too.
      if (!hold.take(to.capacity() - grown)) {
        stop = Stop::no_memory;
        return false;
      }
    }
    to.append(data, n);
    return true;
  };
  bool read_ok;
  if (!multipart) {
    // A body that gives its length is sized for it at once (never beyond the limit).
    const size_t first = std::min(announced, limit);
    if (first > 0 &&
        !(hold.take(first + api::kBodyPadding) && body.reserve(first + api::kBodyPadding) &&
          hold.take(body.capacity() - (first + api::kBodyPadding)))) {
      stop = Stop::no_memory;
      read_ok = false;
    } else {
      read_ok = reader([&](const char* data, size_t n) {
        if (!count(n)) return false;
        if (over_limit) return true;
        return append(body, data, n);
      });
    }
  } else {
    BodyBuffer* current = nullptr;
    // Part headers cost their names and types; bounded so that thousands of parts with long
    // names cannot add up to what a body may not.
    constexpr size_t kMaxPartHeaderBytes = 8 * 1024;
    read_ok = reader(
        [&](const httplib::MultipartFormData& part) {
          if (received_parts.size() >= config_.max_parts) {
            stop = Stop::too_many_parts;
            return false;
          }
          const size_t header_bytes =
              part.name.size() + part.filename.size() + part.content_type.size();
          if (header_bytes > kMaxPartHeaderBytes) {
            stop = Stop::long_part_header;
            return false;
          }
          if (!count(header_bytes) || !hold.take(header_bytes + 64)) {
            if (stop == Stop::none) stop = Stop::no_memory;
            return false;
          }
          auto [it, inserted] = received_parts.emplace(part.name, BodyBuffer());
          if (!inserted) {
            stop = Stop::duplicate_part;
            return false;
          }
          current = &it->second;
          return true;
        },
        [&](const char* data, size_t n) {
          if (!count(n)) return false;
          if (over_limit) return true;
          return append(*current, data, n);
        });
  }
  switch (stop) {
    case Stop::none:
      break;
    case Stop::too_large:
      return too_large();
    case Stop::no_memory:
      metrics_->rejected("body_memory");
      res.set_header("Retry-After", "1");
      res.set_header("Connection", "close");
      return send_error(res, 503, "overloaded",
                        "the server holds as many request bodies as it may (" +
                            std::to_string(body_memory_->capacity()) +
                            " bytes together); retry after a second");
    case Stop::too_many_parts:
      res.set_header("Connection", "close");
      return send_error(
          res, 413, "too_large",
          "a multipart body may have at most " + std::to_string(config_.max_parts) + " parts");
    case Stop::duplicate_part:
      res.set_header("Connection", "close");
      return send_error(res, 400, "malformed_multipart", "a multipart part name appears twice");
    case Stop::long_part_header:
      res.set_header("Connection", "close");
      return send_error(res, 400, "malformed_multipart",
                        "a multipart part's name, file name and type are over 8192 bytes");
  }
  if (over_limit || res.status == 413) return too_large();
  if (!read_ok) {
    res.set_header("Connection", "close");
    if (const GuardedStream* stream = current_stream(); stream && stream->body_timed_out()) {
      return send_error(
          res, 408, "request_timeout",
          "the body did not arrive within " + std::to_string(config_.body_timeout.count()) +
              " ms (or paused longer than " + std::to_string(config_.read_timeout.count()) + " s)");
    }
    return send_error(
        res, 400, multipart ? "malformed_multipart" : "bad_request",
        multipart ? "the multipart/form-data body is malformed" : "the body could not be read");
  }
  api::FileParts parts;
  if (multipart) {
    auto scene_part = received_parts.find("scene");
    if (scene_part == received_parts.end())
      return send_error(res, 400, "malformed_multipart",
                        "a multipart request needs a part named \"scene\" holding the scene JSON");
    body = std::move(scene_part->second);
    received_parts.erase(scene_part);
    if (body.capacity() < body.size() + api::kBodyPadding) {
      const size_t old_capacity = body.capacity();
      if (!hold.take(body.size() + api::kBodyPadding - old_capacity) ||
          !body.reserve(body.size() + api::kBodyPadding))
        return too_large();
    }
    // Moved, not copied: every object naming a part shares its one buffer.
    for (auto& [name, bytes] : received_parts) {
      auto owner = std::make_shared<const BodyBuffer>(std::move(bytes));
      const std::string_view view = owner->view();
      parts.emplace(name, SharedBytes(std::move(owner), view));
    }
    received_parts.clear();
  }

  // Only now, with the whole body here, does the request take (or wait for) a worker.
  if (stopping_) return refuse_draining();
  Admission::Ticket ticket;
  switch (admission_->enter(deadline, ticket)) {
    case Admission::Outcome::admitted:
      break;
    case Admission::Outcome::draining:
      return refuse_draining();
    case Admission::Outcome::overloaded:
    case Admission::Outcome::timed_out:
      metrics_->rejected("overloaded");
      res.set_header("Retry-After", "1");
      res.set_header("Connection", "close");
      return send_error(res, 503, "overloaded",
                        "every worker is busy and the queue is full; retry after a second");
  }
  try {
    run_compute(kind, req, res, body.view(), parts, deadline);
  } catch (const std::bad_alloc&) {
    // The cost estimate let through what memory could not hold right now: the server's state,
    // not the request, so it may succeed later or elsewhere.
    metrics_->rejected("out_of_memory");
    res.set_header("Retry-After", "1");
    send_error(res, 503, "overloaded",
               "the server ran out of memory for this request; retry later or on another replica");
  } catch (const std::exception& e) {
    log_.write(LogLevel::error, "internal_error",
               {{"request_id", log_string(res.get_header_value("X-Request-Id"))},
                {"message", log_string(e.what())}});
    send_error(res, 500, "internal_error",
               "the server failed on this request (a bug: its log names the request id)");
  }
}

void Service::run_compute(Kind kind, const httplib::Request& req, httplib::Response& res,
                          std::string_view body, api::FileParts& parts,
                          Clock::time_point deadline) {
  api::Answer answer;
  bool not_modified = false;
  std::string etag;
  const std::string if_none_match = req.get_header_value("If-None-Match");
  const bool finished = arena_->run(*deadlines_, deadline, [&] {
    const api::Work work = kind == Kind::render          ? api::Work::render
                           : kind == Kind::vertex_colors ? api::Work::vertex_colors
                                                         : api::Work::validate;
    const api::RequestBody request{body, true, &parts, work};
    if (kind == Kind::validate) {
      answer = api::validate_request(request, config_.limits);
      return;
    }
    auto parsed = api::parse_request(request, config_.limits);
    if (auto* error = std::get_if<api::ApiError>(&parsed)) {
      answer = api::error_answer(std::move(*error));
      return;
    }
    Scene& scene = std::get<Scene>(parsed);
    switch (kind) {
      case Kind::render:
        etag =
            "\"" + api::scene_hash(scene, std::string("lightcast ") + kVersion + " render") + "\"";
        if (etag_matches(if_none_match, etag)) {
          not_modified = true;
          return;
        }
        answer = api::render_scene(scene);
        break;
      case Kind::vertex_colors:
        answer = api::vertex_colors_scene(scene);
        break;
      case Kind::validate:
        break;  // answered above
    }
  });

  if (!finished) {
    metrics_->rejected("deadline");
    return send_error(res, 504, "deadline_exceeded",
                      "the request took longer than the server's deadline of " +
                          std::to_string(config_.deadline.count()) + " ms and was abandoned");
  }
  if (!etag.empty()) res.set_header("ETag", etag);
  if (not_modified) {
    res.status = 304;
    return;
  }
  if (!answer.ok()) {
    if (answer.status >= 500 && answer.status != 503 && answer.status != 504) {
      log_.write(LogLevel::error, "internal_error",
                 {{"request_id", log_string(res.get_header_value("X-Request-Id"))},
                  {"message", log_string(answer.internal_detail)}});
    }
    res.status = answer.status;
    move_content(res, std::move(answer.body), "application/json");
    return;
  }
  metrics_->shaded(answer.pixels, answer.samples, answer.vertices, answer.triangles);
  res.status = 200;
  send_body(res, std::move(answer.body), answer.content_type);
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
