// The W3C Server-Timing header (https://www.w3.org/TR/server-timing/) of a compute answer: where
// the request's time went, which browser developer tools show next to the request.
#pragma once

#include <string>

#include "core/stage_times.h"

namespace lightcast::server {

// Every stage that ran, in pipeline order, as `name;dur=<ms, 3 decimals>` with `;desc="hit"` or
// `;desc="miss"` when the stage used a cache, comma separated:
//   queue;dur=0.004, parse;dur=0.120, normals;dur=1.500;desc="hit", total;dur=2.010
// Empty when no stage ran.
std::string server_timing(const StageTimes& times);

}  // namespace lightcast::server
