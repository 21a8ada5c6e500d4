// The real lightcast-server binary as a child process on an ephemeral 127.0.0.1 port.
#pragma once

#include <httplib.h>
#include <sys/types.h>

#include <memory>
#include <string>
#include <vector>

namespace lightcast::testing {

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
