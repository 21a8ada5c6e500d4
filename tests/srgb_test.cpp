// The sRGB transfer function (api/srgb.h) against values worked out from the formula of
// EXT_framebuffer_sRGB / GL 3.0 section 4.1.8, and the encoders and the per-vertex answer with
// color_space srgb against it: images decoded again, answers parsed again.
#include "api/srgb.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "api/base64.h"
#include "api/image_encoder.h"
#include "api/limits.h"
#include "api/requests.h"
#include "tests/decode_image.h"

namespace lightcast::api {
namespace {

TEST(Srgb, TransferFunctionAtHandComputedPoints) {
  // cs = 12.92 cl below 0.0031308: exact products.
  EXPECT_FLOAT_EQ(linear_to_srgb(0.0f), 0.0f);
  EXPECT_NEAR(linear_to_srgb(0.001f), 0.01292f, 1e-7f);
  EXPECT_NEAR(linear_to_srgb(0.003f), 0.03876f, 1e-7f);
  // cs = 1.055 cl^(1/2.4) - 0.055 above: 0.5^(1/2.4) = 0.7491535..., so 0.7353570; the 18 %
  // grey card 0.18^(1/2.4) = 0.4894371..., so 0.4613561; 1 gives 1.055 - 0.055.
  EXPECT_NEAR(linear_to_srgb(0.5f), 0.7353570f, 1e-6f);
  EXPECT_NEAR(linear_to_srgb(0.18f), 0.4613561f, 1e-6f);
  EXPECT_NEAR(linear_to_srgb(0.75f), 0.8808250f, 1e-6f);
  EXPECT_FLOAT_EQ(linear_to_srgb(1.0f), 1.0f);
  // The two branches meet at the threshold (12.92 * 0.0031308 = 0.04044994).
  EXPECT_NEAR(linear_to_srgb(0.0031308f), 0.0404499f, 1e-6f);
  EXPECT_NEAR(linear_to_srgb(std::nextafter(0.0031308f, 0.0f)), 0.0404499f, 1e-6f);
  // Clamped to [0,1] first; NaN is 0 (as the quantiser makes it).
  EXPECT_FLOAT_EQ(linear_to_srgb(-0.25f), 0.0f);
  EXPECT_FLOAT_EQ(linear_to_srgb(7.0f), 1.0f);
  EXPECT_FLOAT_EQ(linear_to_srgb(std::nanf("")), 0.0f);
}

TEST(Srgb, EightBitCodesOfKnownValues) {
  // The 8-bit codes everyone quotes: linear 0.5 is sRGB 188 (#bcbcbc), 0.18 is 118, 0.214 is
  // 127 (127.49), 0.01 is 25 (25.46).
  const auto code = [](float v) { return std::lround(linear_to_srgb(v) * 255.0f); };
  EXPECT_EQ(code(0.5f), 188);
  EXPECT_EQ(code(0.18f), 118);
  EXPECT_EQ(code(0.214f), 127);
  EXPECT_EQ(code(0.01f), 25);
  EXPECT_EQ(code(1.0f), 255);
}

TEST(Srgb, RgbaEncodesColourNotAlpha) {
  const float in[8] = {0.5f, 0.18f, 0.0f, 0.5f, 1.0f, 0.001f, 2.0f, 0.25f};
  float out[8];
  linear_to_srgb_rgba(in, 2, out);
  EXPECT_NEAR(out[0], 0.7353570f, 1e-6f);
  EXPECT_NEAR(out[1], 0.4613561f, 1e-6f);
  EXPECT_FLOAT_EQ(out[2], 0.0f);
  EXPECT_FLOAT_EQ(out[3], 0.5f);  // alpha untouched
  EXPECT_FLOAT_EQ(out[4], 1.0f);
  EXPECT_NEAR(out[5], 0.01292f, 1e-7f);
  EXPECT_FLOAT_EQ(out[6], 1.0f);
  EXPECT_FLOAT_EQ(out[7], 0.25f);
}

// A gradient of every channel, alpha too, with values outside [0,1] at the ends.
Image gradient(int width, int height) {
  Image image{width, height, Buffer<float>(4 * size_t(width) * height, 0.0f)};
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      float* p = image.pixel(x, y);
      const float t = (float(x) + float(y) * width) / float(width * height);
      p[0] = t * 1.1f - 0.05f;
      p[1] = t * t;
      p[2] = 1.0f - t;
      p[3] = 0.25f + 0.5f * t;
    }
  return image;
}

// The samples as the file stores them (8-bit ones in the low byte).
std::vector<uint16_t> decode_ints(const std::string& bytes, const std::string& name, bool wide) {
  return test_images::decode_image(bytes, name,
                                   wide ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8)
      .ints;
}

// The expected integer, by the rules as documented, written here independently: the formula in
// double rounded to float once (api/srgb.h), then quantised as every format quantises
// (api/pixel_quantise.h: the product c * max rounded to float, then halves up).
uint32_t expected_srgb(float v, int channel, double max) {
  double c = v > 0 ? std::min(double(v), 1.0) : 0.0;
  if (channel < 3) c = c < 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
  const float product = float(c) * float(max);
  return uint32_t(std::floor(double(product) + 0.5));
}

OutputSettings srgb_output(ImageFormat format, int bits) {
  OutputSettings o;
  o.format = format;
  o.bit_depth = bits;
  o.color_space = ColorSpace::srgb;
  return o;
}

TEST(SrgbEncoding, PngAndTiffHoldTheEncodedValues) {
  const Image image = gradient(97, 61);
  for (ImageFormat f : {ImageFormat::png, ImageFormat::tiff}) {
    for (int bits : {8, 16}) {
      const std::string bytes = encode_image(image, srgb_output(f, bits));
      const std::string name = f == ImageFormat::png ? "x.png" : "x.tif";
      const auto d = decode_ints(bytes, name, bits == 16);
      ASSERT_EQ(d.size(), image.rgba.size());
      const double max = bits == 8 ? 255 : 65535;
      size_t bad = 0;
      for (size_t i = 0; i < d.size(); ++i)
        if (d[i] != expected_srgb(image.rgba[i], int(i % 4), max) && ++bad < 5)
          ADD_FAILURE() << name << " " << bits << " sample " << i << ": " << d[i] << " vs "
                        << expected_srgb(image.rgba[i], int(i % 4), max);
      EXPECT_EQ(bad, 0u) << name << " " << bits;
    }
  }
}

TEST(SrgbEncoding, PngSaysSoWithAnSrgbChunkAndLinearHasNone) {
  const Image image = gradient(8, 8);
  const std::string srgb = encode_image(image, srgb_output(ImageFormat::png, 8));
  OutputSettings linear;
  const std::string plain = encode_image(image, linear);
  // After the signature (8) and IHDR (8 + 13 + 4): length 1, "sRGB", intent 0.
  EXPECT_EQ(srgb.substr(33, 9), std::string("\0\0\0\1sRGB\0", 9));
  EXPECT_EQ(plain.find("sRGB"), std::string::npos);
  EXPECT_EQ(plain.find("gAMA"), std::string::npos);
}

TEST(SrgbEncoding, LinearIsTheDefaultAndChangesNothing) {
  const Image image = gradient(33, 17);
  OutputSettings def;
  OutputSettings linear;
  linear.color_space = ColorSpace::linear;
  EXPECT_EQ(encode_image(image, def), encode_image(image, linear));
  // And differs from sRGB, which brightens every mid-tone.
  EXPECT_NE(encode_image(image, def), encode_image(image, srgb_output(ImageFormat::png, 8)));
}

TEST(SrgbEncoding, ExrIsRefused) {
  for (int bits : {16, 32}) {
    const OutputSettings o = srgb_output(ImageFormat::exr, bits);
    ASSERT_TRUE(check_output(o).has_value());
    EXPECT_NE(check_output(o)->find("exr"), std::string::npos);
    const auto problem = output_problem(o, ImageSettings{});
    ASSERT_TRUE(problem.has_value());
    EXPECT_EQ(problem->pointer, "/output/color_space");
    EXPECT_THROW(encode_image(gradient(4, 4), o), std::runtime_error);
  }
}

// The per-vertex answer of one lit triangle, in an encoding and colour space.
nlohmann::json vertex_answer(const std::string& encoding, const std::string& space) {
  const std::string body = R"({"lights":[{"type":"directional","direction":[0.3,-0.5,-1],
    "diffuse":[0.9,0.6,0.3]}],"lighting":{"ambient":[0.05,0.02,0.01,1]},
    "vertex_output":{"encoding":")" +
                           encoding + R"(","color_space":")" + space + R"("},
    "objects":[{"mesh":{"positions":[0,0,0, 1,0,0, 0,1,0, 1,1,0.5],"indices":[0,1,2, 1,3,2],
    "normals":[0,0,1, 0.3,0,1, 0,0.4,1, -0.5,-0.2,1]},
    "material":{"diffuse":[0.8,0.7,0.6,0.5],"specular":[0.5,0.5,0.5,1],"shininess":12}}]})";
  const Answer a = vertex_colors_request(body, Limits());
  EXPECT_EQ(a.status, 200) << a.body;
  return nlohmann::json::parse(a.body);
}

