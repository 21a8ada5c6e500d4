#include "api/pass_encoder.h"

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "api/image_encoder.h"
#include "api/oiio_memory_writer.h"
#include "api/pixel_quantise.h"
#include "api/png_writer.h"
#include "core/saturating.h"

namespace lightcast::api {
namespace {

int channels_of(Pass p) {
  switch (p) {
    case Pass::color:
      return 4;
    case Pass::normal:
      return 3;
    default:
      return 1;
  }
}

// A png/tiff single pass as integer samples: channels, bit depth, the samples.
struct IntegerPass {
  int channels = 1, bits = 16;
  std::vector<uint16_t> samples;
};

IntegerPass integer_pass(Pass pass, const PassImages& p, int bit_depth) {
  const size_t pixels = size_t(p.width) * size_t(p.height);
  IntegerPass out;
  switch (pass) {
    case Pass::depth:
      out.samples.resize(pixels);
      for (size_t i = 0; i < pixels; ++i) out.samples[i] = quantise16(p.depth[i]);
      break;
    case Pass::object_id:
      out.samples.resize(pixels);
      for (size_t i = 0; i < pixels; ++i) {
        if (p.object_id[i] > 0xFFFFu) throw std::runtime_error("object_id above 65535");
        out.samples[i] = static_cast<uint16_t>(p.object_id[i]);
      }
      break;
    case Pass::normal:
      out.channels = 3, out.bits = bit_depth;
      out.samples.resize(3 * pixels);
      for (size_t i = 0; i < 3 * pixels; ++i) {
        const float v = p.normal[i] * 0.5f + 0.5f;
        out.samples[i] = bit_depth == 8 ? quantise8(v) : quantise16(v);
      }
      break;
    default:
      throw std::runtime_error("pass has no integer encoding");
  }
  return out;
}

std::string encode_tiff_pass(const IntegerPass& ip, int width, int height) {
  const OIIO::TypeDesc type = ip.bits == 8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16;
  OIIO::ImageSpec spec(width, height, ip.channels, type);
  spec.attribute("compression", "zip");
  spec.attribute("DateTime", 0);  // no time stamp (as encode_tiff in image_encoder.cpp)
  OutputSettings o;
  o.format = ImageFormat::tiff;
  o.bit_depth = ip.bits;
  const size_t bound = encoded_size_bound(width, height, ImageFormat::tiff, ip.bits);
  if (ip.bits == 8) {
    std::vector<uint8_t> bytes(ip.samples.begin(), ip.samples.end());
    return detail::write_with_oiio("tiff", spec, type, bytes.data(), bound, 0);
  }
  return detail::write_with_oiio("tiff", spec, type, ip.samples.data(), bound, 0);
}

std::string encode_exr_passes(const Image& color, const PassImages& p,
                              const OutputSettings& output) {
  const OIIO::TypeDesc plane =
      output.bit_depth == 16 ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT;
  std::vector<std::string> names;
  std::vector<OIIO::TypeDesc> formats;
  for (Pass pass : output.passes) {
    switch (pass) {
      case Pass::color:
        for (const char* n : {"R", "G", "B", "A"}) names.push_back(n), formats.push_back(plane);
        break;
      case Pass::depth:
        names.push_back("Z"), formats.push_back(plane);
        break;
      case Pass::distance:
        names.push_back("distance"), formats.push_back(plane);
        break;
      case Pass::normal:
        for (const char* n : {"N.X", "N.Y", "N.Z"}) names.push_back(n), formats.push_back(plane);
        break;
      case Pass::object_id:
        names.push_back("id"), formats.push_back(OIIO::TypeDesc::FLOAT);  // exact integers
        break;
    }
  }
  const int nch = int(names.size());
  OIIO::ImageSpec spec(p.width, p.height, nch, plane);
  spec.channelnames = names;
  spec.channelformats = formats;
  spec.alpha_channel = -1;
  spec.z_channel = -1;
  for (int c = 0; c < nch; ++c) {
    if (names[c] == "A") spec.alpha_channel = c;
    if (names[c] == "Z") spec.z_channel = c;
  }
  spec.attribute("oiio:UnassociatedAlpha", 1);  // as encode_exr: our alpha is straight
  spec.attribute("compression", "zip");
  spec.attribute("DateTime", "");  // no time stamp (as encode_exr)
  // Interleaved floats, channel by channel in the listed order (ids converted exactly).
  const size_t pixels = size_t(p.width) * size_t(p.height);
  std::vector<float> px(pixels * size_t(nch));
  for (size_t i = 0; i < pixels; ++i) {
    float* d = &px[i * size_t(nch)];
    for (Pass pass : output.passes) {
      switch (pass) {
        case Pass::color:
          for (int c = 0; c < 4; ++c) *d++ = color.rgba[4 * i + size_t(c)];
          break;
        case Pass::depth:
          *d++ = p.depth[i];
          break;
        case Pass::distance:
          *d++ = p.distance[i];
          break;
        case Pass::normal:
          for (int c = 0; c < 3; ++c) *d++ = p.normal[3 * i + size_t(c)];
          break;
        case Pass::object_id:
          *d++ = float(p.object_id[i]);
          break;
      }
    }
  }
  return detail::write_with_oiio("openexr", spec, OIIO::TypeDesc::FLOAT, px.data(),
                                 passes_encoded_size_bound(p.width, p.height, output), 0);
}

}  // namespace

bool colour_only(const OutputSettings& output) {
  return output.passes.size() == 1 && output.passes[0] == Pass::color;
}

std::optional<PassProblem> check_passes(const OutputSettings& output, size_t objects) {
  const auto at = [](size_t i, std::string message) {
    return PassProblem{422, "/output/passes/" + std::to_string(i), std::move(message)};
  };
  if (output.passes.empty()) return PassProblem{422, "/output/passes", "passes must list a pass"};
  const std::string fmt = format_name(output.format);
  for (size_t i = 0; i < output.passes.size(); ++i) {
    const Pass p = output.passes[i];
    const std::string name(pass_name(p));
    switch (output.format) {
      case ImageFormat::exr:
        break;
      case ImageFormat::jpeg:
      case ImageFormat::webp:
        if (p != Pass::color)
          return at(i, fmt + " carries the color pass only; " + name + " needs png, tiff or exr");
        break;
      case ImageFormat::png:
      case ImageFormat::tiff:
        if (i > 0) return at(i, fmt + " carries one pass; several passes in one file need exr");
        if (p == Pass::distance)
          return at(i,
                    "distance has no integer encoding in " + fmt + " (it is unbounded); use exr");
        if (p == Pass::object_id && objects > 0xFFFFu)
          return at(i, "object_id in " + fmt +
                           " is 16-bit and holds at most 65535 objects; "
                           "this scene has " +
                           std::to_string(objects) + " (use exr)");
        break;
    }
  }
  return std::nullopt;
}

std::string encode_passes(const Image& color, const PassImages& passes,
                          const OutputSettings& output) {
  if (colour_only(output)) return encode_image(color, output);
  if (auto problem = check_passes(output)) throw std::runtime_error(problem->message);
  if (auto problem = check_output(output)) throw std::runtime_error(*problem);
  if (output.format == ImageFormat::exr) return encode_exr_passes(color, passes, output);
  const Pass pass = output.passes[0];
  if (pass == Pass::color) return encode_image(color, output);
  const IntegerPass ip = integer_pass(pass, passes, output.bit_depth);
  if (output.format == ImageFormat::png)
    return write_png_samples(ip.samples, passes.width, passes.height, ip.channels, ip.bits);
  return encode_tiff_pass(ip, passes.width, passes.height);
}

size_t passes_encoded_size_bound(int width, int height, const OutputSettings& output) {
  if (colour_only(output) || output.passes.empty())
    return encoded_size_bound(width, height, output.format, output.bit_depth);
  const size_t w = size_t(std::max(width, 0)), h = size_t(std::max(height, 0));
  const auto stored = [](size_t raw) { return saturating_sum(raw, raw / 500, size_t{65536}); };
  if (output.format == ImageFormat::exr) {
    size_t per_pixel = 0;
    const size_t plane = output.bit_depth == 16 ? 2 : 4;
    for (Pass p : output.passes)
      per_pixel += p == Pass::object_id ? 4 : size_t(channels_of(p)) * plane;
    // + the line offset table (8 B a block of rows, at most one a row).
    return saturating_sum(stored(saturating_mul(saturating_mul(w, h), per_pixel)), h * 8);
  }
  const Pass p = output.passes[0];
  if (p == Pass::color) return encoded_size_bound(width, height, output.format, output.bit_depth);
  const size_t sample_bytes = p == Pass::normal && output.bit_depth == 8 ? 1 : 2;
  const size_t row = saturating_mul(w, size_t(channels_of(p)) * sample_bytes);
  if (output.format == ImageFormat::png) {
    const size_t raw = saturating_mul(h, row + 1);
    return saturating_sum(stored(raw), (raw / (256 * 1024) + 1) * 64);  // a chunk per band
  }
  return stored(saturating_mul(h, row));
}

PassBytes pass_bytes(int width, int height, int samples, const OutputSettings& output) {
  const PassSet s = pass_set(output.passes);
  PassBytes b;
  if (!s.any()) return b;
  const size_t w = size_t(std::max(width, 0)), h = size_t(std::max(height, 0));
  const size_t pixels = saturating_mul(w, h);
  size_t per_pixel = 0;
  per_pixel += s.depth ? 4 : 0;
  per_pixel += s.distance ? 4 : 0;
  per_pixel += s.normal ? 12 : 0;
  per_pixel += s.object_id ? 4 : 0;
  b.planes = saturating_mul(pixels, per_pixel);
  // Every slot of every tile (core/visibility.h), 32 B a SampleHit.
  const size_t tw = (w + kRenderTile - 1) / kRenderTile, th = (h + kRenderTile - 1) / kRenderTile;
  b.hits = saturating_mul(saturating_mul(saturating_mul(tw, th), size_t(kRenderTile) * kRenderTile),
                          saturating_mul(size_t(std::max(samples, 1)), sizeof(SampleHit)));
  // exr: the interleaved float copy; png/tiff: the integer samples (2 B each, + a byte copy for
  // an 8-bit tiff).
  size_t channels = 0;
  for (Pass p : output.passes) channels += size_t(channels_of(p));
  b.encoder = output.format == ImageFormat::exr ? saturating_mul(pixels, channels * 4)
                                                : saturating_mul(pixels, channels * 3);
  return b;
}

}  // namespace lightcast::api
