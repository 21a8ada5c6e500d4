// The playground page (issue 15) as lightcast-server serves it over real HTTP: every file of
// playground/ and the examples byte for byte from the binary, with their types, ETags and the
// page's Content-Security-Policy; redirects to "/"; --playground off. The page itself is tested
// in headless Chromium (tests/browser/playground_test.mjs).
#include <gtest/gtest.h>
#include <httplib.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>

#include "server_process.h"
#include "shared_server.h"

namespace lightcast::testing {
namespace {

namespace fs = std::filesystem;
const fs::path kPlayground = fs::path(LIGHTCAST_SOURCE_DIR) / "playground";
const fs::path kExamples = fs::path(LIGHTCAST_SOURCE_DIR) / "examples";

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// The SHA-256 by coreutils' sha256sum, independent of the server's build step.
std::string sha256sum(const fs::path& path) {
  std::string command = "sha256sum '" + path.string() + "'";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return "";
  char digest[65] = {};
  const size_t n = fread(digest, 1, 64, pipe);
  pclose(pipe);
  return std::string(digest, n);
}

// What a browser must be told each file is (it refuses a module script of another type).
std::string expected_type(const fs::path& path) {
  static const std::map<std::string, std::string> types = {
      {".html", "text/html; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".json", "application/json"},
      {".svg", "image/svg+xml"},
  };
  auto found = types.find(path.extension().string());
  return found == types.end() ? "" : found->second;
}

// The ETag a file should have: the first 32 hex digits of its SHA-256, quoted.
std::string expected_etag(const fs::path& path) {
  std::string etag = "\"";
  etag.append(sha256sum(path).substr(0, 32)).push_back('"');
  return etag;
}

class PlaygroundHttpTest : public SharedServerTest<PlaygroundHttpTest> {};

TEST_F(PlaygroundHttpTest, TheRootIsThePageWithItsSecurityHeaders) {
  auto r = client->Get("/");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(r->body, read_file(kPlayground / "index.html"));
  EXPECT_EQ(r->get_header_value("Content-Type"), "text/html; charset=utf-8");
  const std::string csp = r->get_header_value("Content-Security-Policy");
  // Only this server: no other origin for scripts, styles, images or requests, no inline code.
  for (const char* directive :
       {"default-src 'self'", "script-src 'self'", "style-src 'self'", "connect-src 'self'",
        "img-src 'self' blob: data:", "object-src 'none'", "frame-ancestors 'self'"})
    EXPECT_NE(csp.find(directive), std::string::npos) << directive << " in " << csp;
  EXPECT_EQ(csp.find("unsafe"), std::string::npos) << csp;
  EXPECT_EQ(r->get_header_value("X-Content-Type-Options"), "nosniff");
  EXPECT_EQ(r->get_header_value("Cache-Control"), "no-cache");

  auto head = client->Head("/");
  ASSERT_TRUE(head);
  EXPECT_EQ(head->status, 200);
  EXPECT_EQ(head->body, "");
  EXPECT_EQ(head->get_header_value("ETag"), r->get_header_value("ETag"));
}

TEST_F(PlaygroundHttpTest, EveryFileIsServedAsItIsOnDisk) {
  size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(kPlayground)) {
    if (!entry.is_regular_file()) continue;
    const std::string rel = fs::relative(entry.path(), kPlayground).generic_string();
    if (rel == "index.html") continue;  // served at "/" (above); its own path redirects (below)
    ++files;
    SCOPED_TRACE(rel);
    ASSERT_NE(expected_type(entry.path()), "") << "a file type the playground should not hold";
    auto r = client->Get("/playground/" + rel);
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body;
    EXPECT_EQ(r->body, read_file(entry.path()));
    EXPECT_EQ(r->get_header_value("Content-Type"), expected_type(entry.path()));
    EXPECT_EQ(r->get_header_value("ETag"), expected_etag(entry.path()));
    EXPECT_EQ(r->get_header_value("Cache-Control"), "no-cache");
  }
  std::cout << files << " playground files besides index.html\n";
}

TEST_F(PlaygroundHttpTest, ExamplesWithoutModelFilesAreServed) {
  size_t served = 0;
  for (const auto& entry : fs::directory_iterator(kExamples)) {
    if (entry.path().extension() != ".json") continue;
    const std::string name = entry.path().filename().string();
    SCOPED_TRACE(name);
    auto r = client->Get("/playground/examples/" + name);
    ASSERT_TRUE(r);
    fs::path parts = entry.path();
    parts.replace_extension(".parts");
    if (fs::exists(parts)) {
      // It needs a model file from the server's disk, which the page cannot have.
      EXPECT_EQ(r->status, 404);
      continue;
    }
    ++served;
    ASSERT_EQ(r->status, 200) << r->body;
    EXPECT_EQ(r->body, read_file(entry.path()));
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
  }
  EXPECT_GE(served, 5u);
}

TEST_F(PlaygroundHttpTest, RevalidationAnswers304AndTextIsGzipped) {
  auto first = client->Get("/");
  ASSERT_TRUE(first);
  const std::string etag = first->get_header_value("ETag");
  EXPECT_EQ(etag, expected_etag(kPlayground / "index.html"));
  auto again = client->Get("/", {{"If-None-Match", etag}});
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 304);
  EXPECT_EQ(again->body, "");
  EXPECT_EQ(again->get_header_value("ETag"), etag);
  auto other = client->Get("/", {{"If-None-Match", "\"0123\""}});
  ASSERT_TRUE(other);
  EXPECT_EQ(other->status, 200);

