// Triangulation of a model file's polygon: indices of its corners, counter-clockwise kept.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lightcast::io {

// Appends the triangles of polygon `corners` (indices into xyz `positions`) to `out`, as corner
// numbers 0..n-1 (3 per triangle, the polygon's winding kept). In the plane of its Newell
// normal: a convex polygon is fanned from corner 0; a concave one of at most 32 corners is
// ear-clipped, so it comes out right; a concave one with more corners, or one clipping cannot
// finish (self-intersecting, degenerate), is fanned (ear clipping's O(n^3) stays bounded).
void triangulate_polygon(const float* positions, const uint32_t* corners, size_t n,
                         std::vector<uint32_t>& out);

}  // namespace lightcast::io
