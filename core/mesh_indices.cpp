#include "core/mesh_indices.h"

#include <algorithm>
#include <numeric>
#include <string>

#include "core/cancellation.h"
#include "core/error.h"
#include "core/memory.h"
#include "core/shaded_mesh.h"

namespace lightcast {
namespace {

// The passes below over every corner go in blocks, with a cancellation check before each: a
// block is a fraction of a millisecond of work.
constexpr size_t kBlock = size_t{1} << 18;

}  // namespace

std::vector<uint32_t> triangle_indices(const Mesh& mesh) {
  const size_t vertices = mesh.vertex_count();
  const size_t corners = 3 * mesh.triangle_count();
  // Every vertex and every corner must have a 32-bit index, with kNoSourceVertex left free:
  // splitting can make one output vertex per corner.
  if (vertices >= kNoSourceVertex || corners >= kNoSourceVertex) {
    throw SceneError("the mesh is too large for 32-bit vertex indices", "mesh/positions");
  }
  std::vector<uint32_t> indices;
  reserve_prefaulted(indices, corners);  // see memory.h
  if (mesh.indices.empty()) {
    indices.resize(corners);
    for (size_t b = 0; b < corners; b += kBlock) {
      throw_if_cancelled();
      std::iota(indices.begin() + b, indices.begin() + std::min(corners, b + kBlock), uint32_t(b));
    }
    return indices;
  }
  const auto first = mesh.indices.begin(), last = first + corners;
  // One vectorised pass to check, a second only to name the culprit.
  uint32_t largest = 0;
  for (size_t b = 0; b < corners; b += kBlock) {
    throw_if_cancelled();
    largest =
        std::max(largest, *std::max_element(first + b, first + std::min(corners, b + kBlock)));
  }
  if (corners > 0 && largest >= vertices) {
    const auto bad = std::find_if(first, last, [&](uint32_t v) { return v >= vertices; });
    throw SceneError("index " + std::to_string(*bad) + " is out of range: the mesh has " +
                         std::to_string(vertices) + " vertices",
                     "mesh/indices/" + std::to_string(bad - first));
  }
  for (size_t b = 0; b < corners; b += kBlock) {
    throw_if_cancelled();
    indices.insert(indices.end(), first + b, first + std::min(corners, b + kBlock));
  }
  return indices;
}

}  // namespace lightcast
