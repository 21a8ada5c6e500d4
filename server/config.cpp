#include "server/config.h"

#include <charconv>
#include <cstdlib>
#include <functional>
#include <limits>
#include <sstream>

extern char** environ;

namespace lightcast::server {
namespace {

// One configurable value: its flag, its variable, what it means, and how a string sets it.
// `set` returns an error message ("" when the value is good).
struct Option {
  const char* flag;  // without the leading "--"
  const char* env;
  const char* value_name;
  const char* help;
  std::function<std::string(ServerConfig&, const std::string&)> set;
  std::function<std::string(const ServerConfig&)> show;  // the default, for --help
};

std::optional<unsigned long long> parse_unsigned(const std::string& text) {
  unsigned long long value = 0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || text.empty()) return std::nullopt;
  return value;
}

// A byte count with an optional binary suffix: 1048576, 1024k, 256M, 1G.
std::optional<unsigned long long> parse_bytes(std::string text) {
  unsigned long long scale = 1;
  if (!text.empty()) {
    switch (text.back()) {
      case 'k':
      case 'K':
        scale = 1ull << 10;
        break;
      case 'm':
      case 'M':
        scale = 1ull << 20;
        break;
      case 'g':
      case 'G':
        scale = 1ull << 30;
        break;
      default:
        break;
    }
    if (scale != 1) text.pop_back();
  }
  auto value = parse_unsigned(text);
  if (!value || *value > std::numeric_limits<unsigned long long>::max() / scale)
    return std::nullopt;
  return *value * scale;
}

template <class T>
std::function<std::string(ServerConfig&, const std::string&)> integer(T ServerConfig::*field,
                                                                      unsigned long long lo,
                                                                      unsigned long long hi) {
  return [=](ServerConfig& c, const std::string& text) -> std::string {
    auto v = parse_unsigned(text);
    if (!v || *v < lo || *v > hi)
      return "must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi);
    c.*field = static_cast<T>(*v);
    return "";
  };
}

template <class T>
std::function<std::string(ServerConfig&, const std::string&)> limit(T api::Limits::*field,
                                                                    unsigned long long hi) {
  return [=](ServerConfig& c, const std::string& text) -> std::string {
    auto v = parse_bytes(text);
    if (!v || *v < 1 || *v > hi) return "must be an integer from 1 to " + std::to_string(hi);
    c.limits.*field = static_cast<T>(*v);
    return "";
  };
}

std::function<std::string(ServerConfig&, const std::string&)> milliseconds(
    std::chrono::milliseconds ServerConfig::*field) {
  return [=](ServerConfig& c, const std::string& text) -> std::string {
    auto v = parse_unsigned(text);
    if (!v || *v < 1 || *v > 86'400'000ull) return "must be milliseconds from 1 to 86400000";
    c.*field = std::chrono::milliseconds(*v);
    return "";
  };
}

std::function<std::string(ServerConfig&, const std::string&)> seconds(
    std::chrono::seconds ServerConfig::*field) {
  return [=](ServerConfig& c, const std::string& text) -> std::string {
    auto v = parse_unsigned(text);
    if (!v || *v < 1 || *v > 3600) return "must be seconds from 1 to 3600";
    c.*field = std::chrono::seconds(*v);
    return "";
  };
}

std::string set_cors(ServerConfig& c, const std::string& text) {
  c.cors_origins.clear();
  std::stringstream in(text);
  std::string origin;
  while (std::getline(in, origin, ',')) {
    while (!origin.empty() && origin.front() == ' ') origin.erase(origin.begin());
    while (!origin.empty() && origin.back() == ' ') origin.pop_back();
    if (origin.empty()) continue;
    if (origin != "*" && origin.find("://") == std::string::npos)
      return "each origin must be * or scheme://host[:port], got \"" + origin + "\"";
    if (origin.back() == '/')
      return "an origin has no path (drop the trailing /): \"" + origin + "\"";
    c.cors_origins.push_back(origin);
  }
  if (c.cors_origins.size() > 1) {
    for (const auto& o : c.cors_origins)
      if (o == "*") return "* cannot be combined with other origins";
  }
  return "";
}

std::string set_log_level(ServerConfig& c, const std::string& text) {
  if (text == "debug")
    c.log_level = LogLevel::debug;
  else if (text == "info")
    c.log_level = LogLevel::info;
  else if (text == "warn")
    c.log_level = LogLevel::warn;
  else if (text == "error")
    c.log_level = LogLevel::error;
  else
    return "must be one of debug, info, warn, error";
  return "";
}

std::string set_playground(ServerConfig& c, const std::string& text) {
  if (text == "on")
    c.playground = true;
  else if (text == "off")
    c.playground = false;
  else
    return "must be on or off";
  return "";
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
  return s.empty() ? "none" : s;
}

std::string num(unsigned long long v) {
  return std::to_string(v);
}

const std::vector<Option>& options() {
  static const std::vector<Option> table = {
      {"host", "LIGHTCAST_HOST", "ADDR", "address to listen on",
       [](ServerConfig& c, const std::string& t) -> std::string {
         if (t.empty() || t.size() > 255) return "must be a host name or IP address";
         c.host = t;
         return "";
       },
       [](const ServerConfig& c) { return c.host; }},
      {"port", "LIGHTCAST_PORT", "N", "TCP port (0: any free port, logged at start)",
       integer(&ServerConfig::port, 0, 65535), [](const ServerConfig& c) { return num(c.port); }},
      {"workers", "LIGHTCAST_WORKERS", "N",
       "requests computed at once (0: the CPU limit of the cgroup, else the cores)",
       integer(&ServerConfig::workers, 0, 1024),
       [](const ServerConfig& c) { return num(c.workers); }},
      {"render-threads", "LIGHTCAST_RENDER_THREADS", "N",
       "threads of the render arena shared by all requests (0: the CPU limit)",
       integer(&ServerConfig::render_threads, 0, 1024),
       [](const ServerConfig& c) { return num(c.render_threads); }},
      {"queue", "LIGHTCAST_QUEUE", "N",
       "requests that may wait for a worker; beyond that: 503 with Retry-After",
       integer(&ServerConfig::queue, 0, 100000),
       [](const ServerConfig& c) { return num(c.queue); }},
      {"max-body-bytes", "LIGHTCAST_MAX_BODY_BYTES", "BYTES",
       "largest request body (suffix k, M, G allowed); larger: 413 before it is read",
       [](ServerConfig& c, const std::string& t) -> std::string {
         auto v = parse_bytes(t);
         if (!v || *v < 1024 || *v > (1ull << 34)) return "must be bytes from 1024 to 16G";
         c.max_body_bytes = *v;
         return "";
       },
       [](const ServerConfig& c) { return num(c.max_body_bytes); }},
      {"max-width", "LIGHTCAST_MAX_WIDTH", "N", "largest image width",
       limit(&api::Limits::max_width, 1 << 20),
       [](const ServerConfig& c) { return num(c.limits.max_width); }},
      {"max-height", "LIGHTCAST_MAX_HEIGHT", "N", "largest image height",
       limit(&api::Limits::max_height, 1 << 20),
       [](const ServerConfig& c) { return num(c.limits.max_height); }},
      {"max-pixels", "LIGHTCAST_MAX_PIXELS", "N", "largest width * height",
       limit(&api::Limits::max_pixels, 1ull << 32),
       [](const ServerConfig& c) { return num(c.limits.max_pixels); }},
      {"max-samples", "LIGHTCAST_MAX_SAMPLES", "N", "most samples per pixel (at most 64)",
       limit(&api::Limits::max_samples, 64),
       [](const ServerConfig& c) { return num(c.limits.max_samples); }},
      {"max-lights", "LIGHTCAST_MAX_LIGHTS", "N", "most lights in a scene",
       limit(&api::Limits::max_lights, 4096),
       [](const ServerConfig& c) { return num(c.limits.max_lights); }},
      {"max-vertices", "LIGHTCAST_MAX_VERTICES", "N", "most input vertices, all objects together",
       limit(&api::Limits::max_vertices, 1ull << 31),
       [](const ServerConfig& c) { return num(c.limits.max_vertices); }},
      {"max-triangles", "LIGHTCAST_MAX_TRIANGLES", "N", "most triangles after tessellation",
       limit(&api::Limits::max_triangles, 1ull << 31),
       [](const ServerConfig& c) { return num(c.limits.max_triangles); }},
      {"max-objects", "LIGHTCAST_MAX_OBJECTS", "N", "most objects in a scene",
       limit(&api::Limits::max_objects, 1ull << 20),
       [](const ServerConfig& c) { return num(c.limits.max_objects); }},
      {"max-request-memory", "LIGHTCAST_MAX_REQUEST_MEMORY", "BYTES",
       "most memory one request may use, estimated before it computes (suffix k, M, G); "
       "over it: 413",
       [](ServerConfig& c, const std::string& t) -> std::string {
         auto v = parse_bytes(t);
         if (!v || *v < (1ull << 20) || *v > (1ull << 40)) return "must be bytes from 1M to 1024G";
         c.limits.max_request_memory = *v;
         return "";
       },
       [](const ServerConfig& c) { return num(c.limits.max_request_memory); }},
      {"deadline-ms", "LIGHTCAST_DEADLINE_MS", "MS",
       "a request still computing after this is abandoned with 504",
       milliseconds(&ServerConfig::deadline),
       [](const ServerConfig& c) { return num(c.deadline.count()); }},
      {"drain-timeout-ms", "LIGHTCAST_DRAIN_TIMEOUT_MS", "MS",
       "on SIGTERM/SIGINT, how long in-flight requests may take to finish",
       milliseconds(&ServerConfig::drain_timeout),
       [](const ServerConfig& c) { return num(c.drain_timeout.count()); }},
      {"keep-alive-timeout", "LIGHTCAST_KEEP_ALIVE_TIMEOUT", "S",
       "seconds an idle keep-alive connection is kept", seconds(&ServerConfig::keep_alive_timeout),
       [](const ServerConfig& c) { return num(c.keep_alive_timeout.count()); }},
      {"read-timeout", "LIGHTCAST_READ_TIMEOUT", "S",
       "seconds a client may pause while sending a request", seconds(&ServerConfig::read_timeout),
       [](const ServerConfig& c) { return num(c.read_timeout.count()); }},
      {"header-timeout-ms", "LIGHTCAST_HEADER_TIMEOUT_MS", "MS",
       "total time for a request's line and headers", milliseconds(&ServerConfig::header_timeout),
       [](const ServerConfig& c) { return num(c.header_timeout.count()); }},
      {"body-timeout-ms", "LIGHTCAST_BODY_TIMEOUT_MS", "MS",
       "total time for a request's body; slower: 408", milliseconds(&ServerConfig::body_timeout),
       [](const ServerConfig& c) { return num(c.body_timeout.count()); }},
      {"answer-timeout-ms", "LIGHTCAST_ANSWER_TIMEOUT_MS", "MS", "total time for writing an answer",
       milliseconds(&ServerConfig::answer_timeout),
       [](const ServerConfig& c) { return num(c.answer_timeout.count()); }},
      {"max-header-bytes", "LIGHTCAST_MAX_HEADER_BYTES", "BYTES",
       "most bytes of a request's line and headers together",
       [](ServerConfig& c, const std::string& t) -> std::string {
         auto v = parse_bytes(t);
         if (!v || *v < 1024 || *v > (16ull << 20)) return "must be bytes from 1024 to 16M";
         c.max_header_bytes = *v;
         return "";
       },
       [](const ServerConfig& c) { return num(c.max_header_bytes); }},
      {"max-body-memory", "LIGHTCAST_MAX_BODY_MEMORY", "BYTES",
       "most bytes of request bodies held at once, all requests together (at least "
       "max-body-bytes); a body that does not fit: 503",
       [](ServerConfig& c, const std::string& t) -> std::string {
         auto v = parse_bytes(t);
         if (!v || *v < 1024 || *v > (1ull << 40)) return "must be bytes from 1024 to 1024G";
         c.max_body_memory = *v;
         return "";
       },
       [](const ServerConfig& c) { return num(c.max_body_memory); }},
      {"store-bytes", "LIGHTCAST_STORE_BYTES", "BYTES",
       "most bytes of stored geometry (POST /v1/meshes) and of what is cached from it (loaded "
       "models, shaded meshes, visibility), together; least recently used goes first (0: no "
       "store)",
       [](ServerConfig& c, const std::string& t) -> std::string {
         auto v = parse_bytes(t);
         if (!v || *v > (1ull << 40)) return "must be bytes from 0 to 1024G";
         c.store_bytes = *v;
         return "";
       },
       [](const ServerConfig& c) { return num(c.store_bytes); }},
      {"max-parts", "LIGHTCAST_MAX_PARTS", "N", "most parts of a multipart request",
       integer(&ServerConfig::max_parts, 1, 1u << 20),
       [](const ServerConfig& c) { return num(c.max_parts); }},
      {"max-connections", "LIGHTCAST_MAX_CONNECTIONS", "N",
       "connections served at once, one thread each (0: 512)",
       integer(&ServerConfig::max_connections, 0, 768),
       [](const ServerConfig& c) { return num(c.max_connections); }},
      {"max-waiting-connections", "LIGHTCAST_MAX_WAITING_CONNECTIONS", "N",
       "connections that may wait for a thread; more get 503 at once",
       integer(&ServerConfig::max_waiting_connections, 0, 100000),
       [](const ServerConfig& c) { return num(c.max_waiting_connections); }},
      {"cors-origins", "LIGHTCAST_CORS_ORIGINS", "LIST",
       "origins browsers may call from, comma-separated, or *", set_cors,
       [](const ServerConfig& c) { return join(c.cors_origins); }},
      {"playground", "LIGHTCAST_PLAYGROUND", "on|off",
       "the playground page at GET / and /playground/ (the page only calls this server's API)",
       set_playground,
       [](const ServerConfig& c) { return std::string(c.playground ? "on" : "off"); }},
      {"log-level", "LIGHTCAST_LOG_LEVEL", "LEVEL", "debug, info, warn or error", set_log_level,
       [](const ServerConfig& c) { return std::string(log_level_name(c.log_level)); }},
  };
  return table;
}

}  // namespace

