// The routes of API.md: which paths there are and the methods each takes, and what a request
// no route takes is answered. Service::install_routes (routes.cpp) registers the handlers.
#pragma once

#include <string>
#include <string_view>

namespace lightcast::server {

// `playground`: whether the server serves the playground page (--playground), whose paths are
// routes only then: GET / and /playground/<file>.

// The methods `path` takes, as its Allow header says them ("POST, OPTIONS"); null when `path`
// is no route.
const std::string* allowed_methods(std::string_view path, bool playground);

// The metrics' route label: the route, or "unmatched", so that random paths cannot blow up the
// label set.
std::string route_label(const std::string& path, bool playground);

// Whether `path` is a route that does not take `method`.
bool method_not_allowed(std::string_view method, std::string_view path, bool playground);

// What the message of a 404 names. cpp-httplib's own 404s (a method it routes nowhere, OPTIONS
// on an unknown path) have always named the path only, the catch-all routes' the method too.
enum class NotFoundNames { path, method_and_path };

// The answer to a request no route takes: 405 method_not_allowed with an Allow header on a
// route that does not take the method, else 404 not_found.
struct NoRoute {
  int status;
  std::string allow;  // the route's methods for a 405's Allow header; empty for a 404
  std::string code;
  std::string message;
};
NoRoute no_route(std::string_view method, std::string_view path, NotFoundNames names,
                 bool playground);

}  // namespace lightcast::server
