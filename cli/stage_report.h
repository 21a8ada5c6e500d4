// What `lightcast ... --stats` prints on stderr: where the process's time went, stage by stage.
#pragma once

#include <cstddef>
#include <string>

#include "core/stage_times.h"

namespace lightcast::cli {

// One line per stage that ran, in pipeline order, wall clock in milliseconds:
//   parse       0.310 ms
//   trace      20.120 ms  307200 rays
//   normals     3.220 ms  cache hit
// `rays`: the render's camera rays, on the trace line (0: not said).
std::string stage_report(const StageTimes& times, size_t rays);

}  // namespace lightcast::cli
