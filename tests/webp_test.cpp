// WebP output (api/webp_writer.h through encode_image): decoded again by libwebp's own decoder,
// lossless exactly, lossy within a PSNR bound, alpha straight and kept.
#include <gtest/gtest.h>
#include <webp/decode.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "api/image_encoder.h"
#include "api/pixel_quantise.h"
#include "api/srgb.h"
#include "api/webp_writer.h"

namespace lightcast::api {
namespace {

// Smooth shading, hard edges and a half-transparent, a fully transparent (with colour) region.
Image rendered_like(int width, int height) {
  Image image{width, height, Buffer<float>(4 * size_t(width) * height, 0.0f)};
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      float* p = image.pixel(x, y);
      const float dx = (x - width / 2.0f) / width, dy = (y - height / 2.0f) / height;
      const bool inside = dx * dx + dy * dy < 0.12f;
      p[0] = inside ? 0.6f + 0.35f * std::cos(6 * dx) : 0.1f;
      p[1] = inside ? 0.3f + 0.3f * std::sin(5 * dy) : 0.2f;
      p[2] = inside ? 0.2f + 0.6f * dx * dx : 0.7f;
      p[3] = inside ? 1.0f : (x < width / 4 ? 0.0f : 0.5f);
    }
  return image;
}

std::vector<uint8_t> decode_webp(const std::string& bytes, int& width, int& height) {
  uint8_t* px =
      WebPDecodeRGBA(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), &width, &height);
  EXPECT_NE(px, nullptr);
  if (!px) return {};
  std::vector<uint8_t> out(px, px + 4 * size_t(width) * height);
  WebPFree(px);
  return out;
}

OutputSettings webp(std::optional<int> quality = std::nullopt) {
  OutputSettings o;
  o.format = ImageFormat::webp;
  o.format_given = true;
  o.quality = quality;
  return o;
}

TEST(Webp, LosslessDecodesToTheQuantisedPixelsExactly) {
  const Image image = rendered_like(173, 111);
  const std::string file = encode_image(image, webp());
  ASSERT_GE(file.size(), 12u);
  EXPECT_EQ(file.substr(0, 4), "RIFF");
  EXPECT_EQ(file.substr(8, 4), "WEBP");
  EXPECT_EQ(file.substr(12, 4), "VP8L");  // the lossless bitstream
  int w = 0, h = 0;
  const auto px = decode_webp(file, w, h);
  ASSERT_EQ(w, image.width);
  ASSERT_EQ(h, image.height);
  // Every sample, the colour under alpha 0 and the straight (not premultiplied) colour of the
  // alpha 0.5 pixels included.
  size_t bad = 0;
  for (size_t i = 0; i < px.size(); ++i)
    if (px[i] != quantise8(image.rgba[i])) ++bad;
  EXPECT_EQ(bad, 0u);
}

TEST(Webp, SrgbLosslessHoldsTheEncodedColours) {
  const Image image = rendered_like(64, 48);
  OutputSettings o = webp();
  o.color_space = ColorSpace::srgb;
  int w = 0, h = 0;
  const auto px = decode_webp(encode_image(image, o), w, h);
  ASSERT_EQ(px.size(), image.rgba.size());
  for (size_t i = 0; i < px.size(); ++i) {
    const float v = i % 4 == 3 ? image.rgba[i] : linear_to_srgb(image.rgba[i]);
    ASSERT_EQ(px[i], quantise8(v)) << i;
  }
}

double psnr(const std::vector<uint8_t>& a, const Image& image, bool alpha) {
  double se = 0;
  size_t n = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if ((i % 4 == 3) != alpha) continue;
    const double d = double(a[i]) - quantise8(image.rgba[i]);
    se += d * d;
    ++n;
  }
  return se == 0 ? INFINITY : 10 * std::log10(255.0 * 255.0 / (se / n));
}

// Smooth shading only (a lit surface filling the frame), alpha a smooth ramp.
Image smooth(int width, int height) {
  Image image{width, height, Buffer<float>(4 * size_t(width) * height, 0.0f)};
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      float* p = image.pixel(x, y);
      const float u = float(x) / width, v = float(y) / height;
      p[0] = 0.5f + 0.4f * std::cos(3 * u + v);
      p[1] = 0.4f + 0.3f * std::sin(4 * v);
      p[2] = 0.3f + 0.2f * u * v;
      p[3] = 0.5f + 0.5f * u;
    }
  return image;
}

