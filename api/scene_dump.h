// The parsed scene back to JSON (the answer of POST /v1/validate): every field present with its
// value or default, in one canonical form, so that parse_scene(scene_json(s)) gives back s.
#pragma once

#include <cstddef>
#include <string>

#include "core/scene.h"

namespace lightcast::api {

// A mesh whose arrays hold more numbers than this (all arrays together) is written with *_b64
// fields instead of JSON arrays: exact either way, but base64 is 4/3 byte per byte of float and
// JSON text up to 15, so the answer stays about as large as a base64 request.
inline constexpr size_t kDumpInlineMeshNumbers = 65536;

// The canonical scene, as one line of JSON (see docs/API.md, "POST /v1/validate"):
// - camera: position/target/up, or view_matrix when that was given; the projection in the form
//   given: projection + fov_y or height, near, far; or projection_matrix alone.
// - lights in OpenGL form: position [x,y,z,w] (the sugar `type` resolved), all fields.
// - colours RGBA, transforms 16 numbers, materials inlined into the objects (the materials map
//   is written too), null for object shading/interpolation that follow the scene's.
// - floats as the shortest text that reads back as the same float.
// Deterministic: the same scene gives the same bytes (e.g. for an ETag).
std::string scene_json(const Scene& scene);

// {"objects":..,"meshes":..,"primitives":..,"files":..,"lights":..,"materials":..,
//  "input_vertices":..,"triangles":..,"pixels":..,"samples":..,"rays":..}
std::string scene_stats_json(const Scene& scene);

// An upper bound of scene_json(scene)'s size (for the request's memory estimate, and reserved up
// front so that the answer never grows by copying).
size_t scene_json_bound(const Scene& scene);

// {"valid":true,"scene":<scene_json>,"stats":<scene_stats_json>}
std::string validate_answer_json(const Scene& scene);

}  // namespace lightcast::api
