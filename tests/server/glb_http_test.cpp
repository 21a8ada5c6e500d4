// POST /v1/vertex-colors answering a GLB over real HTTP (the lightcast-server binary): chosen by
// Accept or vertex_output.format, with its Content-Type, Vary: Accept and the CLI's bytes.
#include <gtest/gtest.h>
#include <httplib.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "server_process.h"
#include "shared_server.h"
#include "vary.h"

namespace lightcast::testing {
namespace {

const std::string kScene =
    R"({"lights": [{"type": "point", "position": [1, 2, 3]}],
        "objects": [{"name": "ball", "primitive": {"type": "sphere", "segments": 16, "rings": 8}}]})";

class GlbHttpTest : public SharedServerTest<GlbHttpTest> {};

TEST_F(GlbHttpTest, AcceptChoosesTheGlbWithTheClisBytes) {
  auto r = client->Post("/v1/vertex-colors", {{"Accept", "model/gltf-binary"}}, kScene,
                        "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "model/gltf-binary");
  EXPECT_TRUE(varies_on(*r, "Accept"));
  EXPECT_EQ(r->get_header_value("Content-Encoding"), "");  // binary: sent as it is
  EXPECT_EQ(r->body.substr(0, 4), "glTF");
  // The CLI writes the same file for -o OUT.glb.
  const auto dir = std::filesystem::temp_directory_path() / "lightcast_glb_http";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "scene.json") << kScene;
  const std::string cmd = std::string(LIGHTCAST_CLI) + " vertex-colors " +
                          (dir / "scene.json").string() + " -o " + (dir / "out.glb").string() +
                          cli_threads();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(r->body, read_file((dir / "out.glb").string()));
}

TEST_F(GlbHttpTest, InfoListsTheFormats) {
  auto r = client->Get("/v1/info");
  ASSERT_TRUE(r);
  EXPECT_NE(r->body.find(R"("vertex_formats":["json","glb"])"), std::string::npos) << r->body;
}

TEST_F(GlbHttpTest, JsonStaysTheDefault) {
  for (const char* accept :
       {"", "*/*", "application/json", "application/json, model/gltf-binary"}) {
    httplib::Headers headers;
    if (*accept) headers.emplace("Accept", accept);
    auto r = client->Post("/v1/vertex-colors", headers, kScene, "application/json");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << accept;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/json") << accept;
    EXPECT_TRUE(varies_on(*r, "Accept")) << accept;
  }
}

TEST_F(GlbHttpTest, TheScenesFormatWinsOverAccept) {
  const std::string glb =
      R"({"vertex_output": {"format": "glb"}, "objects": [{"primitive": {"type": "box"}}]})";
  auto r =
      client->Post("/v1/vertex-colors", {{"Accept", "application/json"}}, glb, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "model/gltf-binary");
  const std::string json =
      R"({"vertex_output": {"format": "json"}, "objects": [{"primitive": {"type": "box"}}]})";
  r = client->Post("/v1/vertex-colors", {{"Accept", "model/gltf-binary"}}, json,
                   "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
  // Even an Accept that allows neither: the scene said what it wants.
  r = client->Post("/v1/vertex-colors", {{"Accept", "text/html"}}, glb, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
}

TEST_F(GlbHttpTest, AnAcceptAllowingNeitherIs406) {
  auto r = client->Post("/v1/vertex-colors", {{"Accept", "text/html"}}, kScene, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 406);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
  EXPECT_NE(r->body.find("\"not_acceptable\""), std::string::npos) << r->body;
  EXPECT_TRUE(varies_on(*r, "Accept"));
  // Validation does not look at it.
  r = client->Post("/v1/validate", {{"Accept", "text/html"}}, kScene, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
}

}  // namespace
}  // namespace lightcast::testing