TEST(Webp, LossyIsCloseAndKeepsAlphaExactly) {
  // Bounds measured with libwebp 1.2.4 and set a little below (sharp YUV, default preset): on
  // smooth shading 40.7, 42.7 and 46.7 dB at quality 30, 75, 95. Across hard saturated
  // silhouettes VP8's half-resolution chroma costs more (about 30 dB whatever the quality),
  // which the second image only bounds from below.
  const Image soft = smooth(160, 120), hard = rendered_like(160, 120);
  double previous = 0;
  size_t previous_size = 0;
  for (int q : {30, 75, 95}) {
    for (const Image* image : {&soft, &hard}) {
      const std::string file = encode_image(*image, webp(q));
      EXPECT_EQ(file.substr(12, 4), "VP8X") << q;  // extended: VP8 with an ALPH chunk
      EXPECT_NE(file.find("ALPH"), std::string::npos) << q;
      int w = 0, h = 0;
      const auto px = decode_webp(file, w, h);
      ASSERT_EQ(px.size(), image->rgba.size());
      const double colour = psnr(px, *image, false);
      std::printf("webp quality %d, %s: %zu bytes, colour PSNR %.2f dB\n", q,
                  image == &soft ? "smooth" : "silhouettes", file.size(), colour);
      EXPECT_EQ(psnr(px, *image, true), INFINITY) << q;  // alpha stored losslessly
      if (image == &hard) {
        EXPECT_GT(colour, 27.0) << q;
        continue;
      }
      EXPECT_GT(colour, q == 30 ? 39.0 : q == 75 ? 41.0 : 45.0) << q;
      EXPECT_GT(colour, previous) << q;  // better with quality, and bigger
      EXPECT_GT(file.size(), previous_size) << q;
      previous = colour;
      previous_size = file.size();
    }
  }
}

TEST(Webp, SameBytesEveryTime) {
  const Image image = rendered_like(90, 70);
  EXPECT_EQ(encode_image(image, webp()), encode_image(image, webp()));
  EXPECT_EQ(encode_image(image, webp(80)), encode_image(image, webp(80)));
}

TEST(Webp, SizeBoundHoldsForNoise) {
  Image noise{257, 129, Buffer<float>(4 * 257 * 129, 0.0f)};
  uint32_t h = 777;
  for (float& v : noise.rgba) {
    h = h * 1664525u + 1013904223u;
    v = static_cast<float>(h >> 8) / 16777216.0f;
  }
  const size_t bound = encoded_size_bound(257, 129, ImageFormat::webp, 8);
  for (std::optional<int> q :
       {std::optional<int>(), std::optional<int>(100), std::optional<int>(1)}) {
    const size_t size = encode_image(noise, webp(q)).size();
    EXPECT_LE(size, bound) << q.value_or(0);
  }
}

TEST(Webp, EightBitOnlyAndAtMost16383ASide) {
  OutputSettings o = webp();
  o.bit_depth = 16;
  ASSERT_TRUE(check_output(o).has_value());
  EXPECT_NE(check_output(o)->find("webp"), std::string::npos);
  EXPECT_EQ(output_problem(o, ImageSettings{})->pointer, "/output/bit_depth");
  ImageSettings wide;
  wide.width = 16384;
  wide.height = 2;
  const auto problem = output_problem(webp(), wide);
  ASSERT_TRUE(problem.has_value());
  EXPECT_EQ(problem->pointer, "/image/width");
  wide.width = 16383;
  EXPECT_FALSE(output_problem(webp(), wide).has_value());
  wide.region = Region{0, 0, 20000, 2};
  EXPECT_EQ(output_problem(webp(), wide)->pointer, "/image/region");
}

TEST(Webp, ContentTypeAndExtension) {
  EXPECT_EQ(content_type(ImageFormat::webp), "image/webp");
  EXPECT_EQ(format_from_extension("thumb.webp"), ImageFormat::webp);
  EXPECT_EQ(format_from_extension("THUMB.WEBP"), ImageFormat::webp);
}

}  // namespace
}  // namespace lightcast::api
