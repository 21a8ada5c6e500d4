// The real lightcast-server over real HTTP: every endpoint, every error status, CORS, ETags,
// compression, back-pressure, deadlines, graceful shutdown, metrics.
#include <gtest/gtest.h>
#include <signal.h>
#include <zlib.h>

#include <atomic>
#include <chrono>
#include <future>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "api/base64.h"
#include "api/requests.h"
#include "server_process.h"
#include "shared_server.h"

namespace lightcast::testing {
namespace {

using nlohmann::json;

const std::string kSource = LIGHTCAST_SOURCE_DIR;

// A render that takes seconds on this machine: 67M rays over a dense sphere, Phong, 8 lights.
std::string slow_scene() {
  json lights = json::array();
  for (int i = 0; i < 8; ++i)
    lights.push_back({{"type", "point"},
                      {"position", {i - 4.0, 2.0, 3.0}},
                      {"attenuation", {{"quadratic", 0.1}}}});
  return json{{"image", {{"width", 2048}, {"height", 2048}, {"samples", kSanitized ? 2 : 16}}},
              {"shading", "phong"},
              {"lights", lights},
              {"objects",
               {{{"primitive", {{"type", "sphere"}, {"segments", 512}, {"rings", 256}}},
                 {"material", {{"specular", {1, 1, 1}}, {"shininess", 40}}}}}}}
      .dump();
}

const std::string kTiny =
    R"({"image":{"width":32,"height":24},"objects":[{"primitive":{"type":"sphere","segments":8,"rings":4}}]})";

json error_of(const httplib::Result& r) {
  EXPECT_TRUE(r);
  if (!r) return json();
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json") << r->body;
  json j = json::parse(r->body, nullptr, false);
  EXPECT_TRUE(j.contains("error")) << r->body;
  return j.contains("error") ? j["error"] : json();
}

double metric(const std::string& text, const std::string& series) {
  for (size_t pos = 0; pos < text.size();) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(pos, end - pos);
    if (line.rfind(series + " ", 0) == 0) return std::stod(line.substr(series.size() + 1));
    pos = end + 1;
  }
  return 0.0;
}

std::string gunzip(const std::string& data) {
  z_stream z{};
  inflateInit2(&z, 16 + MAX_WBITS);
  std::string out(1 << 20, '\0');
  std::string result;
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(data.size());
  int rc;
  do {
    z.next_out = reinterpret_cast<Bytef*>(out.data());
    z.avail_out = static_cast<uInt>(out.size());
    rc = inflate(&z, Z_NO_FLUSH);
    result.append(out.data(), out.size() - z.avail_out);
  } while (rc == Z_OK);
  inflateEnd(&z);
  EXPECT_EQ(rc, Z_STREAM_END);
  return result;
}

class ServerTest : public SharedServerTest<ServerTest> {
 public:
  static std::vector<std::string> server_args() { return {"--max-body-bytes", "1M"}; }
};

TEST_F(ServerTest, HealthAndReady) {
  auto r = client->Get("/v1/health");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(json::parse(r->body), json({{"status", "ok"}}));
  r = client->Get("/v1/ready");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
}

TEST_F(ServerTest, InfoShowsTheLimitsInForce) {
  auto r = client->Get("/v1/info");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  const json info = json::parse(r->body);
  EXPECT_EQ(info["name"], "lightcast");
  EXPECT_EQ(info["limits"]["max_body_bytes"], 1 << 20);  // from --max-body-bytes 1M
  EXPECT_EQ(info["limits"]["max_lights"], 64);
  EXPECT_EQ(info["libraries"]["cpp-httplib"], "0.11.4");
  EXPECT_TRUE(info["libraries"].contains("embree"));
}

TEST_F(ServerTest, RenderGivesTheSameBytesAsTheCli) {
  for (const char* name : {"lit-sphere", "shading-modes", "two-sided"}) {
    const std::string scene_path = kSource + "/examples/" + name + ".json";
    const std::string scene = read_file(scene_path);
    auto r = client->Post("/v1/render", scene, "application/json");
    ASSERT_TRUE(r) << httplib::to_string(r.error()) << "\n" << server_->log();
    ASSERT_EQ(r->status, 200) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "image/png");
    const std::string out = "/tmp/lightcast-server-test-" + std::string(name) + ".png";
    const std::string command =
        std::string(LIGHTCAST_CLI) + " render " + scene_path + cli_threads() + " -o " + out;
    ASSERT_EQ(std::system(command.c_str()), 0);
    EXPECT_EQ(r->body, read_file(out)) << name;
    std::remove(out.c_str());
  }
}

