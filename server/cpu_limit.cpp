#include "server/cpu_limit.h"

#include <sched.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace lightcast::server {
namespace {

namespace fs = std::filesystem;

// `root` + an absolute path inside it ("/proc/self/cgroup" under "/tmp/x" is "/tmp/x/proc/...").
fs::path under(const fs::path& root, const std::string& absolute) {
  return root / fs::path(absolute).relative_path();
}

std::optional<std::string> read_first_line(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  if (!in || !std::getline(in, line)) return std::nullopt;
  return line;
}

std::vector<std::string> split(const std::string& s, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(s);
  while (std::getline(in, part, separator)) parts.push_back(part);
  return parts;
}

bool contains(const std::vector<std::string>& items, const std::string& item) {
  return std::find(items.begin(), items.end(), item) != items.end();
}

// A whole decimal integer (optionally negative), nothing else on the line.
std::optional<long long> parse_integer(const std::string& s) {
  size_t used = 0;
  try {
    const long long value = std::stoll(s, &used);
    if (used != s.size()) return std::nullopt;
    return value;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// mountinfo escapes blanks in paths as octal ("\040").
std::string unescape_octal(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\\' && i + 3 < s.size() && std::isdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isdigit(static_cast<unsigned char>(s[i + 2])) &&
        std::isdigit(static_cast<unsigned char>(s[i + 3]))) {
      out += static_cast<char>((s[i + 1] - '0') * 64 + (s[i + 2] - '0') * 8 + (s[i + 3] - '0'));
      i += 3;
    } else {
      out += s[i];
    }
  }
  return out;
}

struct Mount {
  std::string root;         // the directory of the cgroup tree this mount shows
  std::string mount_point;  // where it is mounted
};

// The cgroup mount of version 2 (`v1_controller` empty) or the v1 mount carrying that controller.
std::optional<Mount> find_cgroup_mount(const fs::path& root, const std::string& v1_controller) {
  std::ifstream in(under(root, "/proc/self/mountinfo"));
  std::string line;
  while (std::getline(in, line)) {
    // "36 25 0:31 / /sys/fs/cgroup/cpu rw,nosuid - cgroup cgroup rw,cpu,cpuacct"
    const size_t dash = line.find(" - ");
    if (dash == std::string::npos) continue;
    const std::vector<std::string> left = split(line.substr(0, dash), ' ');
    const std::vector<std::string> right = split(line.substr(dash + 3), ' ');
    if (left.size() < 5 || right.size() < 3) continue;
    const std::string& type = right[0];
    if (v1_controller.empty() ? type != "cgroup2"
                              : type != "cgroup" || !contains(split(right[2], ','), v1_controller))
      continue;
    return Mount{unescape_octal(left[3]), unescape_octal(left[4])};
  }
  return std::nullopt;
}

struct Group {
  fs::path dir;  // the process's group
  fs::path top;  // the mount point: nothing above it is read
};

// The directory of this process's group in the hierarchy whose /proc/self/cgroup line matches:
// "0::/path" for v2, "N:cpu,cpuacct:/path" for v1's `cpu` controller. The path is relative to
// the hierarchy's root; the mount may show only a subtree (a container sees its own group as
// the root), so the mount's own root is taken off the front. Without mountinfo the usual mount
// points are assumed.
std::optional<Group> group_directory(const fs::path& root, const std::string& v1_controller) {
  std::ifstream in(under(root, "/proc/self/cgroup"));
  std::string line;
  std::optional<std::string> group;
  while (std::getline(in, line)) {
    const size_t first = line.find(':');
    const size_t second = first == std::string::npos ? first : line.find(':', first + 1);
    if (second == std::string::npos) continue;
    const std::string controllers = line.substr(first + 1, second - first - 1);
    const bool match = v1_controller.empty() ? line.substr(0, first) == "0" && controllers.empty()
                                             : contains(split(controllers, ','), v1_controller);
    if (match) {
      group = line.substr(second + 1);
      break;
    }
  }
  if (!group) return std::nullopt;

  std::optional<Mount> mount = find_cgroup_mount(root, v1_controller);
  if (!mount) {
    if (v1_controller.empty()) {
      mount = Mount{"/", "/sys/fs/cgroup"};
    } else {
      mount = Mount{"/", "/sys/fs/cgroup/" + v1_controller};
    }
  }
  std::string relative = *group;
  if (mount->root != "/" && relative.rfind(mount->root, 0) == 0) {
    relative = relative.substr(mount->root.size());
  } else if (mount->root != "/") {
    relative.clear();  // the group is outside what the mount shows: the mount's root is ours
  }
  fs::path dir = under(root, mount->mount_point) / fs::path(relative).relative_path();
  const fs::path top = under(root, mount->mount_point);
  // A group path that does not exist under the mount (a cgroup namespace shows "/" as the
  // group, or a stale host path) falls back to the mount point itself.
  std::error_code ignored;
  if (!fs::is_directory(dir, ignored)) dir = top;
  return Group{dir, top};
}

// The limit, in CPUs, written in one group directory; nullopt for none or unreadable.
std::optional<double> limit_v2(const fs::path& dir) {
  // "max 100000" (no limit) or "150000 100000".
  const std::optional<std::string> line = read_first_line(dir / "cpu.max");
  if (!line) return std::nullopt;
  const std::vector<std::string> parts = split(*line, ' ');
  if (parts.empty() || parts[0] == "max") return std::nullopt;
  const std::optional<long long> quota = parse_integer(parts[0]);
  // The period is optional when written; the kernel always prints it, default 100000.
  const std::optional<long long> period =
      parts.size() > 1 ? parse_integer(parts[1]) : std::optional<long long>(100000);
  if (!quota || !period || *quota <= 0 || *period <= 0) return std::nullopt;
  return static_cast<double>(*quota) / static_cast<double>(*period);
}

std::optional<double> limit_v1(const fs::path& dir) {
  // cpu.cfs_quota_us is -1 when there is no limit.
  const std::optional<std::string> quota_line = read_first_line(dir / "cpu.cfs_quota_us");
  const std::optional<std::string> period_line = read_first_line(dir / "cpu.cfs_period_us");
  if (!quota_line || !period_line) return std::nullopt;
  const std::optional<long long> quota = parse_integer(*quota_line);
  const std::optional<long long> period = parse_integer(*period_line);
  if (!quota || !period || *quota <= 0 || *period <= 0) return std::nullopt;
  return static_cast<double>(*quota) / static_cast<double>(*period);
}

// The smallest limit from `dir` up to and including the mount point `top`.
std::optional<double> smallest_up_to(fs::path dir, const fs::path& top,
                                     std::optional<double> (*limit_of)(const fs::path&)) {
  std::optional<double> smallest;
  const fs::path stop = top.lexically_normal();
  for (int depth = 0; depth < 64; ++depth) {  // bounded: a path has finitely many parents
    if (const std::optional<double> limit = limit_of(dir))
      smallest = smallest ? std::min(*smallest, *limit) : *limit;
    const fs::path normal = dir.lexically_normal();
    if (normal == stop || !normal.has_relative_path() || normal.parent_path() == normal) break;
    // Never climb above the mount point: the host's groups above it are not ours.
    const fs::path relative = normal.lexically_relative(stop);
    if (relative.empty() || *relative.begin() == "..") break;
    dir = normal.parent_path();
  }
  return smallest;
}

std::optional<double> hierarchy_limit(const fs::path& root, const std::string& v1_controller,
                                      std::optional<double> (*limit_of)(const fs::path&)) {
  const std::optional<Group> group = group_directory(root, v1_controller);
  if (!group) return std::nullopt;
  return smallest_up_to(group->dir, group->top, limit_of);
}

unsigned available_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) {
    const int count = CPU_COUNT(&set);
    if (count > 0) return static_cast<unsigned>(count);
  }
  return std::thread::hardware_concurrency();
}

}  // namespace

std::optional<double> cgroup_cpu_limit(const std::filesystem::path& root) {
  try {
    const std::optional<double> v2 = hierarchy_limit(root, "", limit_v2);
    const std::optional<double> v1 = hierarchy_limit(root, "cpu", limit_v1);
    // A hybrid host can show both; either one throttles, so the smaller applies.
    if (v1 && v2) return std::min(*v1, *v2);
    return v1 ? v1 : v2;
  } catch (const std::exception&) {
    return std::nullopt;  // a filesystem error: no limit known, the caller uses the core count
  }
}

unsigned thread_count_for(std::optional<double> limit, unsigned available) {
  const unsigned most = std::max(available, 1u);
  if (!limit || !std::isfinite(*limit) || *limit <= 0) return most;
  // Round up: a 1.5-CPU quota keeps two threads busy for 75% of each period.
  const double wanted = std::ceil(*limit);
  if (wanted >= static_cast<double>(most)) return most;
  return std::max(1u, static_cast<unsigned>(wanted));
}

unsigned default_thread_count() {
  return thread_count_for(cgroup_cpu_limit(), available_cpus());
}

}  // namespace lightcast::server
