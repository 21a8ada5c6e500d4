// Whole requests, body in, answer out: the one code path the CLI and the server share.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "api/api_error.h"
#include "core/limits.h"
#include "core/render.h"
#include "core/scene.h"

namespace lightcast::api {

// Bytes simdjson may read past the end of a body (SIMDJSON_PADDING); see RequestBody::padded.
inline constexpr size_t kBodyPadding = 64;

struct RequestBody {
  std::string_view bytes;
  // True when kBodyPadding readable bytes follow `bytes` (e.g. a std::string with that much spare
  // capacity): the parser then reads the body where it is instead of copying it.
  bool padded = false;
};

struct Answer {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;  // the answer, or error_json(error) when status != 200
  ApiError error;    // meaningful when status != 200
  // What was computed, for the server's metrics.
  size_t pixels = 0, samples = 0, vertices = 0, triangles = 0;
  bool ok() const { return status == 200; }
};

// The answer for an error.
Answer error_answer(ApiError error);

// Parses and validates a request body into a scene (every default filled in). Never throws.
std::variant<Scene, ApiError> parse_request(RequestBody body, const Limits& limits);

// Renders a parsed scene and encodes the image. `default_format` is used when the scene has no
// output.format (the CLI passes the output file's extension). Never throws.
Answer render_scene(Scene& scene, std::optional<ImageFormat> default_format = std::nullopt,
                    RenderStats* stats = nullptr);

// Lights every vertex of a parsed scene: the per-vertex colours answer. Never throws.
Answer vertex_colors_scene(const Scene& scene);

// POST /v1/vertex-colors: parse_request + vertex_colors_scene.
Answer vertex_colors_request(RequestBody body, const Limits& limits);
inline Answer vertex_colors_request(std::string_view body, const Limits& limits) {
  return vertex_colors_request(RequestBody{body}, limits);
}

// The /v1/validate answer of a parsed scene: {"valid":true,"scene":<the scene, every default
// filled in>,"stats":{...}} (api/scene_dump.h). Never throws.
Answer validate_scene(const Scene& scene);

// POST /v1/validate: parse_request + validate_scene.
Answer validate_request(RequestBody body, const Limits& limits);
inline Answer validate_request(std::string_view body, const Limits& limits) {
  return validate_request(RequestBody{body}, limits);
}

// POST /v1/render: parse_request + render_scene.
Answer render_request(RequestBody body, const Limits& limits,
                      std::optional<ImageFormat> default_format = std::nullopt,
                      RenderStats* stats = nullptr);
inline Answer render_request(std::string_view body, const Limits& limits,
                             std::optional<ImageFormat> default_format = std::nullopt,
                             RenderStats* stats = nullptr) {
  return render_request(RequestBody{body}, limits, default_format, stats);
}

}  // namespace lightcast::api
