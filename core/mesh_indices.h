// The corners of a Mesh's triangles as an explicit, checked index list.
#pragma once

#include <cstdint>
#include <vector>

#include "core/scene.h"

namespace lightcast {

// 3 indices per triangle: the mesh's own, or 0,1,2, 3,4,5, ... when it has none (a triangle
// list). Trailing indices or positions that do not make a whole triangle are left out. Throws
// SceneError for an index out of range (field "mesh/indices/<i>") and for a mesh too large for
// 32-bit indices, so that no caller ever reads outside the positions.
std::vector<uint32_t> triangle_indices(const Mesh& mesh);

}  // namespace lightcast