  // The largest example, which is over the 1 kB the server compresses from.
  fs::path largest;
  for (const auto& entry : fs::directory_iterator(kExamples)) {
    fs::path parts = entry.path();
    parts.replace_extension(".parts");
    if (entry.path().extension() == ".json" && !fs::exists(parts) &&
        (largest.empty() || entry.file_size() > fs::file_size(largest)))
      largest = entry.path();
  }
  ASSERT_FALSE(largest.empty());
  ASSERT_GE(fs::file_size(largest), 1024u) << largest;
  auto raw = server_->client();
  raw->set_decompress(false);
  const std::string url = "/playground/examples/" + largest.filename().string();
  auto gz = raw->Get(url, {{"Accept-Encoding", "gzip"}});
  ASSERT_TRUE(gz);
  EXPECT_EQ(gz->get_header_value("Content-Encoding"), "gzip") << url;
  EXPECT_LT(gz->body.size(), fs::file_size(largest));
  // Another representation than the identity one: the weak form of its ETag, which revalidates
  // either way (If-None-Match compares weakly).
  EXPECT_EQ(gz->get_header_value("ETag"), "W/" + expected_etag(largest));
  for (const std::string& tag : {"W/" + expected_etag(largest), expected_etag(largest)}) {
    auto again = raw->Get(url, {{"Accept-Encoding", "gzip"}, {"If-None-Match", tag}});
    ASSERT_TRUE(again);
    EXPECT_EQ(again->status, 304) << tag;
    EXPECT_EQ(again->get_header_value("ETag"), "W/" + expected_etag(largest)) << tag;
  }
  auto plain = client->Get(url, {{"Accept-Encoding", "gzip"}});  // decompressed by the client
  ASSERT_TRUE(plain);
  EXPECT_EQ(plain->body, read_file(largest));
}

TEST_F(PlaygroundHttpTest, OtherNamesOfThePageRedirectToTheRoot) {
  // Relative Locations, resolved against the request's URL: each names "/".
  const std::pair<const char*, const char*> redirects[] = {
      {"/playground", "./"}, {"/playground/", "../"}, {"/playground/index.html", "../"}};
  for (const auto& [path, location] : redirects) {
    auto r = client->Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 308) << path;
    EXPECT_EQ(r->get_header_value("Location"), location) << path;
  }
}

TEST_F(PlaygroundHttpTest, UnknownFilesAre404AndOtherMethods405) {
  for (const char* path : {"/playground/no-such.js", "/playground/../v1/info", "/index.html",
                           "/playground/examples/bunny.json"}) {
    auto r = client->Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 404) << path;
    EXPECT_NE(r->body.find("\"not_found\""), std::string::npos) << r->body;
  }
  auto post = client->Post("/", "{}", "application/json");
  ASSERT_TRUE(post);
  EXPECT_EQ(post->status, 405);
  EXPECT_EQ(post->get_header_value("Allow"), "GET, HEAD, OPTIONS");
  auto info = client->Get("/v1/info");
  ASSERT_TRUE(info);
  EXPECT_NE(info->body.find("\"playground\":true"), std::string::npos) << info->body;
}

TEST(PlaygroundOff, FlagAndVariableTurnItOff) {
  for (const auto& [args, env] :
       {std::pair<std::vector<std::string>, std::vector<std::string>>{{"--playground", "off"}, {}},
        {{}, {"LIGHTCAST_PLAYGROUND=off"}}}) {
    ServerProcess server(args, env);
    auto client = server.client();
    for (const char* path : {"/", "/playground/", "/playground/examples/lit-sphere.json"}) {
      auto r = client->Get(path);
      ASSERT_TRUE(r) << path;
      EXPECT_EQ(r->status, 404) << path;
    }
    auto post = client->Post("/", "{}", "application/json");
    ASSERT_TRUE(post);
    EXPECT_EQ(post->status, 404);  // no route at all, not a 405
    auto info = client->Get("/v1/info");
    ASSERT_TRUE(info);
    EXPECT_NE(info->body.find("\"playground\":false"), std::string::npos) << info->body;
    auto health = client->Get("/v1/health");  // the API is unchanged
    ASSERT_TRUE(health);
    EXPECT_EQ(health->status, 200);
  }
}

}  // namespace
}  // namespace lightcast::testing
