#include "server/server_timing.h"

#include <algorithm>
#include <charconv>

namespace lightcast::server {

std::string server_timing(const StageTimes& times) {
  std::string header;
  header.reserve(24 * kStageCount);  // room for every stage: one allocation
  for (size_t i = 0; i < kStageCount; ++i) {
    const StageTime& t = times.stages[i];
    if (!t.ran) continue;
    if (!header.empty()) header += ", ";
    header += stage_name(static_cast<Stage>(i));
    header += ";dur=";
    // A clock cannot go back, but a split might round below zero; NaN is no duration. Capped
    // (at 30 years) so that the digits always fit.
    const double ms = t.ms > 0 ? std::min(t.ms, 1e12) : 0.0;
    char digits[32];
    const auto end = std::to_chars(digits, digits + sizeof digits, ms, std::chars_format::fixed, 3);
    header.append(digits, end.ptr);
    if (t.cache == CacheUse::hit) header += ";desc=\"hit\"";
    if (t.cache == CacheUse::miss) header += ";desc=\"miss\"";
  }
  return header;
}

}  // namespace lightcast::server
