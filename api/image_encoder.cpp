#include "api/image_encoder.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "api/oiio_memory_writer.h"
#include "api/pixel_quantise.h"
#include "api/png_writer.h"
#include "api/srgb.h"
#include "api/webp_writer.h"
#include "core/cancellation.h"

namespace lightcast::api {
namespace {

void check_image(const Image& image) {
  if (image.width <= 0 || image.height <= 0)
    throw std::runtime_error("cannot encode an empty image");
  if (image.rgba.size() != 4 * static_cast<size_t>(image.width) * image.height)
    throw std::runtime_error("image pixel buffer does not match its size");
}

// The image's first `channels` channels quantised to T (uint8_t or uint16_t), rows in parallel;
// with ColorSpace::srgb, R, G and B through the sRGB transfer function first (api/srgb.h).
template <class T>
std::vector<T> quantised(const Image& image, int channels, ColorSpace space) {
  const bool srgb = space == ColorSpace::srgb;
  const size_t width = static_cast<size_t>(image.width);
  std::vector<T> out(width * image.height * channels);
  tbb::parallel_for(tbb::blocked_range<int>(0, image.height),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int y = r.begin(); y < r.end(); ++y) {
                        const float* src = image.pixel(0, y);
                        T* dst = &out[static_cast<size_t>(y) * width * channels];
                        for (size_t x = 0; x < width; ++x, src += 4, dst += channels)
                          for (int c = 0; c < channels; ++c) {
                            const float v = srgb && c < 3 ? linear_to_srgb(src[c]) : src[c];
                            dst[c] = sizeof(T) == 1 ? quantise8(v) : quantise16(v);
                          }
                      }
                    });
  throw_if_cancelled();
  return out;
}

// An IOProxy that writes into a std::string: the answer's own, reserved at the file's upper
// bound, so that the file is never copied (OIIO's IOVecOutput writes a vector, which had to be
// copied into the answer: twice the file at the end, and more while the vector grew).
class StringOutput final : public OIIO::Filesystem::IOProxy {
 public:
  explicit StringOutput(std::string& out) : IOProxy("", Write), out_(out) {}
  const char* proxytype() const override { return "stringoutput"; }
  size_t write(const void* buf, size_t size) override {
    const size_t n = pwrite(buf, size, m_pos);
    m_pos += int64_t(n);
    return n;
  }
  size_t pwrite(const void* buf, size_t size, int64_t offset) override {
    if (offset < 0) return 0;
    std::lock_guard lock(mutex_);
    // As IOVecOutput: a write past the end extends the file (a gap is zero-filled).
    const size_t end = size_t(offset) + size;
    if (end > out_.size()) out_.resize(end);
    std::memcpy(out_.data() + offset, buf, size);
    return size;
  }
  size_t size() const override { return out_.size(); }

 private:
  std::string& out_;
  std::mutex mutex_;
};

}  // namespace

const char* format_name(ImageFormat format) {
  switch (format) {
    case ImageFormat::png:
      return "png";
    case ImageFormat::jpeg:
      return "jpeg";
    case ImageFormat::tiff:
      return "tiff";
    case ImageFormat::exr:
      return "exr";
    case ImageFormat::webp:
      return "webp";
  }
  return "unknown";
}

namespace detail {

// One image written by the OIIO plugin `plugin` into memory, into a string reserved at
// `file_bound` bytes (an upper bound of the file, which memory admission counted).
// `rows_per_write`: rows handed over per write_scanlines call (0: a few MB worth; -1: the whole
// image in one write_image call, for tests).
std::string write_with_oiio(const char* plugin, const OIIO::ImageSpec& spec, OIIO::TypeDesc type,
                            const void* pixels, size_t file_bound, int rows_per_write) {
  auto out = OIIO::ImageOutput::create(plugin);
  if (!out)
    throw std::runtime_error(std::string("no OpenImageIO writer for ") + plugin + ": " +
                             OIIO::geterror());
  // The writers used here all support it in OIIO 2.4 (a test checks); so no temporary files.
  if (!out->supports("ioproxy"))
    throw std::runtime_error(std::string("the OpenImageIO ") + plugin +
                             " writer cannot write to memory");
  std::string bytes;
  bytes.reserve(file_bound);  // virtual until written: pages are touched as the file grows
  StringOutput proxy(bytes);
  const auto fail = [&] {
    throw std::runtime_error(std::string("OpenImageIO ") + plugin + " writer: " + out->geterror());
  };
  // On any exit by exception the writer goes first: its destructor closes the file, which
  // writes to the proxy, and the proxy (declared after it) would otherwise be gone by then.
  struct CloseFirst {
    std::unique_ptr<OIIO::ImageOutput>& out;
    ~CloseFirst() { out.reset(); }
  } close_first{out};
  // The plugin is already chosen; with a proxy set, the name is never opened as a file.
  if (!out->set_ioproxy(&proxy) || !out->open(std::string("memory.") + plugin, spec)) fail();
  // A few MB of rows at a time, checking for cancellation in between: one write_image of a
  // 16k x 16k frame is seconds of serial work. The writers buffer rows into their own strips
  // and blocks, so the bytes do not depend on how the rows are handed over (a test compares
  // them with write_image's).
  const size_t row_bytes = size_t(spec.width) * size_t(spec.nchannels) * type.size();
  const int rows = rows_per_write > 0
                       ? rows_per_write
                       : int(std::clamp<size_t>((size_t{4} << 20) / std::max<size_t>(row_bytes, 1),
                                                1, size_t(spec.height)));
  const auto* base = static_cast<const unsigned char*>(pixels);
  if (rows_per_write < 0) {
    if (!out->write_image(type, pixels)) fail();
  } else {
    for (int y = 0; y < spec.height; y += rows) {
      throw_if_cancelled();
      const int end = std::min(spec.height, y + rows);
      if (!out->write_scanlines(y, end, 0, type, base + size_t(y) * row_bytes)) fail();
    }
  }
  if (!out->close()) fail();
  return bytes;
}

}  // namespace detail

