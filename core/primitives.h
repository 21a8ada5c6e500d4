// Analytic surfaces, tessellated in object space with their exact (gradient) normals.
#pragma once

#include <optional>
#include <string>

#include "core/scene.h"
#include "core/shaded_mesh.h"

namespace lightcast {

// Triangles (counter-clockwise seen from outside) with analytic unit normals, one per vertex.
// Throws SceneError for a function surface whose expression cannot be evaluated.
Mesh tessellate(const Primitive& primitive);

// Number of triangles tessellate() will make, computed without making them (for limits).
size_t primitive_triangle_count(const Primitive& primitive);

// The parser's message (with the character position) when `expression` is not a valid function
// of x and y, or nullopt.
std::optional<std::string> function_expression_error(const std::string& expression);

}  // namespace lightcast
