// Request body -> core Scene: parsing (simdjson), validation and every default of API.md.
#pragma once

#include <string_view>
#include <variant>

#include "api/api_error.h"
#include "core/limits.h"
#include "core/scene.h"

namespace lightcast::api {

// The scene the body describes, every field not given set to its API.md / OpenGL default, or the
// first problem found: 400 malformed_json (not JSON, not UTF-8, nested deeper than 64 levels),
// 413 too_large (over a value of `limits`, checked before allocating for it) or 422 invalid_scene
// (well-formed but wrong), with the JSON Pointer of the offending field. Never throws, whatever
// the bytes. Costs one copy of the body (simdjson needs padding after it).
//
// Each calling thread keeps its JSON parser's buffers between calls (sized by the largest body
// up to 64 MB it has parsed, roughly 2-10x that body in memory), because faulting fresh buffers
// in costs more than parsing; larger bodies use buffers freed on return.
std::variant<Scene, ApiError> parse_scene(std::string_view body, const Limits& limits);

// Frees the calling thread's parser buffers (e.g. a worker going idle after a huge request).
void release_parser_buffers();

}  // namespace lightcast::api
