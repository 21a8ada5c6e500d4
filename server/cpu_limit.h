// The CPU limit of the container the server runs in, so that its default worker and render thread
// counts follow the container's quota (docker --cpus, a Kubernetes CPU limit) rather than the
// host's core count: 2 threads on a 64-core node whose pod may use 2 CPUs, not 64 threads that the
// kernel throttles in turn.
#pragma once

#include <filesystem>
#include <optional>

namespace lightcast::server {

// The CPU bandwidth limit of this process's cgroup in CPUs (quota / period, e.g. 1.5), or nullopt
// when there is none or it cannot be read. Reads cgroup v2 `cpu.max` and cgroup v1
// `cpu.cfs_quota_us` / `cpu.cfs_period_us`, finding the process's group through
// /proc/self/cgroup and /proc/self/mountinfo; every ancestor up to the mount point is read and the
// smallest limit wins (a parent's quota caps its children). `root` is prepended to every path it
// reads, so tests can point it at a fake tree; never throws.
std::optional<double> cgroup_cpu_limit(const std::filesystem::path& root = "/");

// ceil(limit) clamped to [1, available]; no limit gives `available`. `available` 0 counts as 1.
unsigned thread_count_for(std::optional<double> limit, unsigned available);

// The default thread count: thread_count_for(cgroup_cpu_limit(), the CPUs this process may run on
// (its affinity mask, which honours cpusets and `docker --cpuset-cpus`; else
// std::thread::hardware_concurrency())).
unsigned default_thread_count();

}  // namespace lightcast::server