const char* log_level_name(LogLevel level) {
  switch (level) {
    case LogLevel::debug:
      return "debug";
    case LogLevel::info:
      return "info";
    case LogLevel::warn:
      return "warn";
    case LogLevel::error:
      return "error";
  }
  return "info";
}

ConfigResult parse_config(const std::vector<std::string>& args,
                          const std::map<std::string, std::string>& env) {
  ConfigResult result;
  ServerConfig config;
  // Environment first, so that flags win.
  for (const auto& [name, value] : env) {
    if (name.rfind("LIGHTCAST_", 0) != 0) continue;
    const Option* found = nullptr;
    for (const auto& o : options())
      if (name == o.env) found = &o;
    if (!found) {
      result.error = "unknown environment variable " + name + " (see --help for the known ones)";
      return result;
    }
    if (auto problem = found->set(config, value); !problem.empty()) {
      result.error = name + "=\"" + value + "\": " + problem;
      return result;
    }
  }
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "--help" || arg == "-h") {
      result.help = true;
      return result;
    }
    if (arg == "--version") {
      result.version = true;
      return result;
    }
    if (arg == "--health-check") {
      config.health_check = true;
      continue;
    }
    if (arg.rfind("--", 0) != 0) {
      result.error = "unexpected argument \"" + arg + "\" (see --help)";
      return result;
    }
    std::string name = arg.substr(2), value;
    bool has_value = false;
    if (auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name.resize(eq);
      has_value = true;
    }
    const Option* found = nullptr;
    for (const auto& o : options())
      if (name == o.flag) found = &o;
    if (!found) {
      result.error = "unknown option --" + name + " (see --help)";
      return result;
    }
    if (!has_value) {
      if (i + 1 >= args.size()) {
        result.error = "--" + name + " needs a value";
        return result;
      }
      value = args[++i];
    }
    if (auto problem = found->set(config, value); !problem.empty()) {
      result.error = "--" + name + " \"" + value + "\": " + problem;
      return result;
    }
  }
  // Checks across options.
  if (config.max_body_memory < config.max_body_bytes) {
    result.error = "max-body-memory (" + std::to_string(config.max_body_memory) +
                   ") must be at least max-body-bytes (" + std::to_string(config.max_body_bytes) +
                   "), or a body at the limit could never be received";
    return result;
  }
  // cpp-httplib refuses sockets numbered FD_SETSIZE (1024) or above with a 500: every
  // connection, waiting or served, holds one.
  const size_t connections =
      config.max_connections == 0 ? config.workers + config.queue + 64 : config.max_connections;
  if (connections + config.max_waiting_connections > 960) {
    result.error = "max-connections (" + std::to_string(connections) +
                   ") + max-waiting-connections (" +
                   std::to_string(config.max_waiting_connections) +
                   ") must be at most 960 (the HTTP library's socket limit, with room for the "
                   "process's own files); max-connections 0 means 512";
    return result;
  }
  result.config = std::move(config);
  return result;
}

