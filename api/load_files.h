// The stage between parsing and shading that turns every `file` geometry into meshes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>

#include "api/api_error.h"
#include "api/limits.h"
#include "core/byte_budget_cache.h"
#include "core/scene.h"

namespace lightcast::api {

// Loads every file object (after attach_parts) with the loader of its format (io/model.h) and
// puts the result into the scene:
// - each piece of the file (an OBJ material's faces, a glTF node's primitive) becomes an object
//   in the file object's place, named "<name>/<piece>" when there are several (docs/API.md);
//   its FileGeometry::loaded holds the mesh, its material is the file's where the file has one;
// - glTF lights are appended to scene.lights, in world space (node and object transforms);
// - the loaded vertex and triangle counts, with the inline ones, are checked against `limits`
//   (413 too_large), as are the objects and lights made.
// A file that cannot be loaded is 422 invalid_scene at /objects/<i>/file/data (or /part), the
// message naming the part (or "inline data") and, where known, the line or byte offset.
// Objects already loaded are left alone. Never throws for any input (Cancelled, when the
// request's task group is cancelled, is passed on). On an error the scene is left
// half-expanded: answer the error, do not shade it.
//
// `memory_left`: what the rest of the request leaves of limits.max_request_memory (the caller's
// estimate, api/request_cost.h). The loaders get vertex and triangle limits no larger than the
// least that many would cost to load and shade, so that a file too big for the budget stops
// loading (413) instead of being loaded and refused afterwards.
// `cache`: files of stored geometry (Object::geometry_key) are loaded once per load options
// and kept there (api/stored_refs.h model_key); their pieces are named "<id>#<k>".
std::optional<ApiError> load_files(Scene& scene, const Limits& limits,
                                   size_t memory_left = SIZE_MAX, ByteBudgetCache* cache = nullptr);

}  // namespace lightcast::api
