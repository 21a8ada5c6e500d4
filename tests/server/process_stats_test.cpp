// ProcessStats against what the kernel says in other words (/proc/self/status, open(2), time).
#include "server/process_stats.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <string>

#include "server/metrics.h"

namespace lightcast::server {
namespace {

double status_kib(const std::string& field) {
  std::ifstream in("/proc/self/status");
  std::string key;
  double value = 0;
  while (in >> key) {
    if (key == field + ":") {
      in >> value;
      return value;
    }
    in.ignore(1 << 20, '\n');
  }
  return -1;
}

TEST(ProcessStats, AgreeWithTheKernelsOtherFigures) {
  const ProcessStats before = read_process_stats();
  const double rss = status_kib("VmRSS") * 1024;
  EXPECT_GT(before.resident_bytes, 0.5 * rss);
  EXPECT_LT(before.resident_bytes, 2.0 * rss);
  EXPECT_NEAR(before.virtual_bytes, status_kib("VmSize") * 1024, 64.0 * 1024 * 1024);
  const int fd = ::open("/proc/self/status", O_RDONLY);
  ASSERT_GE(fd, 0);
  EXPECT_EQ(read_process_stats().open_fds, before.open_fds + 1);
  ::close(fd);
  EXPECT_GT(before.max_fds, 0);
  // Started within the last day, not in the future.
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  EXPECT_LE(before.start_time_seconds, now + 1);
  EXPECT_GT(before.start_time_seconds, now - 86400);
  // CPU time moves with work: spin until the kernel's process CPU clock has moved 0.3 s (on a
  // loaded machine that takes longer than 0.3 s of wall time), then /proc must show it too.
  auto cpu_clock = [] {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) + double(t.tv_nsec) * 1e-9;
  };
  const double start_cpu = cpu_clock();
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  volatile double x = 0;
  while (cpu_clock() < start_cpu + 0.3 && std::chrono::steady_clock::now() < give_up) x = x + 1;
  ASSERT_GE(cpu_clock(), start_cpu + 0.3);
  EXPECT_GT(read_process_stats().cpu_seconds, before.cpu_seconds + 0.2);  // 10 ms ticks
}

TEST(ProcessStats, AreInTheMetrics) {
  Metrics metrics;
  const std::string text = metrics.text(0, 0, 1, 1, true);
  for (const char* name : {"process_resident_memory_bytes ", "process_virtual_memory_bytes ",
                           "process_cpu_seconds_total ", "process_start_time_seconds ",
                           "process_open_fds ", "process_max_fds "})
    EXPECT_NE(text.find(std::string("\n") + name), std::string::npos) << name;
}

}  // namespace
}  // namespace lightcast::server
