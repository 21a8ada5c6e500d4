// Float channel values to 8- or 16-bit integers, shared by the PNG writer and the OIIO encoders.
#pragma once

#include <cstdint>

namespace lightcast::api {

// round(clamp(v, 0, 1) * max), ties away from zero, exactly as a reader computing
// std::round(v * 255.0f) gets it: the product is rounded to float first, then + 0.5 is added in
// double (exact for any float below 2^29), so that a product just below n + 0.5 cannot round up
// to n + 1 as it can in float. NaN (which should not reach us) becomes 0, not undefined.
inline uint32_t quantise(float v, float max) {
  const float c = v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f;
  return static_cast<uint32_t>(static_cast<double>(c * max) + 0.5);
}

inline uint8_t quantise8(float v) {
  return static_cast<uint8_t>(quantise(v, 255.0f));
}
inline uint16_t quantise16(float v) {
  return static_cast<uint16_t>(quantise(v, 65535.0f));
}

}  // namespace lightcast::api
