// lightcast-server's configuration: command-line flags and LIGHTCAST_* environment variables.
// Every flag has an environment twin; flags win. Bad values are refused before anything starts.
#pragma once

#include <chrono>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "api/limits.h"

namespace lightcast::server {

enum class LogLevel { debug, info, warn, error };

struct ServerConfig {
  std::string host = "0.0.0.0";
  int port = 8080;              // 0: an ephemeral port, printed in the "listening" log line
  unsigned workers = 0;         // requests computed at once; 0: the CPU limit of the container
  unsigned render_threads = 0;  // threads of the shared render arena; 0: the CPU limit
  size_t queue = 64;            // requests waiting for a worker beyond those; more get 503
  size_t max_body_bytes = size_t{256} << 20;
  api::Limits limits;
  std::chrono::milliseconds deadline{60000};       // a request still computing after this: 504
  std::chrono::milliseconds drain_timeout{25000};  // SIGTERM: how long in-flight work may finish
  std::chrono::seconds keep_alive_timeout{5};
  std::chrono::seconds read_timeout{30};  // a client that stops sending for this long is dropped
  // Totals, not per receive: a client trickling bytes is dropped when they run out.
  std::chrono::milliseconds header_timeout{10000};  // request line and headers
  std::chrono::milliseconds body_timeout{60000};    // the body (then 408)
  std::chrono::milliseconds answer_timeout{60000};  // writing the answer
  size_t max_header_bytes = 64 * 1024;              // request line and headers together
  // Bytes of request bodies held at once, all connections together (received, waiting for a
  // worker or computing); a body that does not fit gets 503. At least max_body_bytes.
  size_t max_body_memory = size_t{512} << 20;
  size_t max_parts = 1024;  // multipart parts per request
  // The geometry store (POST /v1/meshes) and the caches derived from it, together: an LRU.
  size_t store_bytes = size_t{256} << 20;
  // Connections served at once (one thread each) and connections waiting for one; beyond
  // those a connection gets 503 at once. 0: 512.
  size_t max_connections = 0;
  size_t max_waiting_connections = 256;
  std::vector<std::string> cors_origins;  // exact origins, or the single entry "*"
  LogLevel log_level = LogLevel::info;
  bool playground = true;     // GET / and /playground/*: the page of issue 15
  bool health_check = false;  // --health-check: GET /v1/health on host:port, exit 0 if it answers
};

// What parse_config found: a configuration, a request for --help/--version, or a problem.
struct ConfigResult {
  std::optional<ServerConfig> config;
  bool help = false;
  bool version = false;
  std::string error;  // names the flag or variable and the value
};

// `args` are argv[1..]; `env` the process environment (only LIGHTCAST_* names are read, and an
// unknown LIGHTCAST_* name is an error: a typo must not silently run with a default).
ConfigResult parse_config(const std::vector<std::string>& args,
                          const std::map<std::string, std::string>& env);

// The --help text: every flag, its variable, its default.
std::string config_help();

// The process environment as a map.
std::map<std::string, std::string> process_environment();

const char* log_level_name(LogLevel level);

}  // namespace lightcast::server
