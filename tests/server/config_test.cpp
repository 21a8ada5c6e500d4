// lightcast-server's configuration: flags, their LIGHTCAST_* twins, precedence, refusals.
#include "server/config.h"

#include <gtest/gtest.h>

namespace lightcast::server {
namespace {

ConfigResult parse(std::vector<std::string> args, std::map<std::string, std::string> env = {}) {
  return parse_config(args, env);
}

TEST(ServerConfig, DefaultsAreTheDocumentedOnes) {
  auto r = parse({});
  ASSERT_TRUE(r.config) << r.error;
  EXPECT_EQ(r.config->host, "0.0.0.0");
  EXPECT_EQ(r.config->port, 8080);
  EXPECT_EQ(r.config->workers, 0u);
  EXPECT_EQ(r.config->queue, 64u);
  EXPECT_EQ(r.config->max_body_bytes, size_t{256} << 20);
  EXPECT_EQ(r.config->deadline.count(), 60000);
  EXPECT_TRUE(r.config->cors_origins.empty());
  EXPECT_EQ(r.config->log_level, LogLevel::info);
  EXPECT_EQ(r.config->limits.max_lights, api::Limits{}.max_lights);
}

TEST(ServerConfig, FlagsWinOverEnvironment) {
  auto r = parse({"--port", "9000", "--queue=3"},
                 {{"LIGHTCAST_PORT", "7000"}, {"LIGHTCAST_WORKERS", "5"}, {"PATH", "/bin"}});
  ASSERT_TRUE(r.config) << r.error;
  EXPECT_EQ(r.config->port, 9000);
  EXPECT_EQ(r.config->workers, 5u);
  EXPECT_EQ(r.config->queue, 3u);
}

TEST(ServerConfig, EveryLimitIsSettable) {
  auto r =
      parse({"--max-body-bytes", "2M",   "--max-pixels",       "1000000", "--max-width",   "2000",
             "--max-height",     "1000", "--max-samples",      "4",       "--max-lights",  "8",
             "--max-vertices",   "1000", "--max-triangles",    "2000",    "--max-objects", "3",
             "--deadline-ms",    "1500", "--drain-timeout-ms", "700"});
  ASSERT_TRUE(r.config) << r.error;
  const auto& c = *r.config;
  EXPECT_EQ(c.max_body_bytes, size_t{2} << 20);
  EXPECT_EQ(c.limits.max_pixels, 1000000u);
  EXPECT_EQ(c.limits.max_width, 2000);
  EXPECT_EQ(c.limits.max_height, 1000);
  EXPECT_EQ(c.limits.max_samples, 4);
  EXPECT_EQ(c.limits.max_lights, 8u);
  EXPECT_EQ(c.limits.max_vertices, 1000u);
  EXPECT_EQ(c.limits.max_triangles, 2000u);
  EXPECT_EQ(c.limits.max_objects, 3u);
  EXPECT_EQ(c.deadline.count(), 1500);
  EXPECT_EQ(c.drain_timeout.count(), 700);
}

TEST(ServerConfig, HardeningLimitsHaveTheirDefaultsAndAreSettable) {
  auto d = parse({});
  ASSERT_TRUE(d.config) << d.error;
  EXPECT_EQ(d.config->limits.max_request_memory, size_t{1536} << 20);
  EXPECT_EQ(d.config->max_body_memory, size_t{512} << 20);
  EXPECT_EQ(d.config->header_timeout.count(), 10000);
  EXPECT_EQ(d.config->body_timeout.count(), 60000);
  EXPECT_EQ(d.config->answer_timeout.count(), 60000);
  EXPECT_EQ(d.config->max_header_bytes, size_t{64} << 10);
  EXPECT_EQ(d.config->max_parts, 1024u);
  EXPECT_EQ(d.config->max_connections, 0u);
  EXPECT_EQ(d.config->max_waiting_connections, 256u);
  auto r = parse({"--max-request-memory", "2G", "--max-body-memory", "300M", "--header-timeout-ms",
                  "500", "--body-timeout-ms", "600", "--answer-timeout-ms", "700",
                  "--max-header-bytes", "8k", "--max-parts", "9", "--max-connections", "100",
                  "--max-waiting-connections", "10"});
  ASSERT_TRUE(r.config) << r.error;
  EXPECT_EQ(r.config->limits.max_request_memory, size_t{2} << 30);
  EXPECT_EQ(r.config->max_body_memory, size_t{300} << 20);
  EXPECT_EQ(r.config->header_timeout.count(), 500);
  EXPECT_EQ(r.config->body_timeout.count(), 600);
  EXPECT_EQ(r.config->answer_timeout.count(), 700);
  EXPECT_EQ(r.config->max_header_bytes, size_t{8} << 10);
  EXPECT_EQ(r.config->max_parts, 9u);
  EXPECT_EQ(r.config->max_connections, 100u);
  EXPECT_EQ(r.config->max_waiting_connections, 10u);
}

TEST(ServerConfig, SettingsThatCannotWorkTogetherAreRefused) {
  // A body at its limit could never be held.
  auto r = parse({"--max-body-bytes", "600M", "--max-body-memory", "512M"});
  EXPECT_FALSE(r.config);
  EXPECT_NE(r.error.find("max-body-memory"), std::string::npos) << r.error;
  // Sockets numbered 1024 or more get a 500 from cpp-httplib: connections are bounded below it.
  r = parse({"--max-connections", "700", "--max-waiting-connections", "300"});
  EXPECT_FALSE(r.config);
  EXPECT_NE(r.error.find("960"), std::string::npos) << r.error;
  r = parse({"--max-connections", "700", "--max-waiting-connections", "260"});
  EXPECT_TRUE(r.config) << r.error;
}

TEST(ServerConfig, CorsOrigins) {
  auto r = parse({}, {{"LIGHTCAST_CORS_ORIGINS", "https://a.example, http://localhost:3000"}});
  ASSERT_TRUE(r.config) << r.error;
  EXPECT_EQ(r.config->cors_origins,
            (std::vector<std::string>{"https://a.example", "http://localhost:3000"}));
  r = parse({"--cors-origins", "*"});
  ASSERT_TRUE(r.config);
  EXPECT_EQ(r.config->cors_origins, std::vector<std::string>{"*"});
  EXPECT_FALSE(parse({"--cors-origins", "*,https://a.example"}).config);
  EXPECT_FALSE(parse({"--cors-origins", "a.example"}).config);
  EXPECT_FALSE(parse({"--cors-origins", "https://a.example/"}).config);
}

TEST(ServerConfig, PlaygroundIsOnUnlessTurnedOff) {
  auto r = parse({});
  ASSERT_TRUE(r.config) << r.error;
  EXPECT_TRUE(r.config->playground);
  r = parse({"--playground", "off"});
  ASSERT_TRUE(r.config) << r.error;
  EXPECT_FALSE(r.config->playground);
  r = parse({}, {{"LIGHTCAST_PLAYGROUND", "off"}});
  ASSERT_TRUE(r.config) << r.error;
  EXPECT_FALSE(r.config->playground);
  // The flag wins over the variable.
  r = parse({"--playground", "on"}, {{"LIGHTCAST_PLAYGROUND", "off"}});
  ASSERT_TRUE(r.config) << r.error;
  EXPECT_TRUE(r.config->playground);
}

TEST(ServerConfig, BadValuesAreRefusedNamingTheFlagOrVariable) {
  struct Bad {
    std::vector<std::string> args;
    std::map<std::string, std::string> env;
    std::string named;
  };
  const Bad bad[] = {
      {{"--port", "70000"}, {}, "--port"},
      {{"--port", "-1"}, {}, "--port"},
      {{"--port", "80x"}, {}, "--port"},
      {{"--port"}, {}, "--port"},
      {{"--workers", "many"}, {}, "--workers"},
      {{"--max-samples", "65"}, {}, "--max-samples"},
      {{"--max-lights", "0"}, {}, "--max-lights"},
      {{"--max-body-bytes", "12"}, {}, "--max-body-bytes"},
      {{"--deadline-ms", "0"}, {}, "--deadline-ms"},
      {{"--log-level", "loud"}, {}, "--log-level"},
      {{"--playground", "yes"}, {}, "--playground"},
      {{}, {{"LIGHTCAST_PLAYGROUND", "1"}}, "LIGHTCAST_PLAYGROUND"},
      {{"--colour", "red"}, {}, "--colour"},
      {{"stray"}, {}, "stray"},
      {{}, {{"LIGHTCAST_PORT", "tcp://10.0.0.1:8080"}}, "LIGHTCAST_PORT"},
      {{}, {{"LIGHTCAST_LOG_LEVEL", ""}}, "LIGHTCAST_LOG_LEVEL"},
      {{}, {{"LIGHTCAST_WORKRES", "4"}}, "LIGHTCAST_WORKRES"},
  };
  for (const auto& b : bad) {
    auto r = parse(b.args, b.env);
    EXPECT_FALSE(r.config) << b.named;
    EXPECT_NE(r.error.find(b.named), std::string::npos) << r.error;
  }
}

TEST(ServerConfig, HelpNamesEveryFlagAndVariable) {
  const std::string help = config_help();
  for (const char* name :
       {"--host", "LIGHTCAST_HOST", "--port", "LIGHTCAST_PORT", "--workers", "--render-threads",
        "--queue", "--max-body-bytes", "--max-pixels", "--max-triangles", "--max-lights",
        "--max-samples", "--deadline-ms", "--drain-timeout-ms", "--cors-origins", "--log-level",
        "--playground", "LIGHTCAST_PLAYGROUND"})
    EXPECT_NE(help.find(name), std::string::npos) << name;
  EXPECT_TRUE(parse({"--help"}).help);
}

}  // namespace
}  // namespace lightcast::server
