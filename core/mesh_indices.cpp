#include "core/mesh_indices.h"

#include <algorithm>
#include <numeric>
#include <string>

#include "core/error.h"
#include "core/prefault.h"
#include "core/shaded_mesh.h"

namespace lightcast {

std::vector<uint32_t> triangle_indices(const Mesh& mesh) {
  const size_t vertices = mesh.vertex_count();
  const size_t corners = 3 * mesh.triangle_count();
  // Every vertex and every corner must have a 32-bit index, with kNoSourceVertex left free:
  // splitting can make one output vertex per corner.
  if (vertices >= kNoSourceVertex || corners >= kNoSourceVertex) {
    throw SceneError("the mesh is too large for 32-bit vertex indices", "mesh/positions");
  }
  std::vector<uint32_t> indices;
  reserve_prefaulted(indices, corners);  // see prefault.h
  if (mesh.indices.empty()) {
    indices.resize(corners);
    std::iota(indices.begin(), indices.end(), uint32_t{0});
    return indices;
  }
  const auto first = mesh.indices.begin(), last = first + corners;
  // One vectorised pass to check, a second only to name the culprit.
  if (corners > 0 && *std::max_element(first, last) >= vertices) {
    const auto bad = std::find_if(first, last, [&](uint32_t v) { return v >= vertices; });
    throw SceneError("index " + std::to_string(*bad) + " is out of range: the mesh has " +
                         std::to_string(vertices) + " vertices",
                     "mesh/indices/" + std::to_string(bad - first));
  }
  indices.assign(first, last);
  return indices;
}

}  // namespace lightcast
