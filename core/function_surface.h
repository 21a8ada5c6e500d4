// Height fields z = f(x, y) written as muparser expressions: checking, and sampling f with its
// gradient on a grid. The only place that knows muparser.
#pragma once

#include <optional>
#include <string>

#include "core/scene.h"

namespace lightcast {

// The vertices of a FunctionSurface grid, (nx + 1) * (ny + 1) of them, x fastest: positions
// (x, y, f(x, y)) and unit normals normalize(-df/dx, -df/dy, 1). Writes 3 floats per vertex to
// each array. Throws SceneError (field "primitive/z") for an invalid expression or where f or its
// gradient is not finite.
void sample_function_surface(const FunctionSurface& surface, float* positions, float* normals);

}  // namespace lightcast
