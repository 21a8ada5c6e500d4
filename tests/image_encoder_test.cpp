// Image encoding: every format and bit depth decoded again by OpenImageIO and compared with the
// float image quantised here by hand; the PNG writer's stream checked chunk by chunk with zlib.
#include "api/image_encoder.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <vector>

#include "api/png_writer.h"
#include "tests/decode_image.h"

namespace lightcast::api {
namespace {

using test_images::Decoded;

// The rule, written independently of the encoder: round(clamp(v, 0, 1) * (2^bits - 1)).
uint32_t expected(float v, int bits) {
  const float max = bits == 8 ? 255.0f : 65535.0f;
  if (!(v > 0.0f)) return 0;  // also NaN
  return static_cast<uint32_t>(std::round(std::min(v, 1.0f) * max));
}

// Deterministic values of every kind: smooth gradients, hash noise in and out of [0,1], and the
// special pixels at the start of row 0.
Image test_image(int width, int height) {
  Image image{width, height, Buffer<float>(4 * static_cast<size_t>(width) * height, 0.0f)};
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      float* p = image.pixel(x, y);
      uint32_t h = static_cast<uint32_t>(x) * 73856093u ^ static_cast<uint32_t>(y) * 19349663u;
      for (int c = 0; c < 4; ++c) {
        h = h * 1664525u + 1013904223u;
        const float noise = static_cast<float>(h >> 8) / 16777216.0f * 1.2f - 0.1f;
        const float smooth = 0.5f + 0.45f * std::sin(0.02f * x + 0.7f * c) * std::cos(0.03f * y);
        p[c] = (x / 16 + y / 16) % 2 ? noise : smooth;
      }
    }
  }
  const float specials[][4] = {
      {1.0f, 0.0f, 0.0f, 0.5f},                      // straight alpha: must stay 255,0,0,128
      {-0.5f, 2.0f, std::nanf(""), 1.0f},            // clamped, NaN -> 0
      {0.5f / 255, 1.5f / 255, 127.5f / 255, 0.0f},  // ties (as float products round them)
      {0.4999f / 255, 254.5f / 255, 1.0f / 65535, 0.75f}};
  for (int i = 0; i < 4 && i < width * height; ++i)
    std::copy(specials[i], specials[i] + 4, &image.rgba[4 * i]);
  return image;
}

// Today as OIIO writes dates: "YYYY:MM:DD".
std::string today() {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char buf[16];
  std::strftime(buf, sizeof buf, "%Y:%m:%d", &local);
  return buf;
}

OutputSettings output(ImageFormat format, int bits) {
  OutputSettings o;
  o.format = format;
  o.bit_depth = bits;
  return o;
}

// Every sample of an integer format equals the hand-quantised float.
void expect_quantised(const Image& image, const std::string& bytes, const char* name, int bits) {
  const Decoded d = test_images::decode_image(
      bytes, name, bits == 8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16);
  ASSERT_EQ(d.spec.width, image.width);
  ASSERT_EQ(d.spec.height, image.height);
  ASSERT_EQ(d.spec.nchannels, 4);
  EXPECT_EQ(d.spec.format, bits == 8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16);
  size_t mismatches = 0;
  for (size_t i = 0; i < image.rgba.size(); ++i) {
    if (d.ints[i] != expected(image.rgba[i], bits) && ++mismatches <= 5)
      ADD_FAILURE() << name << " " << bits << " bit: sample " << i << " (pixel " << i / 4
                    << ", channel " << i % 4 << ") of value " << image.rgba[i] << " read back as "
                    << d.ints[i] << ", expected " << expected(image.rgba[i], bits);
  }
  EXPECT_EQ(mismatches, 0u);
}