TEST_F(ServerTest, RenderFormatsHaveTheirContentTypes) {
  const std::pair<const char*, const char*> formats[] = {
      {"png", "image/png"}, {"jpeg", "image/jpeg"}, {"tiff", "image/tiff"}, {"exr", "image/x-exr"}};
  for (auto [format, type] : formats) {
    json scene = json::parse(kTiny);
    scene["output"] = {{"format", format}};
    auto r = client->Post("/v1/render", scene.dump(), "application/json");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << format << " " << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), type);
    EXPECT_GT(r->body.size(), 16u);
  }
}

TEST_F(ServerTest, ViewsAnswerMultipartMixedOrAnAnimatedPngWithAnETag) {
  json scene = json::parse(kTiny);
  scene["turntable"] = {{"frames", 3}};
  auto r = client->Post("/v1/render", scene.dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const std::string type = r->get_header_value("Content-Type");
  ASSERT_EQ(type.rfind("multipart/mixed; boundary=", 0), 0u) << type;
  EXPECT_TRUE(r->get_header_value("Content-Encoding").empty());  // images: never gzipped
  // Three parts, each a PNG (the byte-for-byte comparison with single requests: views_test).
  const std::string delimiter = "--" + type.substr(type.find('=') + 1);
  size_t parts = 0;
  for (size_t at = r->body.find(delimiter); at != std::string::npos;
       at = r->body.find(delimiter, at + 1)) {
    if (r->body.compare(at + delimiter.size(), 2, "--") == 0) break;
    EXPECT_NE(
        r->body.find("Content-Type: image/png\r\nContent-Disposition: inline; filename=\"view-" +
                         std::to_string(parts) + ".png\"",
                     at),
        std::string::npos);
    ++parts;
  }
  EXPECT_EQ(parts, 3u);
  const std::string etag = r->get_header_value("ETag");
  EXPECT_FALSE(etag.empty());
  auto again =
      client->Post("/v1/render", {{"If-None-Match", etag}}, scene.dump(), "application/json");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 304);
  scene["output"] = {{"animated", true}};
  auto anim =
      client->Post("/v1/render", {{"If-None-Match", etag}}, scene.dump(), "application/json");
  ASSERT_TRUE(anim);
  EXPECT_EQ(anim->status, 200) << "animated is another answer: another ETag";
  EXPECT_EQ(anim->get_header_value("Content-Type"), "image/apng");
  EXPECT_EQ(anim->body.substr(1, 3), "PNG");
  EXPECT_NE(anim->body.find("acTL"), std::string::npos);
}

