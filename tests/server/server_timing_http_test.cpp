// The Server-Timing header of the real lightcast-server: on every compute route's answer, success
// and error alike, with the stages that request ran and nothing else, in the header's syntax.
#include <gtest/gtest.h>

#include <algorithm>
#include <regex>
#include <string>
#include <vector>

#include "server_process.h"
#include "shared_server.h"

namespace lightcast::testing {
namespace {

const std::string kTiny =
    R"({"image":{"width":32,"height":24},"objects":[{"primitive":{"type":"sphere","segments":8,"rings":4}}]})";

struct Entry {
  std::string name;
  double ms;
  std::string desc;
};

// The header's entries; a failure when it is not `name;dur=<ms>[;desc="hit"|"miss"]`, comma
// separated (W3C Server-Timing, as this server writes it), or a duration is negative or is
// longer than the total.
std::vector<Entry> server_timing(const httplib::Result& r) {
  EXPECT_TRUE(r);
  if (!r) return {};
  EXPECT_EQ(r->get_header_value_count("Server-Timing"), 1u);
  const std::string header = r->get_header_value("Server-Timing");
  static const std::regex entry(R"re(([a-z]+);dur=([0-9]+\.[0-9]{3})(;desc="(hit|miss)")?)re");
  std::vector<Entry> entries;
  size_t pos = 0;
  while (pos < header.size()) {
    const size_t end = std::min(header.find(", ", pos), header.size());
    const std::string item = header.substr(pos, end - pos);
    std::smatch m;
    EXPECT_TRUE(std::regex_match(item, m, entry)) << "'" << item << "' in " << header;
    if (!m.empty()) entries.push_back({m[1], std::stod(m[2]), m[4]});
    pos = end == header.size() ? end : end + 2;
  }
  EXPECT_FALSE(entries.empty()) << "no Server-Timing on a " << r->status;
  if (entries.empty()) return entries;
  EXPECT_EQ(entries.back().name, "total") << header;
  for (const Entry& e : entries) EXPECT_LE(e.ms, entries.back().ms) << header;
  return entries;
}

std::vector<std::string> names(const std::vector<Entry>& entries) {
  std::vector<std::string> n;
  for (const Entry& e : entries) n.push_back(e.name);
  return n;
}

using Names = std::vector<std::string>;

class ServerTimingOverHttp : public SharedServerTest<ServerTimingOverHttp> {
 public:
  static std::vector<std::string> server_args() { return {"--max-body-bytes", "64k"}; }
};

TEST_F(ServerTimingOverHttp, EachComputeRouteNamesTheStagesItRan) {
  auto r = client->Post("/v1/render", kTiny, "application/json");
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(names(server_timing(r)), (Names{"read", "queue", "parse", "normals", "bvh", "trace",
                                            "shade", "encode", "total"}));
  r = client->Post("/v1/vertex-colors", kTiny, "application/json");
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(names(server_timing(r)),
            (Names{"read", "queue", "parse", "normals", "shade", "encode", "total"}));
  r = client->Post("/v1/validate", kTiny, "application/json");
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(names(server_timing(r)), (Names{"read", "queue", "parse", "encode", "total"}));
  // No cache exists yet: no stage claims one.
  for (const Entry& e : server_timing(r)) EXPECT_EQ(e.desc, "") << e.name;
}

TEST_F(ServerTimingOverHttp, ModelFilesAreTheLoadStage) {
  httplib::MultipartFormDataItems items = {
      {"scene",
       R"({"image":{"width":8,"height":8},"objects":[{"file":{"format":"obj","part":"tri"}}]})",
       "scene.json", "application/json"},
      {"tri", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "tri.obj", "text/plain"}};
  auto r = client->Post("/v1/render", items);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(names(server_timing(r)), (Names{"read", "queue", "parse", "load", "normals", "bvh",
                                            "trace", "shade", "encode", "total"}));
}

TEST_F(ServerTimingOverHttp, NotModifiedAndErrorsCarryWhatRan) {
  auto r = client->Post("/v1/render", kTiny, "application/json");
  ASSERT_EQ(r->status, 200);
  r = client->Post("/v1/render", {{"If-None-Match", r->get_header_value("ETag")}}, kTiny,
                   "application/json");
  ASSERT_EQ(r->status, 304);
  EXPECT_EQ(names(server_timing(r)), (Names{"read", "queue", "parse", "total"}));
  for (const char* path : {"/v1/render", "/v1/vertex-colors", "/v1/validate"}) {
    r = client->Post(path, "{\"objects\": [", "application/json");  // 400
    ASSERT_EQ(r->status, 400) << path;
    EXPECT_EQ(names(server_timing(r)), (Names{"read", "queue", "parse", "total"})) << path;
    r = client->Post(path, R"({"objects":[],"lights":[{"spot_cutoff":91}]})", "application/json");
    ASSERT_EQ(r->status, 422) << path;
    EXPECT_EQ(names(server_timing(r)), (Names{"read", "queue", "parse", "total"})) << path;
    r = client->Post(path, kTiny, "text/plain");  // 415: refused before the body is read
    ASSERT_EQ(r->status, 415) << path;
    EXPECT_EQ(names(server_timing(r)), Names{"total"}) << path;
    r = client->Post(path, std::string(65 * 1024, ' '), "application/json");  // 413: the body
    ASSERT_EQ(r->status, 413) << path;
    EXPECT_EQ(names(server_timing(r)), (Names{"read", "total"})) << path;
  }
  // 413 for what the scene would cost: found while parsing.
  r = client->Post("/v1/render",
                   R"({"image":{"width":16384,"height":16384,"samples":64},"objects":[]})",
                   "application/json");
  ASSERT_EQ(r->status, 413);
  EXPECT_EQ(names(server_timing(r)), (Names{"read", "queue", "parse", "total"}));
}

TEST(ServerTimingCors, BrowsersOfAllowedOriginsMayReadIt) {
  ServerProcess server({"--cors-origins", "http://localhost:3000"});
  auto r = server.client()->Post("/v1/render", {{"Origin", "http://localhost:3000"}}, kTiny,
                                 "application/json");
  ASSERT_EQ(r->status, 200);
  server_timing(r);
  // fetch() shows the header cross-origin only when exposed; the Resource Timing API
  // (PerformanceResourceTiming.serverTiming) gives its entries only with Timing-Allow-Origin.
  EXPECT_NE(r->get_header_value("Access-Control-Expose-Headers").find("Server-Timing"),
            std::string::npos);
  EXPECT_EQ(r->get_header_value("Timing-Allow-Origin"), "http://localhost:3000");
  r = server.client()->Post("/v1/render", {{"Origin", "https://evil.example"}}, kTiny,
                            "application/json");
  ASSERT_EQ(r->status, 200);
  EXPECT_FALSE(r->has_header("Timing-Allow-Origin"));
  EXPECT_FALSE(r->has_header("Access-Control-Expose-Headers"));
}

}  // namespace
}  // namespace lightcast::testing