std::string config_help() {
  std::ostringstream out;
  out << "usage: lightcast-server [options]\n\n"
         "The lightcast HTTP service (API: GET /openapi.json). Every option can also be set by\n"
         "its environment variable; a flag wins over the variable. Bad values stop the server\n"
         "before it listens, with exit code 2.\n\n";
  const ServerConfig defaults;
  for (const auto& o : options()) {
    std::string left = std::string("  --") + o.flag + " " + o.value_name;
    out << left;
    out << std::string(left.size() < 30 ? 30 - left.size() : 1, ' ') << o.help << "\n"
        << std::string(30, ' ') << o.env << ", default " << o.show(defaults) << "\n";
  }
  out << "  --health-check              GET /v1/health on --host/--port and exit 0 if it answers\n"
         "                              (for container HEALTHCHECKs; 127.0.0.1 when host is "
         "0.0.0.0)\n"
         "  --help                      this text\n"
         "  --version                   the version\n\n"
         "Signals: SIGTERM or SIGINT stop accepting connections, turn /v1/ready to 503, let\n"
         "in-flight requests finish within --drain-timeout-ms and exit 0.\n";
  return out.str();
}

std::map<std::string, std::string> process_environment() {
  std::map<std::string, std::string> env;
  for (char** e = environ; e && *e; ++e) {
    std::string entry(*e);
    auto eq = entry.find('=');
    if (eq != std::string::npos) env[entry.substr(0, eq)] = entry.substr(eq + 1);
  }
  return env;
}

}  // namespace lightcast::server