TEST_F(ServerTest, VertexColorsAnswersJsonAndGzipWhenAsked) {
  const std::string scene =
      R"({"lights":[{}],"objects":[{"mesh":{"positions":[0,0,0, 1,0,0, 0,1,0]}}]})";
  auto plain = client->Post("/v1/vertex-colors", scene, "application/json");
  ASSERT_TRUE(plain);
  ASSERT_EQ(plain->status, 200) << plain->body;
  const json answer = json::parse(plain->body);
  // Front face towards the default headlight (0,0,1,0): n.l = 1, so colour = 0.2*0.2 (global
  // ambient * material ambient) + 0.8 (diffuse) = 0.84, alpha = diffuse alpha 1.
  ASSERT_EQ(answer["objects"][0]["colors"].size(), 12u);
  EXPECT_NEAR(answer["objects"][0]["colors"][0].get<double>(), 0.84, 1e-6);
  EXPECT_NEAR(answer["objects"][0]["colors"][3].get<double>(), 1.0, 1e-6);

  // Compression: an answer big enough to be worth it (a few kB).
  const std::string big =
      R"({"lights":[{}],"objects":[{"primitive":{"type":"sphere","segments":16,"rings":8}}]})";
  httplib::Headers headers = {{"Accept-Encoding", "gzip"}};
  httplib::Client raw("127.0.0.1", server_->port());
  raw.set_decompress(false);
  plain = raw.Post("/v1/vertex-colors", {{"Accept-Encoding", "identity"}}, big, "application/json");
  ASSERT_TRUE(plain);
  ASSERT_EQ(plain->status, 200);
  ASSERT_GT(plain->body.size(), 1024u);
  EXPECT_FALSE(plain->has_header("Content-Encoding"));
  auto zipped = raw.Post("/v1/vertex-colors", headers, big, "application/json");
  ASSERT_TRUE(zipped);
  ASSERT_EQ(zipped->status, 200);
  EXPECT_EQ(zipped->get_header_value("Content-Encoding"), "gzip");
  EXPECT_EQ(gunzip(zipped->body), plain->body);
  // What browsers send: gzip, not brotli (cpp-httplib's brotli runs at quality 11: far too slow).
  auto browser = raw.Post("/v1/vertex-colors", {{"Accept-Encoding", "gzip, deflate, br"}}, big,
                          "application/json");
  ASSERT_TRUE(browser);
  EXPECT_EQ(browser->get_header_value("Content-Encoding"), "gzip");
  EXPECT_EQ(gunzip(browser->body), plain->body);
  for (const char* refused : {"br", "gzip;q=0", "identity"}) {
    auto r = raw.Post("/v1/vertex-colors", {{"Accept-Encoding", refused}}, big, "application/json");
    ASSERT_TRUE(r);
    EXPECT_FALSE(r->has_header("Content-Encoding")) << refused;
    EXPECT_EQ(r->body, plain->body) << refused;
  }
}