TEST(CheckOutput, AcceptsWhatCanBeWritten) {
  for (int bits : {8, 16}) {
    EXPECT_EQ(check_output(output(ImageFormat::png, bits)), std::nullopt) << bits;
    EXPECT_EQ(check_output(output(ImageFormat::tiff, bits)), std::nullopt) << bits;
  }
  EXPECT_EQ(check_output(output(ImageFormat::jpeg, 8)), std::nullopt);
  EXPECT_EQ(check_output(output(ImageFormat::exr, 16)), std::nullopt);
  EXPECT_EQ(check_output(output(ImageFormat::exr, 32)), std::nullopt);
}

TEST(CheckOutput, RejectsOtherBitDepthsNamingFormatAndDepth) {
  const struct {
    ImageFormat format;
    int bits;
    const char* name;
  } bad[] = {{ImageFormat::jpeg, 16, "jpeg"}, {ImageFormat::jpeg, 32, "jpeg"},
             {ImageFormat::png, 32, "png"},   {ImageFormat::png, 12, "png"},
             {ImageFormat::png, 1, "png"},    {ImageFormat::tiff, 32, "tiff"},
             {ImageFormat::tiff, 0, "tiff"},  {ImageFormat::exr, 8, "exr"},
             {ImageFormat::exr, 64, "exr"},   {ImageFormat::png, -8, "png"}};
  for (const auto& b : bad) {
    const auto problem = check_output(output(b.format, b.bits));
    ASSERT_TRUE(problem.has_value()) << b.name << " " << b.bits;
    EXPECT_NE(problem->find(b.name), std::string::npos) << *problem;
    EXPECT_NE(problem->find("got " + std::to_string(b.bits)), std::string::npos) << *problem;
    EXPECT_THROW(encode_image(test_image(4, 4), output(b.format, b.bits)), std::runtime_error);
  }
}

TEST(ContentType, OnePerFormat) {
  EXPECT_EQ(content_type(ImageFormat::png), "image/png");
  EXPECT_EQ(content_type(ImageFormat::jpeg), "image/jpeg");
  EXPECT_EQ(content_type(ImageFormat::tiff), "image/tiff");
  EXPECT_EQ(content_type(ImageFormat::exr), "image/x-exr");
}

TEST(FormatFromExtension, KnownExtensionsAnyCase) {
  EXPECT_EQ(format_from_extension("out.png"), ImageFormat::png);
  EXPECT_EQ(format_from_extension("OUT.PNG"), ImageFormat::png);
  EXPECT_EQ(format_from_extension("a/b.c/frame.jpg"), ImageFormat::jpeg);
  EXPECT_EQ(format_from_extension("frame.JPEG"), ImageFormat::jpeg);
  EXPECT_EQ(format_from_extension("frame.tif"), ImageFormat::tiff);
  EXPECT_EQ(format_from_extension("frame.Tiff"), ImageFormat::tiff);
  EXPECT_EQ(format_from_extension("/tmp/x.y.exr"), ImageFormat::exr);
  EXPECT_EQ(format_from_extension("C:\\renders\\f.exr"), ImageFormat::exr);
}

TEST(FormatFromExtension, UnknownOrMissing) {
  for (const char* path :
       {"frame", "frame.", "frame.gif", "frame.png.bak", "dir.png/frame", "", "png", "frame.pngx"})
    EXPECT_EQ(format_from_extension(path), std::nullopt) << path;
}

TEST(EncodeImage, OiioWritersCanWriteToMemory) {
  // encode_image() relies on it (no temporary-file fallback): true of OIIO 2.4's writers.
  for (const char* plugin : {"jpeg", "tiff", "openexr", "png"}) {
    auto out = OIIO::ImageOutput::create(plugin);
    ASSERT_TRUE(out) << plugin;
    EXPECT_TRUE(out->supports("ioproxy")) << plugin;
  }
}

