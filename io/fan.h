// Triangulation of a model file's polygon: indices of its corners, counter-clockwise kept.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lightcast::io {

// Appends the triangles of polygon `corners` (indices into xyz `positions`) to `out`, as corner
// numbers 0..n-1 (3 per triangle, the polygon's winding kept). Triangles stay as they are; other
// polygons are ear-clipped in the plane of their Newell normal, so concave ones come out right;
// a polygon that clipping cannot finish (self-intersecting, degenerate) is fanned from corner 0.
void triangulate_polygon(const float* positions, const uint32_t* corners, size_t n,
                         std::vector<uint32_t>& out);

}  // namespace lightcast::io