TEST_F(ServerTest, VertexColorsSendTheFieldsAskedForInTheirEncoding) {
  // A relighting client's request: only the colours, as RGBA8, of an object whose vertex set
  // changed (faceted). The same bytes as in-process (the CLI's path).
  json scene = json::parse(R"({"lights":[{"type":"point","position":[1,2,3]}],
      "objects":[{"primitive":{"type":"sphere","segments":16,"rings":8},
                  "normals":{"mode":"faceted"}}],
      "vertex_output":{"encoding":"base64-unorm8","fields":["colors"]}})");
  auto r = client->Post("/v1/vertex-colors", scene.dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(r->body, api::vertex_colors_request(scene.dump(), api::Limits{}).body);
  const json colours = json::parse(r->body)["objects"][0];
  EXPECT_EQ(colours.size(), 3u) << colours.dump().substr(0, 200);  // name, vertex_count, colors
  std::vector<uint8_t> rgba8;
  ASSERT_FALSE(api::base64_decode(colours["colors"].get<std::string>(), rgba8));
  EXPECT_EQ(rgba8.size(), 4 * colours["vertex_count"].get<size_t>());
  // Without fields the same object sends its geometry too.
  scene["vertex_output"].erase("fields");
  r = client->Post("/v1/vertex-colors", scene.dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const json full = json::parse(r->body)["objects"][0];
  EXPECT_EQ(full["colors"], colours["colors"]);
  for (const char* key : {"positions", "normals", "indices"}) EXPECT_TRUE(full.contains(key));
  // /v1/info says what there is; a bad name is 422 at its index.
  r = client->Get("/v1/info");
  ASSERT_TRUE(r);
  const json info = json::parse(r->body)["capabilities"];
  EXPECT_EQ(info["vertex_encodings"], json({"json", "base64-f32", "base64-unorm8"}));
  EXPECT_EQ(info["vertex_fields"],
            json({"colors", "back_colors", "positions", "normals", "indices", "source_vertex"}));
  scene["vertex_output"]["fields"] = {"colors", "colours"};
  r = client->Post("/v1/vertex-colors", scene.dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 422);
  EXPECT_EQ(error_of(r)["path"], "/vertex_output/fields/1");
}

TEST_F(ServerTest, ValidateFillsInTheDefaults) {
  auto r = client->Post("/v1/validate", R"({"lights":[{}],"objects":[]})", "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const json answer = json::parse(r->body);
  EXPECT_EQ(answer["valid"], true);
  // A bare light is GL_LIGHT0: white diffuse and specular, directional along +z.
  EXPECT_EQ(answer["scene"]["lights"][0]["position"], json({0, 0, 1, 0}));
  EXPECT_EQ(answer["scene"]["lights"][0]["diffuse"], json({1, 1, 1, 1}));
  EXPECT_EQ(answer["scene"]["image"]["width"], 640);
  EXPECT_TRUE(answer.contains("stats"));
  r = client->Post("/v1/validate", R"({"objects":[],"shading":"toon"})", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 422);
  EXPECT_EQ(error_of(r)["path"], "/shading");
}

TEST_F(ServerTest, OpenApiDocumentDescribesEveryRoute) {
  auto r = client->Get("/openapi.json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  const json doc = json::parse(r->body);
  EXPECT_EQ(doc["openapi"].get<std::string>().substr(0, 2), "3.");
  for (const char* path : {"/v1/render", "/v1/vertex-colors", "/v1/validate", "/v1/health",
                           "/v1/ready", "/v1/info", "/metrics", "/openapi.json"})
    EXPECT_TRUE(doc["paths"].contains(path)) << path;
}

TEST_F(ServerTest, ETagAndIfNoneMatch) {
  auto first = client->Post("/v1/render", kTiny, "application/json");
  ASSERT_TRUE(first);
  ASSERT_EQ(first->status, 200);
  const std::string etag = first->get_header_value("ETag");
  ASSERT_FALSE(etag.empty());
  // The same scene written differently (spacing, key order, a default spelled out) is the same tag.
  const std::string same =
      R"({ "objects" : [ { "primitive" : { "rings":4, "segments":8, "type":"sphere" } } ],
           "image" : { "height":24, "width":32, "samples":1 }, "shading":"gouraud" })";
  auto again = client->Post("/v1/render", {{"If-None-Match", etag}}, same, "application/json");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 304);
  EXPECT_EQ(again->get_header_value("ETag"), etag);
  EXPECT_TRUE(again->body.empty());
  // Any change of the scene changes the tag, and renders.
  json other = json::parse(kTiny);
  other["image"]["background"] = {0, 0, 1};
  auto changed =
      client->Post("/v1/render", {{"If-None-Match", etag}}, other.dump(), "application/json");
  ASSERT_TRUE(changed);
  EXPECT_EQ(changed->status, 200);
  EXPECT_NE(changed->get_header_value("ETag"), etag);
}

