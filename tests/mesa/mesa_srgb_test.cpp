// color_space "srgb" against Mesa's GL_FRAMEBUFFER_SRGB: (a) how llvmpipe encodes single
// fragments into a GL_SRGB8_ALPHA8 buffer, against the exact transfer function of GL 3.0 section
// 4.1.8; (b) random scenes drawn by Mesa into such a buffer with GL_FRAMEBUFFER_SRGB enabled,
// against lightcast's render through api/srgb.h (the function every encoder applies before it
// quantises; tests/srgb_test.cpp checks the encoders against it), with the interior mask and
// tolerance of the linear image tests (image_agreement.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "api/srgb.h"
#include "tests/mesa/image_agreement.h"
#include "tests/mesa/image_scenes.h"
#include "tests/mesa/mesa_image.h"

namespace lightcast::mesa {
namespace {

// The spec's formula in double, to 8 bits.
int exact_srgb8(double v) {
  const double c = std::clamp(v, 0.0, 1.0);
  const double s = c < 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
  return int(std::lround(s * 255));
}

TEST(MesaSrgb, FragmentsAreEncodedByTheTransferFunction) {
  // 4096 levels over [0,1] in each of R, G, B (shifted apart), alpha a ramp of its own.
  constexpr int kLevels = 4096;
  std::vector<Color> colors(kLevels);
  for (int i = 0; i < kLevels; ++i) {
    const float t = float(i) / (kLevels - 1);
    colors[i] = Color(t, std::fmod(t + 0.37f, 1.0f), t * t, 1.0f - t);
  }
  const std::vector<uint8_t> gl = mesa_srgb_fragments(colors);
  ASSERT_EQ(gl.size(), 4u * kLevels);
  int max_diff = 0, off_by_one = 0, alpha_diff = 0;
  for (int i = 0; i < kLevels; ++i) {
    for (int c = 0; c < 3; ++c) {
      const int d = std::abs(int(gl[4 * i + c]) - exact_srgb8(colors[i][c]));
      max_diff = std::max(max_diff, d);
      off_by_one += d == 1;
      if (d > 1 && max_diff == d)
        ADD_FAILURE() << "level " << i << " channel " << c << " (" << colors[i][c] << "): Mesa "
                      << int(gl[4 * i + c]) << ", the formula " << exact_srgb8(colors[i][c]);
    }
    // Alpha is not encoded: stored as an 8-bit UNORM (GL's rounding, to nearest).
    alpha_diff =
        std::max(alpha_diff, std::abs(int(gl[4 * i + 3]) - int(std::lround(colors[i].a * 255.0))));
  }
  std::printf(
      "llvmpipe sRGB encoding vs the exact formula, %d levels x 3 channels: max diff %d/255,"
      " %d samples off by one\n",
      kLevels, max_diff, off_by_one);
  EXPECT_LE(max_diff, 1);
  EXPECT_LE(alpha_diff, 1);
  // Not the identity: the buffer really encodes (linear 0.5 is sRGB 188, not 128).
  const std::vector<uint8_t> half = mesa_srgb_fragments({Color(0.5f, 0.5f, 0.5f, 0.5f)});
  EXPECT_NEAR(half[0], 188, 1);
  EXPECT_NEAR(half[3], 128, 1);
}

// lightcast's frame with R, G and B through the transfer function, as color_space srgb encodes it.
Image srgb_encoded(Image image) {
  api::linear_to_srgb_rgba(image.rgba.data(), image.rgba.size() / 4, image.rgba.data());
  return image;
}

// Mesa's bytes as floats k / 255, which image_agreement's quantise() gives back exactly.
Image as_floats(const std::vector<uint8_t>& bytes, int w, int h) {
  Image image{w, h, Buffer<float>(bytes.size(), 0.0f)};
  for (size_t i = 0; i < bytes.size(); ++i) image.rgba[i] = float(bytes[i]) / 255.0f;
  return image;
}

TEST(MesaSrgb, RandomScenesMatchGl) {
  constexpr int kScenes = 24;
  constexpr unsigned kSeed = 20261221;
  Rand r(kSeed);
  ImageAgreement total;
  // As the other random-scene tests: coverage over all the scenes (one random scene may show
  // its objects mostly as edges; which one depends on the compiler's float contraction).
  CompareOptions options;
  options.check_coverage = false;
  for (int i = 0; i < kScenes; ++i) {
    std::string description;
    const Scene s = random_scene(r, description);
    const std::string name = "srgb random " + std::to_string(i);
    std::printf("%s: %s\n", name.c_str(), description.c_str());
    const Image gl = as_floats(mesa_render_srgb(s), s.image.width, s.image.height);
    const ImageAgreement a = compare_images(s, gl, mesa_triangle_ids(s),
                                            srgb_encoded(lightcast_image(s)), name, options);
    EXPECT_LE(a.max_diff, kTolerance) << name << " (" << description << ")";
    total.add(a);
  }
  total.print("all srgb random scenes");
  EXPECT_EQ(total.failures, 0u);
  EXPECT_GE(total.mask_share(), kMinInteriorShare);
  EXPECT_GE(total.interior, kMinCompared);
}

TEST(MesaSrgb, TheBackgroundIsEncodedToo) {
  // glClear goes through GL_FRAMEBUFFER_SRGB as fragments do; lightcast encodes the background.
  Scene s = base_scene();
  s.image.width = 8;
  s.image.height = 4;
  s.image.background = Color(0.5f, 0.18f, 0.01f, 0.25f);
  const std::vector<uint8_t> gl = mesa_render_srgb(s);
  const Image ours = srgb_encoded(lightcast_image(s));
  for (size_t i = 0; i < gl.size(); ++i) EXPECT_NEAR(int(gl[i]), quantise(ours.rgba[i]), 1) << i;
  EXPECT_NEAR(int(gl[0]), 188, 1);
  EXPECT_NEAR(int(gl[1]), 118, 1);
  EXPECT_NEAR(int(gl[2]), 25, 1);
  EXPECT_NEAR(int(gl[3]), 64, 1);
}

}  // namespace
}  // namespace lightcast::mesa
