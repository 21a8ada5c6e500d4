// The HTTP service: routes of API.md on cpp-httplib, with admission control, deadlines, CORS,
// ETags, metrics and one JSON log line per request. main.cpp owns the process around it
// (configuration, signals); tests start it in-process or as the real binary.
// service.cpp: the service's parts and what runs around every request; routes.cpp: the routes;
// compute.cpp: the compute routes' pipeline.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <string_view>

#include "api/file_parts.h"
#include "api/geometry_store.h"
#include "server/config.h"

namespace httplib {
struct Request;
struct Response;
class ContentReader;
}  // namespace httplib

namespace lightcast {
struct StageTimes;  // core/stage_times.h
}  // namespace lightcast

namespace lightcast::server {

class Admission;
class BodyMemory;
class ComputeArena;
class Cors;
class HttpServer;
class DeadlineWatch;
class Log;
class Metrics;
enum class BodyProblem;    // request_body.h
enum class ComputeKind;    // compute.h
enum class NotFoundNames;  // routes.h

class Service {
 public:
  // `config.workers` / `render_threads` must be resolved (non-zero).
  Service(ServerConfig config, Log& log);
  ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  // Binds host:port; returns the port (useful with port 0), or -1 when binding failed.
  int bind();
  // Serves until stop(); returns when every connection has finished.
  bool listen();
  // Graceful stop: /v1/ready answers 503, new compute requests are refused, the listening socket
  // closes, in-flight requests get `drain_timeout` to finish, then they are cancelled.
  // Safe to call from any thread, once.
  void stop();

 private:
  // What runs around every request: request ids, CORS, JSON errors for cpp-httplib's own
  // answers, metrics and the log line.
  void install_hooks();

  // routes.cpp: the routes, and the answers of those that are not a pipeline.
  void install_routes();
  void answer_ready(httplib::Response& res);
  void answer_options(const httplib::Request& req, httplib::Response& res);
  void answer_playground(const httplib::Request& req, httplib::Response& res);
  // GET and DELETE /v1/meshes/<id>.
  void answer_stored(const httplib::Request& req, httplib::Response& res);
  // The one 404/405 answer (routes.h: no_route).
  void send_no_route(const httplib::Request& req, httplib::Response& res, NotFoundNames names);

  // compute.cpp: the compute routes' pipeline; compute() times it into Server-Timing.
  void compute(ComputeKind kind, const httplib::Request& req, httplib::Response& res,
               const httplib::ContentReader& reader);
  void run_pipeline(ComputeKind kind, const httplib::Request& req, httplib::Response& res,
                    const httplib::ContentReader& reader,
                    std::chrono::steady_clock::time_point start, StageTimes& times);
  void refuse_draining(httplib::Response& res);
  void refuse_body(httplib::Response& res, BodyProblem problem);
  // The scene's computation in the arena; what it made goes into `res`.
  void run_compute(ComputeKind kind, const httplib::Request& req, httplib::Response& res,
                   std::string_view body, const api::FileParts& parts,
                   std::chrono::steady_clock::time_point deadline, StageTimes& times);

  // A 200 answer: moves `body` in, gzip-compressed when the client accepts it and it is text.
  void send_body(httplib::Response& res, std::string body, const std::string& type);
  // Whether send_body() may gzip a body of `type` (JSON and text), and whether it does one of
  // `size` bytes for the request being answered.
  static bool compressible(const std::string& type);
  static bool gzips(size_t size, const std::string& type);
  void send_error(httplib::Response& res, int status, const std::string& code,
                  const std::string& message, const std::string& path = "");
  // res.set_content() without its copy.
  static void move_content(httplib::Response& res, std::string body, const std::string& type);
  // The answer's Vary fields (several, as set along the way) as one, with `field` added.
  static void add_vary(httplib::Response& res, const std::string& field);

  ServerConfig config_;
  Log& log_;
  std::unique_ptr<HttpServer> http_;
  std::unique_ptr<BodyMemory> body_memory_;
  std::unique_ptr<Admission> admission_;
  std::unique_ptr<Metrics> metrics_;
  std::unique_ptr<Cors> cors_;
  std::unique_ptr<DeadlineWatch> deadlines_;
  std::unique_ptr<ComputeArena> arena_;
  std::unique_ptr<api::GeometryStore> store_;
  std::string info_;
  std::atomic<bool> stopping_{false};
};

}  // namespace lightcast::server
