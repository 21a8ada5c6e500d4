// Whole requests, body in, answer out: the one code path the CLI and the server share.
#pragma once

#include <string>
#include <string_view>

#include "api/api_error.h"
#include "core/limits.h"

namespace lightcast::api {

struct Answer {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;  // the answer, or error_json(error) when status != 200
  ApiError error;    // meaningful when status != 200
  bool ok() const { return status == 200; }
};

// POST /v1/vertex-colors: parse, validate, shade every vertex, encode. Never throws.
Answer vertex_colors_request(std::string_view body, const Limits& limits);

}  // namespace lightcast::api