TEST(EncodeImage, Png8RoundTripsWithStraightAlpha) {
  const Image image = test_image(601, 397);
  const std::string png = encode_image(image, output(ImageFormat::png, 8));
  expect_quantised(image, png, "x.png", 8);
  // The pixel of the brief, spelled out: (1, 0, 0, 0.5) is not premultiplied.
  const Decoded d = test_images::decode_image(png, "x.png", OIIO::TypeDesc::UINT8);
  EXPECT_EQ(std::vector<uint16_t>(d.ints.begin(), d.ints.begin() + 4),
            (std::vector<uint16_t>{255, 0, 0, 128}));
  // Clamping and NaN.
  EXPECT_EQ(std::vector<uint16_t>(d.ints.begin() + 4, d.ints.begin() + 8),
            (std::vector<uint16_t>{0, 255, 0, 255}));
}

// Every half-way point n + 0.5 of both scales, and the floats either side of it, where rounding
// is easiest to get wrong (PNG quantises with SIMD, TIFF with the scalar rule).
TEST(EncodeImage, QuantisesHalfWayPointsLikeStdRound) {
  std::vector<float> values;
  for (float scale : {255.0f, 65535.0f})
    for (int k = 0; k <= 2 * static_cast<int>(scale); ++k) {
      const float v = k / 2.0f / scale;
      values.insert(values.end(), {std::nextafter(v, -1.0f), v, std::nextafter(v, 2.0f)});
    }
  const int width = 512;
  const int height = static_cast<int>((values.size() / 4 + width - 1) / width);
  values.resize(4 * static_cast<size_t>(width) * height, 0.25f);
  const Image image{width, height, Buffer<float>(values.begin(), values.end())};
  for (int bits : {8, 16}) {
    expect_quantised(image, encode_image(image, output(ImageFormat::png, bits)), "x.png", bits);
    expect_quantised(image, encode_image(image, output(ImageFormat::tiff, bits)), "x.tif", bits);
  }
}

TEST(EncodeImage, Png16RoundTrips) {
  const Image image = test_image(601, 397);
  expect_quantised(image, encode_image(image, output(ImageFormat::png, 16)), "x.png", 16);
}

TEST(EncodeImage, Tiff8And16RoundTripAndDeclareUnassociatedAlpha) {
  const Image image = test_image(301, 203);
  for (int bits : {8, 16}) {
    const std::string tiff = encode_image(image, output(ImageFormat::tiff, bits));
    expect_quantised(image, tiff, "x.tif", bits);
    // Read without asking: the file's ExtraSamples say the alpha is straight, so OIIO reports it
    // and premultiplies (1, 0, 0, 0.5) to half red.
    OIIO::Filesystem::IOMemReader reader(tiff.data(), tiff.size());
    auto in = OIIO::ImageInput::open("x.tif", nullptr, &reader);
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().get_int_attribute("tiff:UnassociatedAlpha"), 1) << bits;
    std::vector<float> row(4 * static_cast<size_t>(image.width));
    ASSERT_TRUE(in->read_scanline(0, 0, OIIO::TypeDesc::FLOAT, row.data()));
    EXPECT_NEAR(row[0], 0.5f, 0.01f) << bits;
    EXPECT_NEAR(row[3], 0.5f, 0.01f) << bits;
  }
}

TEST(EncodeImage, JpegIsRgbQuality95WithoutSubsampling) {
  // JPEG is lossy: a smooth image, every sample within a few levels of the quantised value.
  Image image{256, 128, Buffer<float>(4 * 256 * 128, 0.0f)};
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      float* p = image.pixel(x, y);
      p[0] = x / 255.0f;
      p[1] = 0.2f + 0.6f * y / 127.0f;
      p[2] = 0.5f + 0.4f * std::sin(0.05f * x) * std::cos(0.05f * y);
      p[3] = 0.3f;  // dropped
    }
  const std::string jpeg = encode_image(image, output(ImageFormat::jpeg, 8));
  const Decoded d = test_images::decode_image(jpeg, "x.jpg", OIIO::TypeDesc::UINT8);
  ASSERT_EQ(d.spec.nchannels, 3);
  EXPECT_EQ(d.spec.get_string_attribute("jpeg:subsampling"), "4:4:4");
  int worst = 0;
  double sum = 0;
  for (size_t p = 0; p < image.rgba.size() / 4; ++p)
    for (int c = 0; c < 3; ++c) {
      const int e = std::abs(int(d.ints[3 * p + c]) - int(expected(image.rgba[4 * p + c], 8)));
      worst = std::max(worst, e);
      sum += e;
    }
  EXPECT_LE(worst, 4);
  EXPECT_LT(sum / (image.rgba.size() / 4 * 3), 1.0);
}

