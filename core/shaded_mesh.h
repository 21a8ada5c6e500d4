// A mesh ready to light: one normal per vertex, vertices split where normals differ.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

namespace lightcast {

inline constexpr uint32_t kNoSourceVertex = std::numeric_limits<uint32_t>::max();

struct ShadedMesh {
  std::vector<float> positions;   // xyz per vertex, object space
  std::vector<float> normals;     // xyz per vertex, object space, unit (or zero where undefined)
  std::vector<float> colors;      // RGBA per vertex, carried from the input mesh, or empty
  std::vector<uint32_t> indices;  // 3 per triangle, counter-clockwise front faces
  // For each vertex, the input vertex it was made from (kNoSourceVertex for generated geometry).
  std::vector<uint32_t> source_vertex;
  // False only when the vertices are exactly the input's, in the input's order.
  bool vertex_set_changed = false;

  size_t vertex_count() const { return positions.size() / 3; }
  size_t triangle_count() const { return indices.size() / 3; }
};

}  // namespace lightcast
