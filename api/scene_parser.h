// Request body -> core Scene: parsing (simdjson), validation and every default of API.md.
#pragma once

#include <cstddef>
#include <string_view>
#include <variant>

#include "api/api_error.h"
#include "api/limits.h"
#include "core/scene.h"

namespace lightcast::api {

// The scene the body describes, every field not given set to its API.md / OpenGL default, or the
// first problem found: 400 malformed_json (not JSON, not UTF-8, nested deeper than 64 levels),
// 413 too_large (over a value of `limits`, checked before allocating for it) or 422 invalid_scene
// (well-formed but wrong), with the JSON Pointer of the offending field. Never throws, whatever
// the bytes. Costs one copy of the body (simdjson needs padding after it) unless `body_is_padded`:
// then the 64 bytes after body.end() (api::kBodyPadding) must be readable, and the body is read
// where it is.
//
// A number that does not fit a double or a 64-bit integer (1e400) is a 422 at its path, even if
// the JSON is also malformed after it.
//
// JSON parsers and their buffers are kept between calls in one pool shared by all threads (at
// most as many as have parsed at once), each sized by the largest body it has parsed up to the
// retention limit (resident: about 2x that body for base64 meshes, 4x for JSON arrays of
// numbers), because faulting fresh buffers in costs more than parsing; bodies over the limit use
// buffers that are freed on return.
//
// Before parsing, the body with what its DOM can make resident (api/request_cost.h,
// json_parse_bytes) is checked against limits.max_request_memory: over it, 413 too_large at "".
// `parse_bytes`, when given, receives that figure (body included) for the request's estimate.
std::variant<Scene, ApiError> parse_scene(std::string_view body, const Limits& limits,
                                          bool body_is_padded = false,
                                          size_t* parse_bytes = nullptr);

// The body of POST /v1/meshes: {"mesh": {...}} or {"file": {...}}, read and checked exactly as
// an object's mesh or file (JSON Pointers from the body's root: /mesh/positions). The same
// errors, limits and buffers as parse_scene.
std::variant<Geometry, ApiError> parse_geometry_upload(std::string_view body, const Limits& limits,
                                                       bool body_is_padded = false);

// Largest body whose parser buffers are kept (default 64 MB; 0: never keep), and then only when
// what its parse made resident is at most 4x that (a body of JSON numbers touches ~12 B a byte:
// such parsers are freed). Process-wide.
void set_parser_buffer_retention(size_t max_body_bytes);

// Frees the kept parsers' buffers (e.g. after a huge request); parsers in use are unaffected.
void release_parser_buffers();

}  // namespace lightcast::api