TEST(EncodeImage, ExrFloatIsExactAndHalfIsRoundedToHalf) {
  Image image = test_image(131, 67);
  image.rgba[4 * 1 + 2] = 0.25f;  // no NaN here: compare with ==
  for (int bits : {32, 16}) {
    const std::string exr = encode_image(image, output(ImageFormat::exr, bits));
    const Decoded d = test_images::decode_image(exr, "x.exr", OIIO::TypeDesc::FLOAT);
    ASSERT_EQ(d.spec.nchannels, 4);
    EXPECT_EQ(d.spec.format, bits == 32 ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::HALF);
    size_t mismatches = 0;
    for (size_t i = 0; i < image.rgba.size(); ++i) {
      // GCC's _Float16 is IEEE binary16, as OpenEXR's half: round to nearest even.
      const float want =
          bits == 32 ? image.rgba[i] : static_cast<float>(static_cast<_Float16>(image.rgba[i]));
      if (d.floats[i] != want && ++mismatches <= 5)
        ADD_FAILURE() << bits << ": sample " << i << " " << d.floats[i] << " != " << want;
    }
    EXPECT_EQ(mismatches, 0u) << bits;
    // Values outside [0,1] survive (EXR is not clamped), and alpha is not multiplied in.
    EXPECT_EQ(d.floats[4], -0.5f);
    EXPECT_EQ(d.floats[5], 2.0f);
    EXPECT_EQ(d.floats[0], 1.0f);
    EXPECT_EQ(d.floats[3], 0.5f);
  }
}

TEST(EncodeImage, SameBytesEveryTime) {
  const Image image = test_image(257, 300);
  for (const OutputSettings& o :
       {output(ImageFormat::png, 8), output(ImageFormat::png, 16), output(ImageFormat::jpeg, 8),
        output(ImageFormat::tiff, 8), output(ImageFormat::tiff, 16), output(ImageFormat::exr, 16),
        output(ImageFormat::exr, 32)}) {
    const std::string first = encode_image(image, o);
    EXPECT_FALSE(first.empty());
    EXPECT_EQ(encode_image(image, o), first) << content_type(o.format) << " " << o.bit_depth;
    // Nor from day to day: OIIO stamps TIFF and EXR with the date unless told otherwise.
    EXPECT_EQ(first.find(today()), std::string::npos) << content_type(o.format);
  }
}

TEST(EncodeImage, PngBytesDoNotDependOnThreadCount) {
  const Image image = test_image(700, 900);  // many bands
  std::string many, one;
  {
    // More threads than this machine may have cores (TBB allows oversubscription when asked).
    tbb::global_control four(tbb::global_control::max_allowed_parallelism, 4);
    tbb::task_arena arena(4);
    arena.execute([&] { many = encode_image(image, output(ImageFormat::png, 8)); });
  }
  {
    tbb::global_control only(tbb::global_control::max_allowed_parallelism, 1);
    // The per-thread zlib state has just done other work (another size, depth and stream end).
    encode_image(test_image(33, 1000), output(ImageFormat::png, 16));
    one = encode_image(image, output(ImageFormat::png, 8));
  }
  EXPECT_EQ(one, many);
  EXPECT_EQ(encode_image(image, output(ImageFormat::png, 8)), one);
}

