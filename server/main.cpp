// lightcast-server: the HTTP service. Configuration from flags and LIGHTCAST_* variables,
// signals for a graceful stop, everything else in Service.
#include <httplib.h>
#include <malloc.h>
#include <pthread.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <thread>

#include "api/scene_parser.h"
#include "lightcast/version.h"
#include "server/config.h"
#include "server/cpu_limit.h"
#include "server/log.h"
#include "server/service.h"

namespace {

using namespace lightcast::server;

// The container's CPU limit (cgroup v2 cpu.max or v1 CFS quota), else the cores.
unsigned cpu_count() {
  return default_thread_count();
}

// GET /v1/health on the configured port: the container HEALTHCHECK, without curl in the image.
int health_check(const ServerConfig& config) {
  const std::string host =
      config.host == "0.0.0.0" || config.host == "::" ? "127.0.0.1" : config.host;
  httplib::Client client(host, config.port == 0 ? 8080 : config.port);
  client.set_connection_timeout(2);
  client.set_read_timeout(2);
  auto res = client.Get("/v1/health");
  return res && res->status == 200 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  // glibc gives each new thread an arena of its own, up to 8 per core, and keeps their memory:
  // connection threads started under load grew RSS ~6% in a minute's soak, with no leak. Two
  // arenas per core keep that flat (soak: +0.2%) and the resident size 24 MiB lower.
  mallopt(M_ARENA_MAX, static_cast<int>(2 * std::max(1u, std::thread::hardware_concurrency())));
  std::vector<std::string> args(argv + 1, argv + argc);
  ConfigResult parsed = parse_config(args, process_environment());
  if (parsed.help) {
    std::fputs(config_help().c_str(), stdout);
    return 0;
  }
  if (parsed.version) {
    std::printf("lightcast-server %s\n", lightcast::kVersion);
    return 0;
  }
  if (!parsed.config) {
    Log(LogLevel::error, stderr)
        .write(LogLevel::error, "bad_configuration", {{"message", log_string(parsed.error)}});
    return 2;
  }
  ServerConfig config = std::move(*parsed.config);
  if (config.health_check) return health_check(config);

  if (config.workers == 0) config.workers = cpu_count();
  if (config.render_threads == 0) config.render_threads = cpu_count();

  // Signals are taken by one thread with sigwait, so no handler runs in the middle of anything.
  // A shell starting us in the background may have set SIGINT to ignored, and an ignored signal
  // never reaches sigwait.
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  Log log(config.log_level);
  lightcast::api::set_parser_buffer_retention(
      std::min<size_t>(config.max_body_bytes, size_t{64} << 20));
  Service service(config, log);
  const int port = service.bind();
  if (port < 0) {
    log.write(
        LogLevel::error, "bind_failed",
        {{"host", log_string(config.host)},
         {"port", log_number(static_cast<long long>(config.port))},
         {"message", log_string("cannot listen there (in use, or not an address of this host)")}});
    return 1;
  }
  log.write(LogLevel::info, "listening",
            {{"host", log_string(config.host)},
             {"port", log_number(static_cast<long long>(port))},
             {"version", log_string(lightcast::kVersion)},
             {"workers", log_number(static_cast<long long>(config.workers))},
             {"render_threads", log_number(static_cast<long long>(config.render_threads))},
             {"queue", log_number(static_cast<long long>(config.queue))}});

  std::thread signal_thread([&] {
    int signal = 0;
    sigwait(&signals, &signal);
    log.write(LogLevel::info, "signal",
              {{"signal", log_string(signal == SIGTERM ? "SIGTERM" : "SIGINT")}});
    service.stop();
  });
  const bool served = service.listen();
  // listen() also returns if the socket fails; make sure the signal thread can finish.
  pthread_kill(signal_thread.native_handle(), SIGTERM);
  signal_thread.join();
  log.write(LogLevel::info, "stopped", {});
  return served ? 0 : 1;
}
