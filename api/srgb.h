// The sRGB transfer function as GL_FRAMEBUFFER_SRGB applies it when a fragment's colour is
// written to an sRGB colour buffer (EXT_framebuffer_sRGB; GL 3.0, section 4.1.8): the linear
// value clamped to [0,1], then
//   cs = 12.92 * cl                      for cl < 0.0031308
//   cs = 1.055 * cl^(1/2.4) - 0.055      otherwise,
// to R, G and B; alpha is written as it is. Computed in double and rounded to float once, so
// that quantising the result (api/pixel_quantise.h) gives the integer nearest to the exact
// formula's, except where that lies within a float's rounding of a half.
#pragma once

#include <cmath>
#include <cstddef>

namespace lightcast::api {

// One channel. NaN (which should not reach us) becomes 0, as quantise() makes it.
inline float linear_to_srgb(float linear) {
  const double c = linear > 0.0f ? (linear < 1.0f ? double(linear) : 1.0) : 0.0;
  if (c < 0.0031308) return static_cast<float>(12.92 * c);
  return static_cast<float>(1.055 * std::pow(c, 1.0 / 2.4) - 0.055);
}

// `count` RGBA pixels from `src` into `dst` (which may be `src`): R, G, B encoded, A copied.
inline void linear_to_srgb_rgba(const float* src, size_t count, float* dst) {
  for (size_t i = 0; i < count; ++i, src += 4, dst += 4) {
    dst[0] = linear_to_srgb(src[0]);
    dst[1] = linear_to_srgb(src[1]);
    dst[2] = linear_to_srgb(src[2]);
    dst[3] = src[3];
  }
}

}  // namespace lightcast::api
