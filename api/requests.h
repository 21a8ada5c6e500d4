// Whole requests, body in, answer out: the one code path the CLI and the server share.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "api/api_error.h"
#include "core/limits.h"
#include "core/render.h"
#include "core/scene.h"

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

// POST /v1/validate: parse and validate as the other two do, then answer
// {"valid":true,"scene":<the scene, every default filled in>,"stats":{...}} (api/scene_dump.h),
// or the error the others would give. Never throws.
Answer validate_request(std::string_view body, const Limits& limits);

// POST /v1/render: parse, validate, render, encode the image. `default_format` is used when the
// scene has no output.format (the CLI passes the output file's extension). Never throws.
Answer render_request(std::string_view body, const Limits& limits,
                      std::optional<ImageFormat> default_format = std::nullopt,
                      RenderStats* stats = nullptr);

}  // namespace lightcast::api
