// Structured logs: one JSON object per line on stdout (requests and events), so that container
// log collectors can parse them without a grammar.
#pragma once

#include <cstdio>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "server/config.h"

namespace lightcast::server {

// A field of a log line: a name and a JSON value already encoded (see log_string/log_number).
using LogField = std::pair<std::string, std::string>;

std::string log_string(std::string_view text);  // a JSON string literal
std::string log_number(double value);
std::string log_number(long long value);

class Log {
 public:
  explicit Log(LogLevel level, std::FILE* out = stdout) : level_(level), out_(out) {}

  bool enabled(LogLevel level) const { return level >= level_; }
  // {"time":"...","level":"...","event":"...", fields...}
  void write(LogLevel level, std::string_view event, const std::vector<LogField>& fields = {});

 private:
  LogLevel level_;
  std::FILE* out_;
  std::mutex mutex_;
};

// RFC 3339 UTC time with milliseconds, e.g. 2026-12-14T04:27:15.123Z.
std::string utc_timestamp();

// The incoming X-Request-Id when it is a sane token (1..128 of [A-Za-z0-9._:-]), else a fresh
// random 128-bit id in hex.
std::string request_id(std::string_view incoming);

}  // namespace lightcast::server
