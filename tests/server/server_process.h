// The real lightcast-server binary as a child process on an ephemeral 127.0.0.1 port.
#pragma once

#include <httplib.h>
#include <sys/types.h>

#include <memory>
#include <string>
#include <vector>

namespace lightcast::testing {

// Whether this build runs under ASan or TSan (the asan and tsan presets), where the same render
// takes 10 to 30 times longer: tests that need a render seconds long make a smaller one.
#if defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define LIGHTCAST_TEST_TSAN 1
#endif
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define LIGHTCAST_TEST_SANITIZED 1
#endif
#endif
#if defined(LIGHTCAST_TEST_SANITIZED)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif
// Under TSan the server and the CLI render on one thread (--render-threads 1, --threads 1):
// TBB is Debian's uninstrumented build, so TSan cannot see a parallel_for hand work over and
// back, and would report each such hand-over as a race (suppressed, but each report costs
// milliseconds, and a render makes thousands). The server's own threads (connections, workers,
// admission, the deadline watch, the drain) are what the TSan run is for.
#if defined(LIGHTCAST_TEST_TSAN)
inline constexpr bool kThreadSanitized = true;
#else
inline constexpr bool kThreadSanitized = false;
#endif
// " --threads 1" under TSan (see above), else nothing: for command lines of the CLI.
inline std::string cli_threads() {
  return kThreadSanitized ? " --threads 1" : "";
}

class ServerProcess {
 public:
  // Starts `lightcast-server --host 127.0.0.1 --port 0 <args>` with `env` added to the
  // environment, and waits for its "listening" log line. Throws if it does not come up.
  explicit ServerProcess(std::vector<std::string> args = {}, std::vector<std::string> env = {});
  ~ServerProcess();  // SIGKILL if still running

  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  std::unique_ptr<httplib::Client> client() const;

  // Sends `signal` and waits for the exit; the exit status (or 128 + signal if killed).
  int stop(int signal, int timeout_ms = 30000);
  // Everything the server wrote on stdout so far (its JSON log lines).
  std::string log() const;

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  std::string log_path_;
};

// Runs the binary to completion: exit status, stdout+stderr in `output`.
int run_server_binary(const std::vector<std::string>& args, const std::vector<std::string>& env,
                      std::string& output);

std::string read_file(const std::string& path);

}  // namespace lightcast::testing
