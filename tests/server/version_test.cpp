// One version everywhere: lightcast/version.h (from project(VERSION)) is what /v1/info, both
// binaries' --version, the "listening" log line and the render ETags' seed say.
#include "lightcast/version.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <regex>
#include <variant>

#include "api/requests.h"
#include "api/scene_hash.h"
#include "server_process.h"

namespace lightcast::testing {
namespace {

std::string output_of(const std::string& command) {
  std::string out;
  if (std::FILE* p = ::popen(command.c_str(), "r")) {
    char buffer[256];
    while (size_t n = std::fread(buffer, 1, sizeof buffer, p)) out.append(buffer, n);
    ::pclose(p);
  }
  return out;
}

TEST(Version, IsTheProjectVersion) {
  EXPECT_TRUE(std::regex_match(kVersion, std::regex(R"(\d+\.\d+\.\d+)"))) << kVersion;
}

TEST(Version, BothBinariesSayIt) {
  std::string out;
  ASSERT_EQ(run_server_binary({"--version"}, {}, out), 0);
  EXPECT_EQ(out, std::string("lightcast-server ") + kVersion + "\n");
  EXPECT_EQ(output_of(std::string(LIGHTCAST_CLI) + " --version"),
            std::string("lightcast ") + kVersion + "\n");
}

TEST(Version, InfoLogAndETagSayIt) {
  ServerProcess server;
  auto client = server.client();
  auto r = client->Get("/v1/info");
  ASSERT_TRUE(r);
  EXPECT_EQ(nlohmann::json::parse(r->body)["version"], kVersion);
  EXPECT_NE(server.log().find(std::string(R"("version":")") + kVersion + "\""), std::string::npos)
      << server.log();

  const std::string scene =
      R"({"image":{"width":8,"height":6},"objects":[{"primitive":{"type":"sphere","segments":8,"rings":4}}]})";
  r = client->Post("/v1/render", scene, "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  auto parsed = api::prepare_scene(scene, api::FileParts(), api::Limits());
  ASSERT_TRUE(std::holds_alternative<Scene>(parsed));
  EXPECT_EQ(r->get_header_value("ETag"),
            "\"" +
                api::scene_hash(std::get<Scene>(parsed),
                                std::string("lightcast ") + kVersion + " render") +
                "\"");
}

}  // namespace
}  // namespace lightcast::testing
