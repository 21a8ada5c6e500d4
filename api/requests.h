// Whole requests, body in, answer out: the one code path the CLI and the server share.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "api/api_error.h"
#include "api/file_parts.h"
#include "api/geometry_store.h"
#include "api/limits.h"
#include "api/request_cost.h"
#include "core/render.h"
#include "core/scene.h"
#include "core/stage_times.h"

namespace lightcast::api {

// Bytes simdjson may read past the end of a body (SIMDJSON_PADDING); see RequestBody::padded.
inline constexpr size_t kBodyPadding = 64;

struct RequestBody {
  std::string_view bytes;
  // True when kBodyPadding readable bytes follow `bytes` (e.g. a std::string with that much spare
  // capacity): the parser then reads the body where it is instead of copying it.
  bool padded = false;
  // The multipart body's parts, which `file` geometries name (attach_parts); null: none.
  const FileParts* parts = nullptr;
  // What will be computed from it, which decides what parse_request's memory estimate covers
  // (api/request_cost.h); `unknown` admits only what both render and vertex-colors could do.
  Work work = Work::unknown;
  // The geometry store that objects' refs name and that caches what is derived from them
  // (api/geometry_store.h); null: no store (the CLI), a ref is then 422 unknown_ref.
  GeometryStore* store = nullptr;
  // The per-vertex answer's format when the scene's vertex_output gives none (the server's
  // Accept, the CLI's output extension); applied before admission, which counts the answer.
  std::optional<VertexFormat> vertex_format = std::nullopt;
};

struct Answer {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;  // the answer, or error_json(error) when status != 200
  ApiError error;    // meaningful when status != 200
  // For the operator's log only, never sent: what an internal error (500) really was. The
  // client's message says no more than that it was internal.
  std::string internal_detail;
  // What was computed, for the server's metrics.
  size_t pixels = 0, samples = 0, vertices = 0, triangles = 0;
  bool ok() const { return status == 200; }
};

// The answer for an error.
Answer error_answer(ApiError error);

// `output` as an image is encoded to when `format` is the default: `format` (with its default
// bit depth, unless one was given) when output.format is absent, else `output` as it is. The
// CLI's default is the output file's extension, the server's what Accept prefers.
OutputSettings with_default_format(OutputSettings output, ImageFormat format);

// Parses and validates a request body into a scene (every default filled in), attaches the
// parts, loads the model files (load_files) and fits camera.fit to the geometry (the scene's
// camera is then the fitted one, fit cleared; 422 at /camera/fit for a scene without a vertex):
// the scene ready to shade. Admission by cost
// (api/request_cost.h) for body.work: the body before it is parsed, the scene before its files
// are loaded (which may then use only what is left of the memory budget) and again after, all
// before any normal, tessellation or image exists: 413 too_large with the field's JSON Pointer.
// Never throws.
//
// Here and below, `times` (when given) gets the stages the call runs added (core/stage_times.h:
// parse, load; normals, bvh, trace, shade; encode), also those of a request that fails.
std::variant<Scene, ApiError> parse_request(RequestBody body, const Limits& limits,
                                            StageTimes* times = nullptr);

// parse_request for a body and its parts (the CLI's --part, tests).
std::variant<Scene, ApiError> prepare_scene(std::string_view body, const FileParts& parts,
                                            const Limits& limits);

// Renders a parsed scene and encodes the image. `default_format` is used when the scene has no
// output.format (the CLI passes the output file's extension). Never throws: what the work
// throws becomes an error answer (guarded in requests.cpp): SceneError 422; Cancelled 504
// deadline_exceeded (the server answers its own 504 from the task group's status anyway);
// std::bad_alloc and std::length_error 413 too_large; anything else 500 internal_error with a
// fixed message (the exception's text goes to internal_detail, not to the client).
// With `store`, objects of stored geometry take their shaded meshes from its caches, and a
// scene made only of stored geometry takes the visibility of its frame from there too (traced
// once per geometry, transforms, culling, camera and image: api/stored_refs.h).
Answer render_scene(Scene& scene, std::optional<ImageFormat> default_format = std::nullopt,
                    RenderStats* stats = nullptr, GeometryStore* store = nullptr,
                    StageTimes* times = nullptr);

// Lights every vertex of a parsed scene: the per-vertex colours answer, as JSON or (with
// vertex_output.format glb) a GLB (api/glb_answer.h). Never throws. With `store`, objects of
// stored geometry take their shaded meshes from its caches.
Answer vertex_colors_scene(Scene& scene, GeometryStore* store = nullptr,
                           StageTimes* times = nullptr);

// POST /v1/vertex-colors: parse_request + vertex_colors_scene.
Answer vertex_colors_request(RequestBody body, const Limits& limits, StageTimes* times = nullptr);
inline Answer vertex_colors_request(std::string_view body, const Limits& limits) {
  return vertex_colors_request(RequestBody{body}, limits);
}

// The /v1/validate answer of a parsed scene: {"valid":true,"scene":<the scene, every default
// filled in>,"stats":{...}} (api/scene_dump.h). Never throws.
Answer validate_scene(const Scene& scene);

// POST /v1/validate: the scene document as parsed, defaults filled in, with its stats. Model
// files are not loaded, refs not expanded, unless the camera has a fit: the scene is then read
// as a render reads it (files loaded, admitted as a render) and the answer's camera is the
// fitted one. With parts (a multipart body), every part a file names must be there.
Answer validate_request(RequestBody body, const Limits& limits, StageTimes* times = nullptr);
inline Answer validate_request(std::string_view body, const Limits& limits) {
  return validate_request(RequestBody{body}, limits);
}

// POST /v1/render: parse_request + render_scene.
Answer render_request(RequestBody body, const Limits& limits,
                      std::optional<ImageFormat> default_format = std::nullopt,
                      RenderStats* stats = nullptr, StageTimes* times = nullptr);
inline Answer render_request(std::string_view body, const Limits& limits,
                             std::optional<ImageFormat> default_format = std::nullopt,
                             RenderStats* stats = nullptr) {
  return render_request(RequestBody{body}, limits, default_format, stats);
}
inline Answer render_request(std::string_view body, const FileParts& parts, const Limits& limits,
                             std::optional<ImageFormat> default_format = std::nullopt,
                             RenderStats* stats = nullptr, StageTimes* times = nullptr) {
  return render_request(RequestBody{body, false, &parts}, limits, default_format, stats, times);
}
inline Answer vertex_colors_request(std::string_view body, const FileParts& parts,
                                    const Limits& limits, StageTimes* times = nullptr) {
  return vertex_colors_request(RequestBody{body, false, &parts}, limits, times);
}

}  // namespace lightcast::api