TEST(EncodeImage, OiioBytesDoNotDependOnHowRowsAreHandedOver) {
  // encode_image hands the OIIO writers a few MB of rows at a time (to check for cancellation in
  // between): the same file as one write_image call, and as one row at a time. 1100 x 1000 RGBA
  // floats are 17.6 KB a row: 238 rows a piece, 5 pieces.
  const Image image = test_image(1100, 1000);
  for (const OutputSettings& o :
       {output(ImageFormat::jpeg, 8), output(ImageFormat::tiff, 8), output(ImageFormat::tiff, 16),
        output(ImageFormat::exr, 16), output(ImageFormat::exr, 32)}) {
    const std::string whole = detail::encode_image_in_pieces(image, o, -1);
    EXPECT_EQ(encode_image(image, o), whole) << content_type(o.format) << " " << o.bit_depth;
    EXPECT_EQ(detail::encode_image_in_pieces(image, o, 1), whole)
        << content_type(o.format) << " " << o.bit_depth;
    EXPECT_EQ(detail::encode_image_in_pieces(image, o, 7), whole)
        << content_type(o.format) << " " << o.bit_depth;
  }
}

TEST(EncodeImage, SizeBoundHoldsForNoise) {
  // encoded_size_bound is what memory admission counts and what the writers reserve: an upper
  // bound even for pixels that do not compress (every pixel its own hash noise).
  Image noise{301, 203, Buffer<float>(4 * 301 * 203, 0.0f)};
  uint32_t h = 12345;
  for (float& v : noise.rgba) {
    h = h * 1664525u + 1013904223u;
    v = static_cast<float>(h >> 8) / 16777216.0f;
  }
  for (const Image* image : {&noise}) {
    for (const OutputSettings& o :
         {output(ImageFormat::png, 8), output(ImageFormat::png, 16), output(ImageFormat::jpeg, 8),
          output(ImageFormat::tiff, 8), output(ImageFormat::tiff, 16), output(ImageFormat::exr, 16),
          output(ImageFormat::exr, 32)}) {
      const size_t bound = encoded_size_bound(image->width, image->height, o.format, o.bit_depth);
      const size_t size = encode_image(*image, o).size();
      EXPECT_LE(size, bound) << content_type(o.format) << " " << o.bit_depth;
      // And not wildly above: what the file takes when nothing compresses, plus framing.
      EXPECT_GT(size * 2 + 70000, bound) << content_type(o.format) << " " << o.bit_depth;
    }
  }
}

TEST(EncodeImage, RejectsEmptyOrMalformedImages) {
  for (ImageFormat f : {ImageFormat::png, ImageFormat::jpeg, ImageFormat::tiff}) {
    EXPECT_THROW(encode_image(Image{}, output(f, 8)), std::runtime_error);
    EXPECT_THROW(encode_image(Image{0, 5, {}}, output(f, 8)), std::runtime_error);
    EXPECT_THROW(encode_image(Image{2, 2, Buffer<float>(15, 0.0f)}, output(f, 8)),
                 std::runtime_error);
  }
  EXPECT_THROW(encode_image(Image{}, output(ImageFormat::exr, 32)), std::runtime_error);
}

// --- The PNG stream itself, checked without libpng: chunks, CRCs, one zlib stream. ---

uint32_t be32(const std::string& s, size_t at) {
  return uint32_t(uint8_t(s[at])) << 24 | uint32_t(uint8_t(s[at + 1])) << 16 |
         uint32_t(uint8_t(s[at + 2])) << 8 | uint8_t(s[at + 3]);
}

struct Chunk {
  std::string type, data;
};

// Splits a PNG into chunks, checking the signature and every CRC.
std::vector<Chunk> chunks(const std::string& png) {
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  std::vector<Chunk> out;
  for (size_t at = 8; at < png.size();) {
    EXPECT_LE(at + 12, png.size());
    const uint32_t length = be32(png, at);
    EXPECT_LE(at + 12 + length, png.size());
    Chunk c{png.substr(at + 4, 4), png.substr(at + 8, length)};
    const uLong crc = crc32(0, reinterpret_cast<const Bytef*>(png.data() + at + 4), length + 4);
    EXPECT_EQ(be32(png, at + 8 + length), crc) << "CRC of chunk " << out.size() << " " << c.type;
    out.push_back(c);
    at += 12 + length;
  }
  return out;
}