namespace {

using detail::write_with_oiio;

OIIO::ImageSpec rgba_spec(const Image& image, OIIO::TypeDesc type) {
  OIIO::ImageSpec spec(image.width, image.height, 4, type);
  // Our alpha is straight: without this OIIO would take the colour as premultiplied and divide.
  spec.attribute("oiio:UnassociatedAlpha", 1);
  return spec;
}

std::string encode_jpeg(const Image& image, const OutputSettings& output, int rows_per_write) {
  // JPEG has no alpha: dropped.
  const std::vector<uint8_t> rgb = quantised<uint8_t>(image, 3, output.color_space);
  OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
  spec.attribute("Compression", "jpeg:" + std::to_string(output.quality.value_or(95)));
  // Rendered edges are sharp in colour too (a red sphere on blue); 4:2:0 would smear them.
  spec.attribute("jpeg:subsampling", "4:4:4");
  return write_with_oiio("jpeg", spec, OIIO::TypeDesc::UINT8, rgb.data(),
                         encoded_size_bound(image.width, image.height, ImageFormat::jpeg, 8),
                         rows_per_write);
}

std::string encode_tiff(const Image& image, int bits, ColorSpace space, int rows_per_write) {
  const OIIO::TypeDesc type = bits == 8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16;
  OIIO::ImageSpec spec = rgba_spec(image, type);
  spec.attribute("compression", "zip");  // deflate, with OIIO's horizontal predictor
  // OIIO stamps TIFFs with the current time unless "DateTime" is present; present but not a
  // string, it is not written at all (TIFFOutput::put_parameter takes strings only), so the bytes
  // do not change from second to second.
  spec.attribute("DateTime", 0);
  if (bits == 8) {
    const std::vector<uint8_t> px = quantised<uint8_t>(image, 4, space);
    return write_with_oiio("tiff", spec, type, px.data(),
                           encoded_size_bound(image.width, image.height, ImageFormat::tiff, 8),
                           rows_per_write);
  }
  const std::vector<uint16_t> px = quantised<uint16_t>(image, 4, space);
  return write_with_oiio("tiff", spec, type, px.data(),
                         encoded_size_bound(image.width, image.height, ImageFormat::tiff, 16),
                         rows_per_write);
}

std::string encode_exr(const Image& image, int bits, int rows_per_write) {
  OIIO::ImageSpec spec =
      rgba_spec(image, bits == 16 ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
  spec.attribute("compression", "zip");
  // OIIO writes the current time as "capDate" unless "DateTime" is given; an empty one is
  // written as an empty capDate. (The integer of encode_tiff() would drop it, but OIIO's EXR
  // writer prints a debug line about the type on every image.)
  spec.attribute("DateTime", "");
  // Floats unclamped: EXR is the format for values outside [0,1] (which lighting never makes).
  return write_with_oiio("openexr", spec, OIIO::TypeDesc::FLOAT, image.rgba.data(),
                         encoded_size_bound(image.width, image.height, ImageFormat::exr, bits),
                         rows_per_write);
}

}  // namespace

std::optional<std::string> check_output(const OutputSettings& output) {
  const int bits = output.bit_depth;
  const std::string got = ", got " + std::to_string(bits);
  if (output.color_space == ColorSpace::srgb && output.format == ImageFormat::exr)
    return "color_space srgb is not available for exr, which holds linear values";
  if (output.quality && (*output.quality < 1 || *output.quality > 100))
    return "quality must be 1 to 100, got " + std::to_string(*output.quality);
  switch (output.format) {
    case ImageFormat::png:
    case ImageFormat::tiff:
      if (bits == 8 || bits == 16) return std::nullopt;
      return std::string("bit_depth must be 8 or 16 for ") + format_name(output.format) + got;
    case ImageFormat::jpeg:
    case ImageFormat::webp:
      if (bits == 8) return std::nullopt;
      return std::string("bit_depth must be 8 for ") + format_name(output.format) + got;
    case ImageFormat::exr:
      if (bits == 16 || bits == 32) return std::nullopt;
      return "bit_depth must be 16 (half) or 32 (float) for exr" + got;
  }
  return "unknown output format";
}

std::optional<OutputProblem> output_problem(const OutputSettings& output,
                                            const ImageSettings& image) {
  const int width = image.region ? image.region->x1 - image.region->x0 : image.width;
  const int height = image.region ? image.region->y1 - image.region->y0 : image.height;
  if (auto problem = check_output(output)) {
    const bool space = output.color_space == ColorSpace::srgb && output.format == ImageFormat::exr;
    return OutputProblem{space ? "/output/color_space" : "/output/bit_depth", *problem};
  }
  if (output.format == ImageFormat::webp && (width > kWebpMaxSide || height > kWebpMaxSide)) {
    const char* side = width > kWebpMaxSide ? "/image/width" : "/image/height";
    return OutputProblem{image.region ? "/image/region" : side,
                         "webp images are at most " + std::to_string(kWebpMaxSide) +
                             " pixels a side, and this one is " + std::to_string(width) + "x" +
                             std::to_string(height)};
  }
  return std::nullopt;
}

std::string encode_image(const Image& image, const OutputSettings& output) {
  return detail::encode_image_in_pieces(image, output, 0);
}

namespace detail {

std::string encode_image_in_pieces(const Image& image, const OutputSettings& output,
                                   int rows_per_write) {
  if (auto problem = check_output(output)) throw std::runtime_error(*problem);
  check_image(image);
  switch (output.format) {
    case ImageFormat::png: {
      PngOptions options;
      options.srgb = output.color_space == ColorSpace::srgb;
      return write_png(image, output.bit_depth, options);
    }
    case ImageFormat::jpeg:
      return encode_jpeg(image, output, rows_per_write);
    case ImageFormat::tiff:
      return encode_tiff(image, output.bit_depth, output.color_space, rows_per_write);
    case ImageFormat::exr:
      return encode_exr(image, output.bit_depth, rows_per_write);
    case ImageFormat::webp: {
      const std::vector<uint8_t> px = quantised<uint8_t>(image, 4, output.color_space);
      return write_webp(px.data(), image.width, image.height, output.quality,
                        encoded_size_bound(image.width, image.height, ImageFormat::webp, 8));
    }
  }
  throw std::runtime_error("unknown output format");
}

}  // namespace detail

size_t encoded_size_bound(int width, int height, ImageFormat format, int bit_depth) {
  const size_t w = size_t(std::max(width, 0)), h = size_t(std::max(height, 0));
  const size_t pixels = w * h;
  const size_t bytes_per_sample = bit_depth >= 16 ? size_t(bit_depth / 8) : 1;
  // Deflate (zip, PNG) of incompressible data stores it: 5 bytes a 16 KB block and a little
  // more; headers, tables and chunk framing well within 64 KB.
  const auto stored = [](size_t raw) { return raw + raw / 500 + 65536; };
  switch (format) {
    case ImageFormat::png: {
      const size_t raw = h * (w * 4 * bytes_per_sample + 1);
      return stored(raw) + (raw / (256 * 1024) + 1) * 64;  // a chunk per band
    }
    case ImageFormat::tiff:
      return stored(pixels * 4 * bytes_per_sample);
    case ImageFormat::jpeg:
      // Quality 95 without subsampling: well below 3 B a pixel for rendered frames; noise can
      // cost more than its pixels (the Huffman codes of large coefficients), hence 1.5x.
      return stored(pixels * 3 + pixels * 3 / 2);
    case ImageFormat::exr:
      return stored(pixels * (bit_depth == 16 ? 8 : 16)) + h * 8;  // + the line offset table
    case ImageFormat::webp:
      return webp_size_bound(int(std::min<size_t>(w, INT32_MAX)),
                             int(std::min<size_t>(h, INT32_MAX)));
  }
  return 0;
}

std::string content_type(ImageFormat format) {
  switch (format) {
    case ImageFormat::png:
      return "image/png";
    case ImageFormat::jpeg:
      return "image/jpeg";
    case ImageFormat::tiff:
      return "image/tiff";
    case ImageFormat::exr:
      return "image/x-exr";
    case ImageFormat::webp:
      return "image/webp";
  }
  return "application/octet-stream";
}

std::optional<ImageFormat> format_from_extension(std::string_view path) {
  const size_t slash = path.find_last_of("/\\");
  const std::string_view name = slash == std::string_view::npos ? path : path.substr(slash + 1);
  const size_t dot = name.rfind('.');
  if (dot == std::string_view::npos) return std::nullopt;
  std::string ext;
  for (char c : name.substr(dot + 1))
    ext += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == "png") return ImageFormat::png;
  if (ext == "jpg" || ext == "jpeg") return ImageFormat::jpeg;
  if (ext == "tif" || ext == "tiff") return ImageFormat::tiff;
  if (ext == "exr") return ImageFormat::exr;
  if (ext == "webp") return ImageFormat::webp;
  return std::nullopt;
}

}  // namespace lightcast::api
