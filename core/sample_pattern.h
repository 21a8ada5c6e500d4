// Where the samples of a pixel go: stratified (one per cell of a grid), deterministic.
#pragma once

#include <cmath>
#include <glm/glm.hpp>
#include <vector>

namespace lightcast {

// Offsets in [0,1)^2 of `samples` samples in a pixel: one sample = the pixel centre (0.5, 0.5), as
// OpenGL samples; N > 1 = the centres of ceil(sqrt N) columns by as many rows as needed, the last
// row's cells widened so that the row is covered evenly. Every sample carries the same weight
// (box filter).
inline std::vector<glm::vec2> sample_offsets(int samples) {
  std::vector<glm::vec2> out;
  if (samples <= 1) return {glm::vec2(0.5f)};
  const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(samples))));
  const int rows = (samples + cols - 1) / cols;
  for (int r = 0; r < rows; ++r) {
    const int in_row = r + 1 < rows ? cols : samples - cols * (rows - 1);
    for (int c = 0; c < in_row; ++c) out.emplace_back((c + 0.5f) / in_row, (r + 0.5f) / rows);
  }
  return out;
}

}  // namespace lightcast
