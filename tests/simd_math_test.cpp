// The vector math of the lighting kernel against double-precision libm, lane by lane.
#include "core/simd_math.h"

#include <gtest/gtest.h>

#include <cmath>

namespace lightcast::simd {
namespace {

float pow01_lane(float x, float s) {
  vf v = splat(x);
  return pow01(v, s)[3];
}

TEST(SimdMath, Pow01RelativeErrorOverTheDomain) {
  double worst = 0, worst_absolute = 0;
  for (int i = 1; i <= 20000; ++i) {
    // x from 1e-6 to 1, denser near 1 where highlights live.
    const float x =
        i <= 10000 ? std::pow(10.0f, -6.0f + 6.0f * i / 10000) : 1.0f - (i - 10000) * 1e-5f;
    for (float s : {0.5f, 1.0f, 2.0f, 5.0f, 10.0f, 30.0f, 64.0f, 100.0f, 127.9f, 128.0f}) {
      const double exact = std::pow(static_cast<double>(x), static_cast<double>(s));
      const double err = std::abs(pow01_lane(x, s) - exact);
      worst_absolute = std::max(worst_absolute, err);
      if (exact >= 1e-4) worst = std::max(worst, err / exact);
    }
  }
  // Where the result matters (>= 1e-4, |s log2 x| <= 13.3) the float rounding of s * log2(x)
  // (ulp 9.5e-7 at 13.3) bounds the relative error near ln2 * 2 ulp = 1.3e-6; allow 4e-6.
  EXPECT_LT(worst, 4e-6);
  EXPECT_LT(worst_absolute, 2e-7);
}

TEST(SimdMath, Pow01SpecialValues) {
  EXPECT_EQ(pow01_lane(0.0f, 0.0f), 1.0f);  // the spec: shininess 0 means factor 1
  EXPECT_EQ(pow01_lane(0.0f, 3.0f), 0.0f);
  EXPECT_EQ(pow01_lane(0.0f, 0.01f), 0.0f);
  EXPECT_EQ(pow01_lane(1.0f, 128.0f), 1.0f);
  EXPECT_EQ(pow01_lane(0.5f, 0.0f), 1.0f);
  EXPECT_FLOAT_EQ(pow01_lane(0.5f, 1.0f), 0.5f);
  EXPECT_FLOAT_EQ(pow01_lane(0.25f, 0.5f), 0.5f);
  EXPECT_LE(pow01_lane(1e-30f, 128.0f), 1.2e-38f);  // flushed to the smallest normal float
}

TEST(SimdMath, RsqrtToFloatPrecision) {
  double worst = 0;
  for (int i = -300; i <= 300; ++i) {
    const float x = std::pow(10.0f, i / 10.0f);
    const double exact = 1.0 / std::sqrt(static_cast<double>(x));
    worst = std::max(worst, std::abs(rsqrt(splat(x))[0] - exact) / exact);
  }
  EXPECT_LT(worst, 3e-7);  // a couple of float ulps
  EXPECT_EQ((splat(0.0f) * rsqrt(splat(0.0f)))[0], 0.0f);
}

TEST(SimdMath, LanesAreIndependent) {
  alignas(64) float in[kLanes], out[kLanes];
  for (int i = 0; i < kLanes; ++i) in[i] = (i + 1) / 17.0f;
  store(out, pow01(load(in), 7.5f));
  for (int i = 0; i < kLanes; ++i) EXPECT_EQ(out[i], pow01_lane(in[i], 7.5f)) << i;
}

}  // namespace
}  // namespace lightcast::simd