std::vector<float> floats_of(const nlohmann::json& colors) {
  if (colors.is_array()) return colors.get<std::vector<float>>();
  std::vector<uint8_t> bytes;
  EXPECT_FALSE(base64_decode(colors.get<std::string>(), bytes).has_value());
  std::vector<float> v(bytes.size() / 4);
  std::memcpy(v.data(), bytes.data(), bytes.size());
  return v;
}

TEST(SrgbEncoding, VertexColoursInEveryEncoding) {
  const std::vector<float> linear =
      floats_of(vertex_answer("json", "linear")["objects"][0]["colors"]);
  ASSERT_EQ(linear.size(), 16u);
  bool some_mid_tone = false;
  for (const char* encoding : {"json", "base64-f32"}) {
    const std::vector<float> srgb =
        floats_of(vertex_answer(encoding, "srgb")["objects"][0]["colors"]);
    ASSERT_EQ(srgb.size(), linear.size()) << encoding;
    for (size_t i = 0; i < linear.size(); ++i) {
      const double want = i % 4 == 3 ? linear[i] : expected_srgb(linear[i], 0, 1e6) / 1e6;
      EXPECT_NEAR(srgb[i], want, 2e-6) << encoding << " " << i;
      some_mid_tone |= i % 4 != 3 && linear[i] > 0.05f && linear[i] < 0.95f;
    }
  }
  EXPECT_TRUE(some_mid_tone);  // the scene tests the curve, not only its ends
  std::vector<uint8_t> bytes;
  ASSERT_FALSE(base64_decode(
      vertex_answer("base64-unorm8", "srgb")["objects"][0]["colors"].get<std::string>(), bytes));
  ASSERT_EQ(bytes.size(), linear.size());
  for (size_t i = 0; i < linear.size(); ++i)
    EXPECT_EQ(uint8_t(bytes[i]), expected_srgb(linear[i], int(i % 4), 255)) << i;
}

