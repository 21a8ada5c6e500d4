// Whole requests, body in, answer out: the one code path the CLI and the server share.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "api/api_error.h"
#include "api/file_parts.h"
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

// POST /v1/vertex-colors: parse, validate, load the model files, shade every vertex, encode.
// Never throws. `parts`: the multipart body's parts (attach_parts), empty for a JSON body.
Answer vertex_colors_request(std::string_view body, const Limits& limits);
Answer vertex_colors_request(std::string_view body, const FileParts& parts, const Limits& limits);

// POST /v1/render: parse, validate, render, encode the image. `default_format` is used when the
// scene has no output.format (the CLI passes the output file's extension). Never throws.
Answer render_request(std::string_view body, const Limits& limits,
                      std::optional<ImageFormat> default_format = std::nullopt,
                      RenderStats* stats = nullptr);
Answer render_request(std::string_view body, const FileParts& parts, const Limits& limits,
                      std::optional<ImageFormat> default_format = std::nullopt,
                      RenderStats* stats = nullptr);

// parse_scene, then attach_parts and load_files: the scene ready to shade, or the first error.
// Both requests above begin with it; the server's /v1/validate can use it too.
std::variant<Scene, ApiError> prepare_scene(std::string_view body, const FileParts& parts,
                                            const Limits& limits);

}  // namespace lightcast::api
