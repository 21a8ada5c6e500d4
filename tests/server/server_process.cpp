#include "server_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace lightcast::testing {
namespace {

// A server that answers early (413) and closes while a test client still sends must not kill the
// test binary with SIGPIPE.
const bool kIgnoreSigpipe = [] {
  signal(SIGPIPE, SIG_IGN);
  return true;
}();

pid_t spawn(const std::vector<std::string>& args, const std::vector<std::string>& env,
            const std::string& out_path) {
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int fd = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    for (const auto& e : env) putenv(const_cast<char*>(e.c_str()));
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(LIGHTCAST_SERVER));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(LIGHTCAST_SERVER, argv.data());
    _exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid, int timeout_ms) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < until) {
    int status = 0;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  return -1;  // did not exit in time
}

std::string temp_path() {
  char path[] = "/tmp/lightcast-server-test-XXXXXX";
  const int fd = mkstemp(path);
  if (fd >= 0) close(fd);
  return path;
}

}  // namespace

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

ServerProcess::ServerProcess(std::vector<std::string> args, std::vector<std::string> env)
    : log_path_(temp_path()) {
  std::vector<std::string> all = {"--host", "127.0.0.1", "--port", "0"};
  all.insert(all.end(), args.begin(), args.end());
  if (kThreadSanitized && std::find(args.begin(), args.end(), "--render-threads") == args.end())
    all.insert(all.end(), {"--render-threads", "1"});  // see kThreadSanitized
  pid_ = spawn(all, env, log_path_);
  const std::regex listening(R"re("event":"listening".*"port":([0-9]+))re");
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < until) {
    std::smatch m;
    const std::string text = read_file(log_path_);
    if (std::regex_search(text, m, listening)) {
      port_ = std::stoi(m[1]);
      return;
    }
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      throw std::runtime_error("lightcast-server exited at start: " + text);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  throw std::runtime_error("lightcast-server did not start: " + read_file(log_path_));
}

ServerProcess::~ServerProcess() {
  if (pid_ > 0) {
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
  unlink(log_path_.c_str());
}

std::unique_ptr<httplib::Client> ServerProcess::client() const {
  auto c = std::make_unique<httplib::Client>("127.0.0.1", port_);
  c->set_connection_timeout(10);
  c->set_read_timeout(120);
  c->set_write_timeout(120);
  return c;
}

int ServerProcess::stop(int signal, int timeout_ms) {
  if (pid_ <= 0) return -1;
  kill(pid_, signal);
  const int status = wait_exit(pid_, timeout_ms);
  pid_ = -1;
  return status;
}

std::string ServerProcess::log() const {
  return read_file(log_path_);
}

int run_server_binary(const std::vector<std::string>& args, const std::vector<std::string>& env,
                      std::string& output) {
  const std::string path = temp_path();
  const pid_t pid = spawn(args, env, path);
  const int status = wait_exit(pid, 30000);
  output = read_file(path);
  unlink(path.c_str());
  return status;
}

}  // namespace lightcast::testing
