// The Phong samples' vector interpolation against the plain formula, written out here: the
// weighted sum of three vertices, the normal renormalised (a zero normal stays zero, as
// GL_NORMALIZE), and the lanes past the count zero for the lighting kernel.
#include "core/render_phong.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "core/lighting_batch.h"

namespace lightcast {
namespace {

TEST(RenderPhong, InterpolatesPositionsAndRenormalisesNormals) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> coord(-5.0f, 5.0f), weight(0.0f, 1.0f);
  const size_t vertices = 40;
  std::vector<float> positions(3 * vertices + 1), normals(3 * vertices);
  for (float& x : positions) x = coord(rng);
  for (float& x : normals) x = coord(rng);
  // Vertices 0 and 1 have opposite normals: their midpoint's normal is zero.
  for (int k = 0; k < 3; ++k) normals[3 + k] = -normals[k];

  const size_t count = 37;  // not a whole number of lanes
  std::vector<uint32_t> i0(count), i1(count), i2(count);
  std::vector<float> w0(count), w1(count), w2(count);
  std::uniform_int_distribution<uint32_t> vertex(0, vertices - 1);
  for (size_t j = 0; j < count; ++j) {
    i0[j] = vertex(rng), i1[j] = vertex(rng), i2[j] = vertex(rng);
    const float a = weight(rng), b = weight(rng) * (1.0f - a);
    w0[j] = a, w1[j] = b, w2[j] = 1.0f - a - b;
  }
  i0[5] = 0, i1[5] = 1, i2[5] = 2, w0[5] = 0.5f, w1[5] = 0.5f, w2[5] = 0.0f;

  const size_t padded = padded_to_lanes(count);
  std::vector<float> px(padded, -1.0f), py(padded, -1.0f), pz(padded, -1.0f), nx(padded, -1.0f),
      ny(padded, -1.0f), nz(padded, -1.0f);
  interpolate_eye_samples(positions.data(), normals.data(), vertices, i0.data(), i1.data(),
                          i2.data(), w0.data(), w1.data(), w2.data(), count, px.data(), py.data(),
                          pz.data(), nx.data(), ny.data(), nz.data());
  for (size_t j = 0; j < count; ++j) {
    double p[3], n[3], len2 = 0.0;
    for (int k = 0; k < 3; ++k) {
      p[k] = double(positions[3 * i0[j] + k]) * w0[j] + double(positions[3 * i1[j] + k]) * w1[j] +
             double(positions[3 * i2[j] + k]) * w2[j];
      n[k] = double(normals[3 * i0[j] + k]) * w0[j] + double(normals[3 * i1[j] + k]) * w1[j] +
             double(normals[3 * i2[j] + k]) * w2[j];
      len2 += n[k] * n[k];
    }
    const float got_p[3] = {px[j], py[j], pz[j]}, got_n[3] = {nx[j], ny[j], nz[j]};
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(got_p[k], p[k], 1e-5) << "sample " << j;
      if (j == 5) {
        EXPECT_EQ(got_n[k], 0.0f) << "the zero normal stays zero";
      } else {
        EXPECT_NEAR(got_n[k], n[k] / std::sqrt(len2), 1e-5) << "sample " << j;
      }
    }
  }
  for (size_t j = count; j < padded; ++j) {
    for (const std::vector<float>* a : {&px, &py, &pz, &nx, &ny, &nz})
      EXPECT_EQ((*a)[j], 0.0f) << "padding lane " << j;
  }

  // Meshes of 2^32 / 3 vertices or more take 64-bit offsets: told the mesh is that large (the
  // indices used stay small), the same samples give the same values, bit for bit.
  std::vector<float> qx(padded), qy(padded), qz(padded), mx(padded), my(padded), mz(padded);
  interpolate_eye_samples(positions.data(), normals.data(), size_t{UINT32_MAX}, i0.data(),
                          i1.data(), i2.data(), w0.data(), w1.data(), w2.data(), count, qx.data(),
                          qy.data(), qz.data(), mx.data(), my.data(), mz.data());
  EXPECT_EQ(qx, px);
  EXPECT_EQ(qy, py);
  EXPECT_EQ(qz, pz);
  EXPECT_EQ(mx, nx);
  EXPECT_EQ(my, ny);
  EXPECT_EQ(mz, nz);
}

}  // namespace
}  // namespace lightcast
