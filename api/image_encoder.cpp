#include "api/image_encoder.h"

#include "core/cancellation.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cctype>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "api/pixel_quantise.h"
#include "api/png_writer.h"

namespace lightcast::api {
namespace {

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
  }
  return "unknown";
}

void check_image(const Image& image) {
  if (image.width <= 0 || image.height <= 0)
    throw std::runtime_error("cannot encode an empty image");
  if (image.rgba.size() != 4 * static_cast<size_t>(image.width) * image.height)
    throw std::runtime_error("image pixel buffer does not match its size");
}

// The image's first `channels` channels quantised to T (uint8_t or uint16_t), rows in parallel.
template <class T>
std::vector<T> quantised(const Image& image, int channels) {
  const size_t width = static_cast<size_t>(image.width);
  std::vector<T> out(width * image.height * channels);
  tbb::parallel_for(tbb::blocked_range<int>(0, image.height),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int y = r.begin(); y < r.end(); ++y) {
                        const float* src = image.pixel(0, y);
                        T* dst = &out[static_cast<size_t>(y) * width * channels];
                        for (size_t x = 0; x < width; ++x, src += 4, dst += channels)
                          for (int c = 0; c < channels; ++c)
                            dst[c] = sizeof(T) == 1 ? quantise8(src[c]) : quantise16(src[c]);
                      }
                    });
  throw_if_cancelled();
  return out;
}

// One image written by the OIIO plugin `plugin` into memory through an IOVecOutput proxy.
std::string write_with_oiio(const char* plugin, const OIIO::ImageSpec& spec, OIIO::TypeDesc type,
                            const void* pixels) {
  auto out = OIIO::ImageOutput::create(plugin);
  if (!out)
    throw std::runtime_error(std::string("no OpenImageIO writer for ") + plugin + ": " +
                             OIIO::geterror());
  // The writers used here all support it in OIIO 2.4 (a test checks); so no temporary files.
  if (!out->supports("ioproxy"))
    throw std::runtime_error(std::string("the OpenImageIO ") + plugin +
                             " writer cannot write to memory");
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput proxy(bytes);
  // The plugin is already chosen; with a proxy set, the name is never opened as a file.
  if (!out->set_ioproxy(&proxy) || !out->open(std::string("memory.") + plugin, spec) ||
      !out->write_image(type, pixels) || !out->close())
    throw std::runtime_error(std::string("OpenImageIO ") + plugin + " writer: " + out->geterror());
  return std::string(bytes.begin(), bytes.end());
}

OIIO::ImageSpec rgba_spec(const Image& image, OIIO::TypeDesc type) {
  OIIO::ImageSpec spec(image.width, image.height, 4, type);
  // Our alpha is straight: without this OIIO would take the colour as premultiplied and divide.
  spec.attribute("oiio:UnassociatedAlpha", 1);
  return spec;
}

std::string encode_jpeg(const Image& image) {
  const std::vector<uint8_t> rgb = quantised<uint8_t>(image, 3);  // JPEG has no alpha: dropped
  OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
  spec.attribute("Compression", "jpeg:95");
  // Rendered edges are sharp in colour too (a red sphere on blue); 4:2:0 would smear them.
  spec.attribute("jpeg:subsampling", "4:4:4");
  return write_with_oiio("jpeg", spec, OIIO::TypeDesc::UINT8, rgb.data());
}

std::string encode_tiff(const Image& image, int bits) {
  const OIIO::TypeDesc type = bits == 8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16;
  OIIO::ImageSpec spec = rgba_spec(image, type);
  spec.attribute("compression", "zip");  // deflate, with OIIO's horizontal predictor
  // OIIO stamps TIFFs with the current time unless "DateTime" is present; present but not a
  // string, it is not written at all (TIFFOutput::put_parameter takes strings only), so the bytes
  // do not change from second to second.
  spec.attribute("DateTime", 0);
  if (bits == 8) {
    const std::vector<uint8_t> px = quantised<uint8_t>(image, 4);
    return write_with_oiio("tiff", spec, type, px.data());
  }
  const std::vector<uint16_t> px = quantised<uint16_t>(image, 4);
  return write_with_oiio("tiff", spec, type, px.data());
}

std::string encode_exr(const Image& image, int bits) {
  OIIO::ImageSpec spec =
      rgba_spec(image, bits == 16 ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
  spec.attribute("compression", "zip");
  // OIIO writes the current time as "capDate" unless "DateTime" is given; an empty one is
  // written as an empty capDate. (The integer of encode_tiff() would drop it, but OIIO's EXR
  // writer prints a debug line about the type on every image.)
  spec.attribute("DateTime", "");
  // Floats unclamped: EXR is the format for values outside [0,1] (which lighting never makes).
  return write_with_oiio("openexr", spec, OIIO::TypeDesc::FLOAT, image.rgba.data());
}

}  // namespace

std::optional<std::string> check_output(const OutputSettings& output) {
  const int bits = output.bit_depth;
  const std::string got = ", got " + std::to_string(bits);
  switch (output.format) {
    case ImageFormat::png:
    case ImageFormat::tiff:
      if (bits == 8 || bits == 16) return std::nullopt;
      return std::string("bit_depth must be 8 or 16 for ") + format_name(output.format) + got;
    case ImageFormat::jpeg:
      if (bits == 8) return std::nullopt;
      return "bit_depth must be 8 for jpeg" + got;
    case ImageFormat::exr:
      if (bits == 16 || bits == 32) return std::nullopt;
      return "bit_depth must be 16 (half) or 32 (float) for exr" + got;
  }
  return "unknown output format";
}

std::string encode_image(const Image& image, const OutputSettings& output) {
  if (auto problem = check_output(output)) throw std::runtime_error(*problem);
  check_image(image);
  switch (output.format) {
    case ImageFormat::png:
      return write_png(image, output.bit_depth);
    case ImageFormat::jpeg:
      return encode_jpeg(image);
    case ImageFormat::tiff:
      return encode_tiff(image, output.bit_depth);
    case ImageFormat::exr:
      return encode_exr(image, output.bit_depth);
  }
  throw std::runtime_error("unknown output format");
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
  return std::nullopt;
}

}  // namespace lightcast::api