TEST(SrgbEncoding, RenderAnswerIsEncoded) {
  // The same frame rendered linear and srgb: every colour sample of the second is the encoding
  // of the first's (to within the one code a float rounding of the first may move).
  const std::string scene = R"({"image":{"width":24,"height":16},"lights":[{}],
    "objects":[{"primitive":{"type":"sphere","radius":0.8},"material":{"diffuse":[0.9,0.5,0.2,1]}}],
    "output":{"format":"png","bit_depth":16,"color_space":")";
  const Answer lin = render_request(scene + R"(linear"}})", Limits());
  const Answer s = render_request(scene + R"(srgb"}})", Limits());
  ASSERT_EQ(lin.status, 200) << lin.body;
  ASSERT_EQ(s.status, 200) << s.body;
  const auto a = decode_ints(lin.body, "a.png", true), b = decode_ints(s.body, "b.png", true);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    const double want = i % 4 == 3 ? a[i] : expected_srgb(a[i] / 65535.0f, 0, 65535);
    // The 16-bit linear value is within 1/131070 of the float; the curve's slope is at most
    // 12.92, so the sRGB code is within 12.92 / 2 + 1 of the encoded 16-bit value.
    EXPECT_NEAR(double(b[i]), want, 8.0) << i;
  }
}

}  // namespace
}  // namespace lightcast::api
