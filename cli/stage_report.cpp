#include "cli/stage_report.h"

#include <cstdio>

namespace lightcast::cli {

std::string stage_report(const StageTimes& times, size_t rays) {
  std::string report;
  for (size_t i = 0; i < kStageCount; ++i) {
    const StageTime& t = times.stages[i];
    if (!t.ran) continue;
    const Stage stage = static_cast<Stage>(i);
    char line[96];
    std::snprintf(line, sizeof line, "%-8s %10.3f ms", stage_name(stage), t.ms > 0 ? t.ms : 0.0);
    report += line;
    if (stage == Stage::trace && rays > 0) report += "  " + std::to_string(rays) + " rays";
    if (t.cache == CacheUse::hit) report += "  cache hit";
    if (t.cache == CacheUse::miss) report += "  cache miss";
    report += '\n';
  }
  return report;
}

}  // namespace lightcast::cli
