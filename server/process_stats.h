// The process's own figures, as Prometheus' standard process collector names them
// (process_resident_memory_bytes, process_open_fds, ...), read from /proc/self: what an operator
// graphs to see memory or descriptors grow, next to the service's own metrics.
#pragma once

#include <cstddef>

namespace lightcast::server {

struct ProcessStats {
  double resident_bytes = 0;
  double virtual_bytes = 0;
  double cpu_seconds = 0;         // user + system
  double start_time_seconds = 0;  // since the Unix epoch
  double open_fds = 0;
  double max_fds = 0;
};

// Reads /proc/self; fields it cannot read stay 0.
ProcessStats read_process_stats();

}  // namespace lightcast::server
