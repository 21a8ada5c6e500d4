// Sixteen floats at a time with GCC's generic vector extensions: the lighting kernel is written
// with these, so it is vectorised by construction (GCC lowers a 64-byte vector to one AVX-512, two
// AVX2 or four SSE operations for whichever target_clones clone runs), rather than relying on the
// auto-vectoriser, which gives up on this loop body ("control flow in loop") once the exponent
// code sits under its selects.
#pragma once

#include <cstdint>
#include <cstring>

#include "core/pow_exponent.h"

namespace lightcast::simd {

inline constexpr int kLanes = 16;
typedef float vf __attribute__((vector_size(64)));
typedef int32_t vi __attribute__((vector_size(64)));
typedef uint32_t vu __attribute__((vector_size(64)));
typedef double vd __attribute__((vector_size(128)));  // 16 doubles: two AVX-512 registers

[[gnu::always_inline]] inline vf load(const float* p) {
  vf v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
[[gnu::always_inline]] inline void store(float* p, vf v) {
  std::memcpy(p, &v, sizeof v);
}
[[gnu::always_inline]] inline vf splat(float x) {
  return vf{} + x;
}

// Comparisons give lane masks (-1 / 0); select picks a where the mask is set. Bitwise, not
// `mask ? a : b`: GCC 12 splits the vector conditional into lane extracts in code compiled under
// `#pragma GCC target` (lighting_batch.cpp), and the bitwise form is as cheap everywhere.
[[gnu::always_inline]] inline vf select(vi mask, vf a, vf b) {
  return (vf)(((vi)a & mask) | ((vi)b & ~mask));
}
[[gnu::always_inline]] inline vf max0(vf a) {
  return select(a > 0.0f, a, splat(0.0f));
}

// 1/sqrt(x) for x >= 0, to float precision: the bit-trick estimate (3.4% error) refined by three
// Newton steps (1.8e-3, 4.7e-6, then float rounding). For x = 0 the result is a large finite
// number, so x * rsqrt(x) = 0 there.
[[gnu::always_inline]] inline vf rsqrt(vf x) {
  vf y = (vf)(vu{} + 0x5F375A86u - ((vu)x >> 1));
  const vf half = x * 0.5f;
  for (int i = 0; i < 3; ++i) y = y * (1.5f - half * y * y);
  return y;
}

// log2(x) for finite x > 0: mantissa centred on 1 in [sqrt(1/2), sqrt(2)), then
// ln(m) = 2 atanh(t), t = (m - 1) / (m + 1), |t| <= 0.1716, odd series to t^9 (next term < 4e-10).
[[gnu::always_inline]] inline vf log2(vf x) {
  const vu bits = (vu)x;
  vi e = (vi)(bits >> 23) - 127;
  vf m = (vf)((bits & 0x007FFFFFu) | 0x3F800000u);
  const vi high = m > 1.41421356f;
  m = select(high, m * 0.5f, m);
  e = e - high;  // high is -1 where set
  const vf t = (m - 1.0f) / (m + 1.0f);
  const vf t2 = t * t;
  const vf series =
      t *
      (2.0f + t2 * (2.0f / 3.0f + t2 * (2.0f / 5.0f + t2 * (2.0f / 7.0f + t2 * (2.0f / 9.0f)))));
  return __builtin_convertvector(e, vf) + series * 1.44269504f;
}

// 2^y for y <= 0, flushed to 2^-126 (the smallest normal float) below -126.
[[gnu::always_inline]] inline vf exp2_nonpositive(vf y) {
  const vf yc = select(y < -126.0f, splat(-126.0f), y);
  const vi i = __builtin_convertvector(yc - 0.5f, vi);  // truncation: rounds half down for yc <= 0
  const vf f = yc - __builtin_convertvector(i, vf);     // [-0.5, 0.5]
  // Cephes exp2f: 2^f on [-0.5, 0.5], relative error 1.7e-7.
  const vf p =
      1.0f + f * (6.931472028550421e-1f +
                  f * (2.402264791363012e-1f +
                       f * (5.550332471162809e-2f +
                            f * (9.618437357674640e-3f +
                                 f * (1.339887440266574e-3f + f * 1.535336188319500e-4f)))));
  return p * (vf)((i + 127) << 23);
}

// x^s for x in [0, 1], s >= 0 (the specular and spot exponents), with 0^0 = 1 and 0^s = 0. Its
// error is that of rounding s * log2(x) to float: relative 4e-6 where the result is above 1e-4,
// absolute 1e-7 everywhere (tests/simd_math_test.cpp). Why not glibc's vector powf: it sends every
// lane with x = 0 to the scalar powf, and half the vertices face away from each light.
[[gnu::always_inline]] inline vf pow01(vf x, float s) {
  const vf tiny = splat(1.17549435e-38f);
  const vf r = exp2_nonpositive(s * log2(select(x > tiny, x, tiny)));
  return select(x > 0.0f, r, splat(s == 0.0f ? 1.0f : 0.0f));
}

// x^n for x in [0, 1] and a whole n in [1, 128] by square-and-multiply in double precision: at
// most 12 products (n = 127); each squaring doubles the relative error so far, so the double
// result is within ~127 * 2^-53 (1.4e-14) of x^n, far below the final rounding to float: the
// correctly rounded power except within ~2^-46 of a midpoint between two floats (none found over
// all floats of [0.5, 1); tests/simd_math_test.cpp checks it for every n). x below `flush` gives
// x^n < 2^-126: 0, and no operand is ever subnormal.
[[gnu::always_inline]] inline vf pow_whole(vf x, int n, float flush) {
  if (n <= 0) return splat(1.0f);  // x^0 = 1; callers pass n >= 1 (and the loop below needs it)
  const vi keep = x >= flush;
  vd b = __builtin_convertvector(select(keep, x, splat(flush)), vd);
  unsigned bits = static_cast<unsigned>(n);
  while (!(bits & 1u)) b = b * b, bits >>= 1;
  vd r = b;  // x^(the lowest set bit of n)
  for (bits >>= 1; bits; bits >>= 1) {
    b = b * b;
    if (bits & 1u) r = r * b;
  }
  return select(keep, __builtin_convertvector(r, vf), splat(0.0f));
}

// x^s for a prepared exponent: whole exponents by pow_whole (the common case: GL's shininess and
// spot exponents are usually whole numbers), others by pow01 above.
[[gnu::always_inline]] inline vf pow01(vf x, const PowExponent& e) {
  if (e.whole == 0) return splat(1.0f);  // x^0 = 1, 0^0 included (the spec)
  if (e.whole > 0) return pow_whole(x, e.whole, e.flush);
  return pow01(x, e.s);
}

}  // namespace lightcast::simd
