#include "server/routes.h"

#include <httplib.h>

#include <chrono>
#include <functional>
#include <map>

#include "api/openapi.h"
#include "server/admission.h"
#include "server/compute.h"
#include "server/cors.h"
#include "server/deadline_watch.h"
#include "server/http_headers.h"
#include "server/http_server.h"
#include "server/metrics.h"
#include "server/playground.h"
#include "server/service.h"

namespace lightcast::server {
namespace {

// How long a cancelled computation may take to notice before readiness calls it stuck.
constexpr std::chrono::milliseconds kStuckGrace{5000};

// Every path install_routes() registers, with the methods it takes there.
const std::map<std::string, std::string, std::less<>>& known_routes() {
  static const std::map<std::string, std::string, std::less<>> routes = {
      {"/v1/render", "POST, OPTIONS"},     {"/v1/vertex-colors", "POST, OPTIONS"},
      {"/v1/validate", "POST, OPTIONS"},   {"/v1/health", "GET, HEAD, OPTIONS"},
      {"/v1/ready", "GET, HEAD, OPTIONS"}, {"/v1/info", "GET, HEAD, OPTIONS"},
      {"/metrics", "GET, HEAD, OPTIONS"},  {"/openapi.json", "GET, HEAD, OPTIONS"},
      {"/v1/meshes", "POST, OPTIONS"},     {"/v1/meshes/{id}", "GET, HEAD, DELETE, OPTIONS"},
  };
  return routes;
}

// The playground's: the page, and its files (any path under the prefix: a file that is not
// there is a 404, a POST to one a 405).
const std::map<std::string, std::string, std::less<>>& playground_routes() {
  static const std::map<std::string, std::string, std::less<>> routes = {
      {"/", "GET, HEAD, OPTIONS"},
      {"/playground/{file}", "GET, HEAD, OPTIONS"},
  };
  return routes;
}

constexpr std::string_view kPlaygroundPrefix = "/playground";

constexpr std::string_view kStoredPrefix = "/v1/meshes/";

// The parametrised routes' table entries: /v1/meshes/<anything without a slash> is
// "/v1/meshes/{id}", and /playground and anything under it "/playground/{file}".
std::string_view route_of(std::string_view path) {
  if (path.size() > kStoredPrefix.size() && path.substr(0, kStoredPrefix.size()) == kStoredPrefix &&
      path.find('/', kStoredPrefix.size()) == std::string_view::npos)
    return "/v1/meshes/{id}";
  if (path.substr(0, kPlaygroundPrefix.size()) == kPlaygroundPrefix &&
      (path.size() == kPlaygroundPrefix.size() || path[kPlaygroundPrefix.size()] == '/'))
    return "/playground/{file}";
  return path;
}

}  // namespace

const std::string* allowed_methods(std::string_view path, bool playground) {
  const std::string_view route = route_of(path);
  if (auto found = known_routes().find(route); found != known_routes().end()) return &found->second;
  if (!playground) return nullptr;
  auto found = playground_routes().find(route);
  return found == playground_routes().end() ? nullptr : &found->second;
}

std::string route_label(const std::string& path, bool playground) {
  return allowed_methods(path, playground) ? std::string(route_of(path)) : "unmatched";
}

bool method_not_allowed(std::string_view method, std::string_view path, bool playground) {
  const std::string* allow = allowed_methods(path, playground);
  return allow && allow->find(method) == std::string::npos;
}

NoRoute no_route(std::string_view method, std::string_view path, NotFoundNames names,
                 bool playground) {
  const std::string m(method), p(path);
  if (method_not_allowed(method, path, playground)) {
    const std::string& allow = *allowed_methods(path, playground);
    return {405, allow, "method_not_allowed",
            m + " is not allowed on " + p + "; allowed: " + allow};
  }
  const std::string what = names == NotFoundNames::method_and_path ? m + " " + p : p;
  return {404, "", "not_found", "no route " + what + " (see GET /openapi.json)"};
}

void Service::install_routes() {
  auto& http = *http_;
  using httplib::Request, httplib::Response, httplib::ContentReader;
  auto compute_route = [this](ComputeKind kind) {
    return [this, kind](const Request& req, Response& res, const ContentReader& reader) {
      compute(kind, req, res, reader);
    };
  };

  http.Get("/v1/health", [](const Request&, Response& res) {
    res.set_content(R"({"status":"ok"})", "application/json");
  });
  http.Get("/v1/ready", [this](const Request&, Response& res) { answer_ready(res); });
  http.Get("/v1/info",
           [this](const Request&, Response& res) { send_body(res, info_, "application/json"); });
  http.Get("/metrics", [this](const Request&, Response& res) {
    send_body(res,
              metrics_->text(admission_->running(), admission_->waiting(), admission_->workers(),
                             admission_->queue_capacity(), !stopping_ && admission_->ready(),
                             &store_->cache()),
              "text/plain; version=0.0.4; charset=utf-8");
  });
  http.Get("/openapi.json", [this](const Request&, Response& res) {
    send_body(res, std::string(api::openapi_json()), "application/json");
  });
  http.Options(".*", [this](const Request& req, Response& res) { answer_options(req, res); });
  if (config_.playground) {
    http.Get("/", [this](const Request& req, Response& res) { answer_playground(req, res); });
    http.Get("/playground(/.*)?",
             [this](const Request& req, Response& res) { answer_playground(req, res); });
  }
  http.Post("/v1/render", compute_route(ComputeKind::render));
  http.Post("/v1/vertex-colors", compute_route(ComputeKind::vertex_colors));
  http.Post("/v1/validate", compute_route(ComputeKind::validate));
  http.Post("/v1/meshes", compute_route(ComputeKind::upload));
  http.Get("/v1/meshes/([^/]+)",
           [this](const Request& req, Response& res) { answer_stored(req, res); });
  http.Delete("/v1/meshes/([^/]+)",
              [this](const Request& req, Response& res) { answer_stored(req, res); });

  // Everything else: 405 on a known path, 404 elsewhere, for every method cpp-httplib routes
  // (without these, some methods end in a bare 400). What cpp-httplib routes nowhere gets the
  // same from the error handler (install_hooks).
  const httplib::Server::Handler unrouted = [this](const Request& req, Response& res) {
    send_no_route(req, res, NotFoundNames::method_and_path);
  };
  http.Get(".*", unrouted);
  http.Post(".*", unrouted);
  http.Put(".*", unrouted);
  http.Patch(".*", unrouted);
  http.Delete(".*", unrouted);
}

void Service::send_no_route(const httplib::Request& req, httplib::Response& res,
                            NotFoundNames names) {
  const NoRoute answer = no_route(req.method, req.path, names, config_.playground);
  if (!answer.allow.empty()) res.set_header("Allow", answer.allow);
  send_error(res, answer.status, answer.code, answer.message);
}

void Service::answer_ready(httplib::Response& res) {
  if (stopping_) {
    res.status = 503;
    res.set_header("Retry-After", "5");
    res.set_content(R"({"status":"draining"})", "application/json");
  } else if (deadlines_->stuck(kStuckGrace) > 0) {
    // A computation cancelled seconds ago still holds its worker: a stage that does not poll
    // for cancellation. Said here so that an orchestrator stops sending work to this replica.
    res.status = 503;
    res.set_header("Retry-After", "5");
    res.set_content(R"({"status":"stuck"})", "application/json");
  } else if (!admission_->ready()) {
    res.status = 503;
    res.set_header("Retry-After", "1");
    res.set_content(R"({"status":"overloaded"})", "application/json");
  } else {
    res.set_content(R"({"status":"ready"})", "application/json");
  }
}

void Service::answer_stored(const httplib::Request& req, httplib::Response& res) {
  const std::string id = req.matches.size() > 1 ? std::string(req.matches[1]) : std::string();
  if (!api::is_geometry_id(id)) {
    return send_error(res, 404, "not_found",
                      "no stored geometry " + id +
                          " (ids are 64 lower-case hex digits, as POST /v1/meshes answers)");
  }
  if (req.method == "DELETE") {
    if (!store_->erase(id))
      return send_error(res, 404, "not_found", "no stored geometry has the id " + id);
    res.status = 204;
    return;
  }
  const auto stored = store_->peek(id);
  if (!stored) return send_error(res, 404, "not_found", "no stored geometry has the id " + id);
  send_body(res, api::stored_geometry_json(*stored), "application/json");
}

void Service::answer_playground(const httplib::Request& req, httplib::Response& res) {
  if (const std::string location = playground_redirect(req.path); !location.empty()) {
    res.status = 308;
    res.set_header("Location", location);
    return;
  }
  const auto asset = playground_asset(req.path);
  if (!asset) return send_error(res, 404, "not_found", "the playground has no file " + req.path);
  // Revalidated on every load (no-cache), so that a new server version's page is seen at once;
  // unchanged files cost a 304. A strong ETag names one representation, content coding included
  // (RFC 9110 8.8.1): gzipped (send_body decides by gzips()), the weak tag, on its 304 too;
  // If-None-Match compares weakly, so either form revalidates.
  const bool gzipped = gzips(asset->bytes.size(), asset->content_type);
  res.set_header("ETag", gzipped ? "W/" + asset->etag : asset->etag);
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Referrer-Policy", "same-origin");
  if (asset->content_type.rfind("text/html", 0) == 0) {
    res.set_header("Content-Security-Policy", kPlaygroundCsp);
    res.set_header("X-Frame-Options", "SAMEORIGIN");
  }
  if (etag_matches(req.get_header_value("If-None-Match"), asset->etag)) {
    res.status = 304;
    if (compressible(asset->content_type)) add_vary(res, "Accept-Encoding");
    return;
  }
  send_body(res, std::string(asset->bytes), asset->content_type);
}

void Service::answer_options(const httplib::Request& req, httplib::Response& res) {
  const std::string* allow = allowed_methods(req.path, config_.playground);
  if (!allow) {
    res.status = 404;  // the error handler makes it a JSON 404
    return;
  }
  res.status = 204;
  res.set_header("Allow", *allow);
  if (req.has_header("Access-Control-Request-Method") &&
      res.has_header("Access-Control-Allow-Origin")) {
    res.set_header("Access-Control-Allow-Methods", Cors::kAllowMethods);
    res.set_header("Access-Control-Allow-Headers", Cors::kAllowHeaders);
    res.set_header("Access-Control-Max-Age", Cors::kMaxAge);
  }
}

}  // namespace lightcast::server
