// The bad-input corpus (tests/bad-input/cases.json, made by make-corpus.py) against the real
// server: each malformed request gets its 4xx, a JSON error with its code and, where the fault
// is in one field, the JSON Pointer of that field; and the server still answers afterwards.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "server_process.h"

namespace lightcast::testing {
namespace {

using nlohmann::json;

const std::string kCorpus = std::string(LIGHTCAST_SOURCE_DIR) + "/tests/bad-input/";

TEST(BadInputCorpus, EveryCaseGetsItsErrorAndTheServerSurvives) {
  const json manifest = json::parse(read_file(kCorpus + "cases.json"));
  ASSERT_GE(manifest["cases"].size(), 40u);
  ServerProcess server(
      {"--max-body-bytes", std::to_string(manifest["max_body_bytes"].get<size_t>())});
  auto client = server.client();
  for (const auto& c : manifest["cases"]) {
    const std::string name = c["name"];
    std::string body;
    if (c.contains("generate"))
      body.assign(c["generate"]["count"].get<size_t>(),
                  c["generate"]["byte"].get<std::string>()[0]);
    else
      body = read_file(kCorpus + c["file"].get<std::string>());
    auto r =
        client->Post(c["endpoint"].get<std::string>(), body, c["content_type"].get<std::string>());
    ASSERT_TRUE(r) << name << ": no answer (" << httplib::to_string(r.error()) << ")\n"
                   << server.log();
    if (c.contains("status")) {
      EXPECT_EQ(r->status, c["status"].get<int>()) << name << ": " << r->body;
    } else {
      EXPECT_TRUE(r->status >= 400 && r->status < 500) << name << ": " << r->body;
    }
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/json") << name;
    const json answer = json::parse(r->body, nullptr, false);
    ASSERT_TRUE(answer.is_object() && answer.contains("error")) << name << ": " << r->body;
    const json& error = answer["error"];
    if (c.contains("code")) {
      EXPECT_EQ(error["code"], c["code"]) << name << ": " << r->body;
    }
    EXPECT_TRUE(error["message"].is_string() && !error["message"].get<std::string>().empty())
        << name;
    if (c.contains("path")) {
      EXPECT_EQ(error.value("path", std::string()), c["path"].get<std::string>())
          << name << ": " << r->body;
    }
    // Still alive after each one, on a fresh connection.
    auto health = server.client()->Get("/v1/health");
    ASSERT_TRUE(health) << "the server died after " << name << "\n" << server.log();
    ASSERT_EQ(health->status, 200) << name;
  }
  // And it renders correctly afterwards: nothing leaked from the bad requests.
  auto r = client->Post("/v1/vertex-colors",
                        R"({"lights":[{}],"objects":[{"mesh":{"positions":[0,0,0,1,0,0,0,1,0]}}]})",
                        "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(server.stop(SIGTERM), 0);
}

}  // namespace
}  // namespace lightcast::testing
