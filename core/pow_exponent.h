// An exponent of the lighting equation (the specular shininess, a spot exponent), prepared for
// the vector kernel's x^s (simd::pow01): a whole exponent is computed by square-and-multiply,
// which is both correctly rounded and several times cheaper than exp2(s log2 x), but needs to
// know below which x the power underflows (subnormal operands are slow on x86).
#pragma once

#include <array>
#include <cmath>

namespace lightcast {

inline constexpr int kMaxWholeExponent = 128;  // GL's range of shininess and spot exponents

struct PowExponent {
  float s = 0.0f;
  int whole = 0;       // s when s is a whole number in [0, kMaxWholeExponent], else -1
  float flush = 0.0f;  // whole > 0: below this x, x^s < 2^-126 and is taken as 0
};

// For each n, the smallest float x with x^n >= 2^-126 (a normal float): then x^k is normal for
// every k <= n too, so square-and-multiply never meets a subnormal operand. Computed once.
inline float whole_power_flush(int n) {
  static const std::array<float, kMaxWholeExponent + 1> table = [] {
    std::array<float, kMaxWholeExponent + 1> t{};
    const double min_normal = std::exp2(-126.0);
    for (int k = 1; k <= kMaxWholeExponent; ++k) {
      const auto enough = [&](float x) {
        return std::pow(static_cast<double>(x), k) >= min_normal;
      };
      float x = static_cast<float>(std::exp2(-126.0 / k));
      while (!enough(x)) x = std::nextafter(x, 1.0f);
      while (enough(std::nextafter(x, 0.0f))) x = std::nextafter(x, 0.0f);
      t[k] = x;
    }
    return t;
  }();
  return table[n];
}

inline PowExponent pow_exponent(float s) {
  PowExponent e;
  e.s = s;
  const bool whole = s >= 0.0f && s <= kMaxWholeExponent && s == std::floor(s);
  e.whole = whole ? static_cast<int>(s) : -1;
  if (e.whole > 0) e.flush = whole_power_flush(e.whole);
  return e;
}

}  // namespace lightcast