TEST(PngWriter, IsOneValidZlibStreamAcrossBandChunks) {
  for (int bits : {8, 16}) {
    const Image image = test_image(640, 500);  // 8 bit: 2561-byte rows, 102 rows a band
    const std::string png = encode_image(image, output(ImageFormat::png, bits));
    const std::vector<Chunk> cs = chunks(png);
    ASSERT_GE(cs.size(), 4u);
    ASSERT_EQ(cs.front().type, "IHDR");
    ASSERT_EQ(cs.front().data.size(), 13u);
    EXPECT_EQ(be32(cs.front().data, 0), 640u);
    EXPECT_EQ(be32(cs.front().data, 4), 500u);
    EXPECT_EQ(uint8_t(cs.front().data[8]), bits);
    EXPECT_EQ(uint8_t(cs.front().data[9]), 6);  // RGBA
    EXPECT_EQ(cs.back().type, "IEND");
    std::string stream;
    for (size_t i = 1; i + 1 < cs.size(); ++i) {
      EXPECT_EQ(cs[i].type, "IDAT");
      stream += cs[i].data;
    }
    EXPECT_GT(cs.size(), 4u) << "expected several bands";
    // uncompress() checks the zlib header and the Adler-32 of everything.
    const size_t row = 1 + 4 * 640 * bits / 8;
    std::vector<Bytef> raw(500 * row + 1);
    uLongf raw_size = raw.size();
    ASSERT_EQ(uncompress(raw.data(), &raw_size, reinterpret_cast<const Bytef*>(stream.data()),
                         stream.size()),
              Z_OK);
    EXPECT_EQ(raw_size, 500 * row);
    for (size_t y = 0; y < 500; ++y) EXPECT_LE(raw[y * row], 4) << "filter type of row " << y;
  }
}

TEST(PngWriter, EveryFilterDecodesToTheSamePixels) {
  const Image image = test_image(123, 77);
  for (PngFilter f : {PngFilter::none, PngFilter::sub, PngFilter::up, PngFilter::paeth})
    for (bool rle : {false, true}) {
      SCOPED_TRACE(static_cast<int>(f) * 2 + rle);
      expect_quantised(image, write_png(image, 8, {1, f, rle}), "x.png", 8);
      expect_quantised(image, write_png(image, 16, {6, f, rle}), "x.png", 16);
    }
}

TEST(PngWriter, WideRowsAndTinyImages) {
  // A row longer than a band (one row per band), and a single pixel.
  const Image wide = test_image(70000, 3);
  expect_quantised(wide, write_png(wide, 8), "x.png", 8);
  const Image dot = test_image(1, 1);
  expect_quantised(dot, write_png(dot, 16), "x.png", 16);
}

TEST(PngWriter, PassesPngcheckWhenInstalled) {
  // tools/install-deps.sh installs pngcheck: its absence is a broken set-up, not a reason to skip.
  ASSERT_TRUE(std::filesystem::exists("/usr/bin/pngcheck")) << "pngcheck not installed";
  const std::filesystem::path path = std::filesystem::path(testing::TempDir()) /
                                     ("lightcast_pngcheck_" + std::to_string(::getpid()) + ".png");
  std::ofstream(path, std::ios::binary)
      << encode_image(test_image(640, 500), output(ImageFormat::png, 8));
  const int rc = std::system(("/usr/bin/pngcheck -q " + path.string() + " > /dev/null").c_str());
  std::filesystem::remove(path);
  EXPECT_EQ(rc, 0);
}

}  // namespace
}  // namespace lightcast::api
