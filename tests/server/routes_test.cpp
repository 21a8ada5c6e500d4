// The route table, and the one answer to a request no route takes: 405 with Allow, or 404.
#include "server/routes.h"

#include <gtest/gtest.h>

namespace lightcast::server {
namespace {

TEST(Routes, EveryRouteAndItsMethods) {
  for (const char* path : {"/v1/render", "/v1/vertex-colors", "/v1/validate"}) {
    ASSERT_NE(allowed_methods(path), nullptr) << path;
    EXPECT_EQ(*allowed_methods(path), "POST, OPTIONS") << path;
  }
  for (const char* path : {"/v1/health", "/v1/ready", "/v1/info", "/metrics", "/openapi.json"}) {
    ASSERT_NE(allowed_methods(path), nullptr) << path;
    EXPECT_EQ(*allowed_methods(path), "GET, HEAD, OPTIONS") << path;
  }
  EXPECT_EQ(allowed_methods("/v2/render"), nullptr);
  EXPECT_EQ(allowed_methods("/v1/render/"), nullptr);  // exact paths only
  EXPECT_EQ(allowed_methods(""), nullptr);
}

TEST(Routes, MetricsLabelIsTheRouteOrUnmatched) {
  EXPECT_EQ(route_label("/v1/render"), "/v1/render");
  EXPECT_EQ(route_label("/metrics"), "/metrics");
  EXPECT_EQ(route_label("/wp-admin.php"), "unmatched");
  EXPECT_EQ(route_label("/V1/RENDER"), "unmatched");
}

TEST(Routes, MethodNotAllowedOnlyOnAKnownPath) {
  EXPECT_TRUE(method_not_allowed("GET", "/v1/render"));
  EXPECT_TRUE(method_not_allowed("DELETE", "/v1/health"));
  EXPECT_TRUE(method_not_allowed("POST", "/v1/info"));
  EXPECT_FALSE(method_not_allowed("POST", "/v1/render"));
  EXPECT_FALSE(method_not_allowed("HEAD", "/metrics"));
  EXPECT_FALSE(method_not_allowed("OPTIONS", "/v1/validate"));
  EXPECT_FALSE(method_not_allowed("GET", "/nowhere"));
}

TEST(Routes, WrongMethodOnAKnownPathIs405WithAllow) {
  NoRoute r = no_route("GET", "/v1/render", NotFoundNames::method_and_path);
  EXPECT_EQ(r.status, 405);
  EXPECT_EQ(r.allow, "POST, OPTIONS");
  EXPECT_EQ(r.code, "method_not_allowed");
  EXPECT_EQ(r.message, "GET is not allowed on /v1/render; allowed: POST, OPTIONS");
  // The same whichever way a 404 would have named it.
  r = no_route("TRACE", "/v1/health", NotFoundNames::path);
  EXPECT_EQ(r.status, 405);
  EXPECT_EQ(r.allow, "GET, HEAD, OPTIONS");
  EXPECT_EQ(r.message, "TRACE is not allowed on /v1/health; allowed: GET, HEAD, OPTIONS");
}

TEST(Routes, UnknownPathIs404WithoutAllow) {
  NoRoute r = no_route("GET", "/v2/render", NotFoundNames::method_and_path);
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(r.allow, "");
  EXPECT_EQ(r.code, "not_found");
  EXPECT_EQ(r.message, "no route GET /v2/render (see GET /openapi.json)");
  r = no_route("OPTIONS", "/v2/render", NotFoundNames::path);
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(r.allow, "");
  EXPECT_EQ(r.message, "no route /v2/render (see GET /openapi.json)");
}

}  // namespace
}  // namespace lightcast::server