TEST_F(ServerTest, RequestIdIsEchoedOrMade) {
  auto r = client->Get("/v1/health", {{"X-Request-Id", "abc-123"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->get_header_value("X-Request-Id"), "abc-123");
  r = client->Get("/v1/health");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->get_header_value("X-Request-Id").size(), 32u);
  // An id that could forge log lines or headers is replaced.
  r = client->Get("/v1/health", {{"X-Request-Id", "a\"b{}"}});
  ASSERT_TRUE(r);
  EXPECT_NE(r->get_header_value("X-Request-Id"), "a\"b{}");
  // And the log line of that request names it.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_NE(server_->log().find(R"("request_id":"abc-123")"), std::string::npos);
}

TEST_F(ServerTest, ErrorStatuses) {
  // 400: not JSON.
  auto r = client->Post("/v1/render", "{\"objects\": [", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(error_of(r)["code"], "malformed_json");
  // 404 and 405.
  r = client->Get("/v2/render");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 404);
  EXPECT_EQ(error_of(r)["code"], "not_found");
  r = client->Get("/v1/render");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 405);
  EXPECT_EQ(r->get_header_value("Allow"), "POST, OPTIONS");
  EXPECT_EQ(error_of(r)["code"], "method_not_allowed");
  r = client->Delete("/v1/health");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 405);
  // 413: the body over --max-body-bytes (1 MiB).
  r = client->Post("/v1/render", std::string((1 << 20) + 1, ' '), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  EXPECT_EQ(error_of(r)["code"], "too_large");
  // 413: an image over the pixel limit.
  r = client->Post("/v1/render",
                   R"({"image":{"width":16384,"height":16384,"samples":64},"objects":[]})",
                   "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413) << r->body;
  // 415.
  r = client->Post("/v1/render", kTiny, "text/plain");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 415);
  EXPECT_EQ(error_of(r)["code"], "unsupported_media_type");
  // 422 with the path.
  r = client->Post("/v1/render", R"({"objects":[],"lights":[{"spot_cutoff":91}]})",
                   "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 422);
  EXPECT_EQ(error_of(r)["path"], "/lights/0/spot_cutoff");
  // The server is still there.
  r = client->Get("/v1/health");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
}

TEST_F(ServerTest, ChunkedBodyOverTheLimitIs413) {
  // No Content-Length: the server counts what arrives.
  httplib::Client c("127.0.0.1", server_->port());
  size_t sent = 0;
  auto r = c.Post(
      "/v1/render",
      [&](size_t, httplib::DataSink& sink) {
        std::string chunk(64 * 1024, ' ');
        // 1.5 MiB against a 1 MiB limit: the server reads and drops the rest up to twice the
        // limit so that the client gets to read the 413.
        if (sent >= (3u << 19)) {
          sink.done();
          return true;
        }
        sent += chunk.size();
        return sink.write(chunk.data(), chunk.size());
      },
      "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
}

TEST_F(ServerTest, MalformedMultipartIs400) {
  httplib::Headers headers;
  auto r = client->Post("/v1/render", headers, "--XYZ\r\nnot a part header\r\n\r\n",
                        "multipart/form-data; boundary=XYZ");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(error_of(r)["code"], "malformed_multipart");
  // Well-formed, but without the scene part.
  httplib::MultipartFormDataItems items = {{"mesh", "v 0 0 0\n", "mesh.obj", "text/plain"}};
  r = client->Post("/v1/render", items);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(error_of(r)["message"].get<std::string>().find("scene"), std::string::npos);
}

TEST_F(ServerTest, MultipartScenePartRenders) {
  httplib::MultipartFormDataItems items = {{"scene", kTiny, "scene.json", "application/json"}};
  auto r = client->Post("/v1/render", items);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  auto direct = client->Post("/v1/render", kTiny, "application/json");
  ASSERT_TRUE(direct);
  EXPECT_EQ(r->body, direct->body);
}

TEST(ServerMultipart, ObjPartRendersAsTheCliWithPart) {
  ServerProcess server;  // the default body limit: the bunny is 2.4 MB
  auto client = server.client();
  const std::string bunny = "/usr/share/glmark2/models/bunny.obj";  // Debian's glmark2-data
  const std::string scene_path = kSource + "/examples/bunny.json";
  httplib::MultipartFormDataItems items = {
      {"scene", read_file(scene_path), "bunny.json", "application/json"},
      {"bunny", read_file(bunny), "bunny.obj", "text/plain"}};
  ASSERT_GT(items[1].content.size(), 1000000u) << "install glmark2-data";
  auto r = client->Post("/v1/render", items);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const std::string out = "/tmp/lightcast-server-test-bunny.png";
  const std::string command = std::string(LIGHTCAST_CLI) + " render " + scene_path + cli_threads() +
                              " --part bunny=" + bunny + " -o " + out;
  ASSERT_EQ(std::system(command.c_str()), 0);
  EXPECT_EQ(r->body, read_file(out));
  std::remove(out.c_str());
}

TEST_F(ServerTest, MetricsMoveWithTraffic) {
  auto before = client->Get("/metrics");
  ASSERT_TRUE(before);
  ASSERT_EQ(before->status, 200);
  EXPECT_EQ(before->get_header_value("Content-Type"), "text/plain; version=0.0.4; charset=utf-8");
  const std::string series =
      R"(lightcast_http_requests_total{method="POST",route="/v1/render",status="200"})";
  const double renders = metric(before->body, series);
  const double pixels = metric(before->body, "lightcast_pixels_shaded_total");
  const double not_found =
      metric(before->body,
             R"(lightcast_http_requests_total{method="GET",route="unmatched",status="404"})");
  ASSERT_TRUE(client->Post("/v1/render", kTiny, "application/json"));
  ASSERT_TRUE(client->Get("/no/such/thing"));
  // A request is counted by cpp-httplib's logger hook, which runs after the answer has been
  // written: the client can ask for /metrics before the last request is counted. Wait (bounded,
  // 2 s) until both requests show, then check every series exactly.
  std::string after;
  for (int attempt = 0; attempt < 200; ++attempt) {
    auto r = client->Get("/metrics");
    ASSERT_TRUE(r);
    after = r->body;
    if (metric(after, series) > renders &&
        metric(after,
               R"(lightcast_http_requests_total{method="GET",route="unmatched",status="404"})") >
            not_found)
      break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(metric(after, series), renders + 1);
  EXPECT_EQ(metric(after, "lightcast_pixels_shaded_total"), pixels + 32 * 24);
  EXPECT_EQ(metric(after,
                   R"(lightcast_http_requests_total{method="GET",route="unmatched",status="404"})"),
            not_found + 1);
  EXPECT_GE(metric(after, R"(lightcast_http_request_duration_seconds_count{route="/v1/render"})"),
            renders + 1);
  EXPECT_EQ(metric(after, "lightcast_ready"), 1);
}

TEST_F(ServerTest, KeepAliveServesManyRequestsOnOneConnection) {
  httplib::Client c("127.0.0.1", server_->port());
  c.set_keep_alive(true);
  for (int i = 0; i < 50; ++i) {
    auto r = c.Get("/v1/health");
    ASSERT_TRUE(r) << i;
    ASSERT_EQ(r->status, 200);
  }
}

TEST(ServerCors, PreflightAndHeadersForAllowedOriginsOnly) {
  ServerProcess server({"--cors-origins", "https://app.example.com, http://localhost:3000"});
  auto client = server.client();
  httplib::Headers preflight = {{"Origin", "https://app.example.com"},
                                {"Access-Control-Request-Method", "POST"},
                                {"Access-Control-Request-Headers", "content-type"}};
  auto r = client->Options("/v1/render", preflight);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 204);
  EXPECT_EQ(r->get_header_value("Access-Control-Allow-Origin"), "https://app.example.com");
  EXPECT_NE(r->get_header_value("Access-Control-Allow-Methods").find("POST"), std::string::npos);
  // A lighting editor in the browser removes what it uploaded: DELETE /v1/meshes/<id>.
  EXPECT_NE(r->get_header_value("Access-Control-Allow-Methods").find("DELETE"), std::string::npos);
  EXPECT_NE(r->get_header_value("Access-Control-Allow-Headers").find("Content-Type"),
            std::string::npos);
  EXPECT_EQ(r->get_header_value("Vary"), "Origin");
  // The replica-affinity header of the client loop (docs/API.md, Stored geometry): a browser
  // sends it on uploads and renders only when the preflight of each allows it.
  for (const char* path : {"/v1/render", "/v1/meshes", "/v1/vertex-colors"}) {
    httplib::Headers affinity = {
        {"Origin", "https://app.example.com"},
        {"Access-Control-Request-Method", "POST"},
        {"Access-Control-Request-Headers", "content-type,x-lightcast-affinity"}};
    auto a = client->Options(path, affinity);
    ASSERT_TRUE(a) << path;
    EXPECT_EQ(a->status, 204) << path;
    EXPECT_NE(a->get_header_value("Access-Control-Allow-Headers").find("X-Lightcast-Affinity"),
              std::string::npos)
        << path;
  }
  // A simple request from an allowed origin carries the header; from another origin it does not.
  r = client->Post("/v1/render", {{"Origin", "http://localhost:3000"}}, kTiny, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Access-Control-Allow-Origin"), "http://localhost:3000");
  EXPECT_NE(r->get_header_value("Access-Control-Expose-Headers").find("ETag"), std::string::npos);
  EXPECT_NE(r->get_header_value("Access-Control-Expose-Headers").find("Server-Timing"),
            std::string::npos);
  r = client->Options("/v1/render", {{"Origin", "https://evil.example"},
                                     {"Access-Control-Request-Method", "POST"}});
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->has_header("Access-Control-Allow-Origin"));
  EXPECT_FALSE(r->has_header("Access-Control-Allow-Methods"));
}

TEST(ServerCors, StarAllowsEveryOriginAndNoneIsTheDefault) {
  ServerProcess star({}, {"LIGHTCAST_CORS_ORIGINS=*"});
  auto r = star.client()->Get("/v1/health", {{"Origin", "https://anything.example"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->get_header_value("Access-Control-Allow-Origin"), "*");
  ServerProcess none;
  r = none.client()->Get("/v1/health", {{"Origin", "https://anything.example"}});
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->has_header("Access-Control-Allow-Origin"));
}

// Waits until /metrics shows `running` computing and `waiting` queued requests.
bool wait_for_load(ServerProcess& server, double running, double waiting) {
  auto client = server.client();
  for (int i = 0; i < 1000; ++i) {
    auto m = client->Get("/metrics");
    if (m && metric(m->body, "lightcast_requests_in_flight") == running &&
        metric(m->body, "lightcast_queue_depth") == waiting)
      return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST(ServerBackPressure, FullQueueAnswers503WithRetryAfter) {
  // No deadline in the way: the slow render takes seconds here, and ten times that under ASan.
  ServerProcess server(
      {"--workers", "1", "--queue", "1", "--render-threads", "1", "--deadline-ms", "600000"});
  const std::string slow = slow_scene();
  auto post = [&] { return server.client()->Post("/v1/render", slow, "application/json"); };
  auto first = std::async(std::launch::async, post);
  ASSERT_TRUE(wait_for_load(server, 1, 0));
  auto second = std::async(std::launch::async, post);
  ASSERT_TRUE(wait_for_load(server, 1, 1));
  // One computing, one waiting: the queue is full.
  auto client = server.client();
  auto ready = client->Get("/v1/ready");
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->status, 503);
  auto refused = client->Post("/v1/render", kTiny, "application/json");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 503);
  EXPECT_EQ(refused->get_header_value("Retry-After"), "1");
  EXPECT_EQ(error_of(refused)["code"], "overloaded");
  // Where its time went: the body, the queue that refused it (server_timing_http_test.cpp).
  EXPECT_TRUE(
      std::regex_match(refused->get_header_value("Server-Timing"),
                       std::regex(R"(read;dur=[0-9.]+, queue;dur=[0-9.]+, total;dur=[0-9.]+)")))
      << refused->get_header_value("Server-Timing");
  // Cheap endpoints still answer while the workers are busy.
  auto health = client->Get("/v1/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  // Both admitted renders complete.
  auto a = first.get();
  auto b = second.get();
  ASSERT_TRUE(a);
  ASSERT_TRUE(b);
  EXPECT_EQ(a->status, 200);
  EXPECT_EQ(b->status, 200);
  EXPECT_EQ(a->body, b->body);
  ready = client->Get("/v1/ready");
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->status, 200);
  auto m = client->Get("/metrics");
  ASSERT_TRUE(m);
  EXPECT_EQ(metric(m->body, R"(lightcast_rejected_total{reason="overloaded"})"), 1);
}

TEST(ServerDeadline, ARequestPastItsDeadlineIs504AndFreesItsWorker) {
  ServerProcess server({"--workers", "1", "--queue", "0", "--deadline-ms", "300"});
  auto client = server.client();
  const auto start = std::chrono::steady_clock::now();
  auto r = client->Post("/v1/render", slow_scene(), "application/json");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 504);
  EXPECT_EQ(error_of(r)["code"], "deadline_exceeded");
  // The stages that finished before the deadline, and the total.
  EXPECT_TRUE(std::regex_match(r->get_header_value("Server-Timing"),
                               std::regex(R"(read;dur=.*, parse;dur=.*, total;dur=[0-9.]+)")))
      << r->get_header_value("Server-Timing");
  // Abandoned soon after the deadline, not after the whole render (several seconds here).
  EXPECT_LT(seconds, 3.0);
  // The single worker is free again.
  r = client->Post("/v1/render", kTiny, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
}

TEST(ServerShutdown, SigtermLetsTheInFlightRenderFinishAndExitsZero) {
  // The drain waits for the render however long it takes (ten times longer under ASan).
  ServerProcess server({"--deadline-ms", "600000", "--drain-timeout-ms", "600000"});
  auto client = server.client();
  auto render = std::async(std::launch::async, [&] {
    return server.client()->Post("/v1/render", slow_scene(), "application/json");
  });
  ASSERT_TRUE(wait_for_load(server, 1, 0));
  kill(server.pid(), SIGTERM);
  auto r = render.get();
  ASSERT_TRUE(r) << httplib::to_string(r.error()) << "\n" << server.log();
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "image/png");
  EXPECT_EQ(server.stop(0), 0);  // signal 0: only wait for the exit
  const std::string log = server.log();
  EXPECT_NE(log.find(R"("event":"draining")"), std::string::npos);
  EXPECT_NE(log.find(R"("event":"stopped")"), std::string::npos);
}

TEST(ServerShutdown, SigintOnAnIdleServerExitsZero) {
  ServerProcess server;
  EXPECT_EQ(server.stop(SIGINT), 0);
}

TEST(ServerConfigErrors, BadConfigurationStopsBeforeListening) {
  std::string out;
  EXPECT_EQ(run_server_binary({"--port", "70000"}, {}, out), 2);
  EXPECT_NE(out.find("--port"), std::string::npos) << out;
  EXPECT_NE(out.find("\"level\":\"error\""), std::string::npos) << out;
  EXPECT_EQ(run_server_binary({}, {"LIGHTCAST_LOG_LEVEL=loud"}, out), 2);
  EXPECT_NE(out.find("LIGHTCAST_LOG_LEVEL"), std::string::npos) << out;
  EXPECT_EQ(run_server_binary({}, {"LIGHTCAST_WORKRES=4"}, out), 2);
  EXPECT_NE(out.find("LIGHTCAST_WORKRES"), std::string::npos) << out;
  EXPECT_EQ(run_server_binary({"--help"}, {}, out), 0);
  for (const char* flag :
       {"--host", "--port", "--workers", "--render-threads", "--queue", "--max-body-bytes",
        "--max-pixels", "--max-triangles", "--max-lights", "--max-samples", "--deadline-ms",
        "--cors-origins", "--log-level", "LIGHTCAST_PORT", "LIGHTCAST_CORS_ORIGINS"})
    EXPECT_NE(out.find(flag), std::string::npos) << flag;
}

TEST(ServerConfigErrors, HealthCheckMode) {
  ServerProcess server;
  std::string out;
  EXPECT_EQ(run_server_binary({"--health-check", "--port", std::to_string(server.port())}, {}, out),
            0)
      << out;
  // Nothing listens on the port of a stopped server.
  const int port = server.port();
  server.stop(SIGTERM);
  EXPECT_EQ(run_server_binary({"--health-check", "--port", std::to_string(port)}, {}, out), 1);
}

}  // namespace
}  // namespace lightcast::testing
