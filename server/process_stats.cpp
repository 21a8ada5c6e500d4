#include "server/process_stats.h"

#include <dirent.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

namespace lightcast::server {
namespace {

// Seconds since the epoch at which the machine booted (/proc/stat's btime).
double boot_time() {
  std::ifstream in("/proc/stat");
  std::string key;
  double value = 0;
  while (in >> key) {
    if (key == "btime") {
      in >> value;
      return value;
    }
    in.ignore(1 << 20, '\n');
  }
  return 0;
}

}  // namespace

ProcessStats read_process_stats() {
  ProcessStats s;
  const double ticks = static_cast<double>(::sysconf(_SC_CLK_TCK));
  const double page = static_cast<double>(::sysconf(_SC_PAGESIZE));
  {
    std::ifstream in("/proc/self/stat");
    std::string line;
    std::getline(in, line);
    // The command name is in parentheses and may hold spaces: fields count from after it.
    const size_t close = line.rfind(')');
    if (close != std::string::npos) {
      std::istringstream fields(line.substr(close + 2));
      std::string f[22];
      for (auto& field : f) fields >> field;
      // After the name: state(3) ... utime(14) stime(15) ... starttime(22) vsize(23) rss(24).
      auto at = [&](int n) { return std::strtod(f[n - 3].c_str(), nullptr); };
      s.cpu_seconds = (at(14) + at(15)) / ticks;
      s.start_time_seconds = boot_time() + at(22) / ticks;
      s.virtual_bytes = at(23);
      s.resident_bytes = at(24) * page;
    }
  }
  if (DIR* dir = ::opendir("/proc/self/fd")) {
    size_t n = 0;
    while (const dirent* e = ::readdir(dir))
      if (e->d_name[0] != '.') ++n;
    ::closedir(dir);
    s.open_fds = static_cast<double>(n > 0 ? n - 1 : 0);  // not the directory's own descriptor
  }
  rlimit limit{};
  if (::getrlimit(RLIMIT_NOFILE, &limit) == 0) s.max_fds = static_cast<double>(limit.rlim_cur);
  return s;
}

}  // namespace lightcast::server
