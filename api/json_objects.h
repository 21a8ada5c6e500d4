// The objects of a scene: geometry, transform, materials, normals and per-object state.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "api/json_reader.h"
#include "api/limits.h"
#include "core/scene.h"

namespace lightcast::api {

// `materials` are the scene's named materials, which objects may refer to by name.
std::vector<Object> read_objects(const JsonValue& value,
                                 const std::map<std::string, Material>& materials,
                                 const Limits& limits);

// {translate, rotate, scale} as T * R * S, or 16 numbers (column-major).
glm::mat4 read_transform(const JsonValue& value);

}  // namespace lightcast::api
