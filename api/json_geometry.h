// The geometry of an object: mesh (JSON arrays or base64 buffers), file, or primitive.
#pragma once

#include <cstddef>

#include "api/json_reader.h"
#include "api/limits.h"
#include "core/scene.h"

namespace lightcast::api {

// What the objects read so far have used of the request's vertex and triangle limits.
struct GeometryBudget {
  const Limits& limits;
  size_t vertices = 0;
  size_t triangles = 0;
};

// Sizes are checked against the budget before anything is allocated for them.
Mesh read_mesh(const JsonValue& value, GeometryBudget& budget);
FileGeometry read_file_geometry(const JsonValue& value);
Primitive read_primitive(const JsonValue& value, GeometryBudget& budget);

}  // namespace lightcast::api
