// A rendered image: unassociated (straight) RGBA floats, rows from the top, as computed (no gamma).
#pragma once

#include <cstddef>
#include <vector>

#include "core/memory.h"

namespace lightcast {

struct Image {
  int width = 0;
  int height = 0;
  // 4 * width * height, row 0 is the top of the image. A Buffer: the renderer writes every pixel,
  // so sizing it does not zero-fill 33 MB of a 1080p frame first.
  Buffer<float> rgba;

  float* pixel(int x, int y) { return &rgba[4 * (static_cast<size_t>(y) * width + x)]; }
  const float* pixel(int x, int y) const { return &rgba[4 * (static_cast<size_t>(y) * width + x)]; }
};

}  // namespace lightcast
