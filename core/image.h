// A rendered image: unassociated (straight) RGBA floats, rows from the top, as computed (no gamma).
#pragma once

#include <cstddef>
#include <vector>

namespace lightcast {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<float> rgba;  // 4 * width * height, row 0 is the top of the image

  float* pixel(int x, int y) { return &rgba[4 * (static_cast<size_t>(y) * width + x)]; }
  const float* pixel(int x, int y) const {
    return &rgba[4 * (static_cast<size_t>(y) * width + x)];
  }
};

}  // namespace lightcast
