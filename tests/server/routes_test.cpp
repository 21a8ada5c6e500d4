// The route table, and the one answer to a request no route takes: 405 with Allow, or 404.
#include "server/routes.h"

#include <gtest/gtest.h>

namespace lightcast::server {
namespace {

TEST(Routes, EveryRouteAndItsMethods) {
  for (const char* path : {"/v1/render", "/v1/vertex-colors", "/v1/validate"}) {
    ASSERT_NE(allowed_methods(path, false), nullptr) << path;
    EXPECT_EQ(*allowed_methods(path, false), "POST, OPTIONS") << path;
  }
  for (const char* path : {"/v1/health", "/v1/ready", "/v1/info", "/metrics", "/openapi.json"}) {
    ASSERT_NE(allowed_methods(path, false), nullptr) << path;
    EXPECT_EQ(*allowed_methods(path, false), "GET, HEAD, OPTIONS") << path;
  }
  EXPECT_EQ(allowed_methods("/v2/render", false), nullptr);
  EXPECT_EQ(allowed_methods("/v1/render/", false), nullptr);  // exact paths only
  EXPECT_EQ(allowed_methods("", false), nullptr);
}

TEST(Routes, MetricsLabelIsTheRouteOrUnmatched) {
  EXPECT_EQ(route_label("/v1/render", false), "/v1/render");
  EXPECT_EQ(route_label("/metrics", false), "/metrics");
  EXPECT_EQ(route_label("/wp-admin.php", false), "unmatched");
  EXPECT_EQ(route_label("/V1/RENDER", false), "unmatched");
}

TEST(Routes, MethodNotAllowedOnlyOnAKnownPath) {
  EXPECT_TRUE(method_not_allowed("GET", "/v1/render", false));
  EXPECT_TRUE(method_not_allowed("DELETE", "/v1/health", false));
  EXPECT_TRUE(method_not_allowed("POST", "/v1/info", false));
  EXPECT_FALSE(method_not_allowed("POST", "/v1/render", false));
  EXPECT_FALSE(method_not_allowed("HEAD", "/metrics", false));
  EXPECT_FALSE(method_not_allowed("OPTIONS", "/v1/validate", false));
  EXPECT_FALSE(method_not_allowed("GET", "/nowhere", false));
}

TEST(Routes, WrongMethodOnAKnownPathIs405WithAllow) {
  NoRoute r = no_route("GET", "/v1/render", NotFoundNames::method_and_path, false);
  EXPECT_EQ(r.status, 405);
  EXPECT_EQ(r.allow, "POST, OPTIONS");
  EXPECT_EQ(r.code, "method_not_allowed");
  EXPECT_EQ(r.message, "GET is not allowed on /v1/render; allowed: POST, OPTIONS");
  // The same whichever way a 404 would have named it.
  r = no_route("TRACE", "/v1/health", NotFoundNames::path, false);
  EXPECT_EQ(r.status, 405);
  EXPECT_EQ(r.allow, "GET, HEAD, OPTIONS");
  EXPECT_EQ(r.message, "TRACE is not allowed on /v1/health; allowed: GET, HEAD, OPTIONS");
}

TEST(Routes, UnknownPathIs404WithoutAllow) {
  NoRoute r = no_route("GET", "/v2/render", NotFoundNames::method_and_path, false);
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(r.allow, "");
  EXPECT_EQ(r.code, "not_found");
  EXPECT_EQ(r.message, "no route GET /v2/render (see GET /openapi.json)");
  r = no_route("OPTIONS", "/v2/render", NotFoundNames::path, false);
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(r.allow, "");
  EXPECT_EQ(r.message, "no route /v2/render (see GET /openapi.json)");
}

TEST(Routes, PlaygroundPathsAreRoutesOnlyWithThePlayground) {
  for (const char* path : {"/", "/playground", "/playground/", "/playground/index.html",
                           "/playground/js/main.js", "/playground/no-such-file"}) {
    ASSERT_NE(allowed_methods(path, true), nullptr) << path;
    EXPECT_EQ(*allowed_methods(path, true), "GET, HEAD, OPTIONS") << path;
    EXPECT_EQ(allowed_methods(path, false), nullptr) << path;
    EXPECT_EQ(route_label(path, false), "unmatched") << path;
  }
  EXPECT_EQ(route_label("/", true), "/");
  // One label for every file, so that random paths cannot blow up the label set.
  EXPECT_EQ(route_label("/playground/js/main.js", true), "/playground/{file}");
  EXPECT_EQ(route_label("/playground/x/y/z", true), "/playground/{file}");
  EXPECT_EQ(route_label("/playgroundx", true), "unmatched");
  EXPECT_EQ(allowed_methods("/index.html", true), nullptr);
  // The API's routes are the same either way.
  EXPECT_EQ(*allowed_methods("/v1/render", true), "POST, OPTIONS");
  EXPECT_EQ(*allowed_methods("/v1/render", false), "POST, OPTIONS");

  NoRoute r = no_route("POST", "/", NotFoundNames::method_and_path, true);
  EXPECT_EQ(r.status, 405);
  EXPECT_EQ(r.allow, "GET, HEAD, OPTIONS");
  r = no_route("POST", "/", NotFoundNames::method_and_path, false);
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(r.message, "no route POST / (see GET /openapi.json)");
}

}  // namespace
}  // namespace lightcast::server
