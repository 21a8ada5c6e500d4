#include "api/png_writer.h"

#include <tbb/parallel_for.h>
#include <zlib.h>

#include "core/cancellation.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <vector>

#include "api/pixel_quantise.h"
#include "api/srgb.h"

namespace lightcast::api {
namespace {

// Filtered bytes per band: small enough that a 1080p frame makes ~30 bands to spread over the
// cores, large enough that restarting the deflate history per band costs nothing measurable.
constexpr size_t kBandBytes = 256 * 1024;

void put_u32(std::string& s, uint32_t v) {
  const char b[4] = {static_cast<char>(v >> 24), static_cast<char>(v >> 16),
                     static_cast<char>(v >> 8), static_cast<char>(v)};
  s.append(b, 4);
}

#if defined(__SSE2__)
// quantise() on four samples: max(v, 0) gives 0 for NaN (SSE returns the second operand), and
// round-half-up of p >= 0 is trunc(p) + (p - trunc(p) >= 0.5), the difference being exact:
// the same integers as quantise()'s double addition, for every float.
inline __m128i quantise4(__m128 v, __m128 max) {
  const __m128 c = _mm_min_ps(_mm_max_ps(v, _mm_setzero_ps()), _mm_set1_ps(1.0f));
  const __m128 p = _mm_mul_ps(c, max);
  const __m128i t = _mm_cvttps_epi32(p);
  const __m128 up = _mm_cmpge_ps(_mm_sub_ps(p, _mm_cvtepi32_ps(t)), _mm_set1_ps(0.5f));
  return _mm_sub_epi32(t, _mm_castps_si128(up));  // the mask is -1 where it rounds up
}
#endif

// One row of samples as PNG stores them: big-endian, 4 channels. Explicitly vectorised: the
// compiler does not vectorise quantise() (the NaN-safe clamp before a conversion), and this
// was an eighth of the time of a 1080p frame.
void quantise_row(const float* src, size_t samples, int bit_depth, uint8_t* dst) {
  size_t i = 0;
  if (bit_depth == 8) {
#if defined(__SSE2__)
    const __m128 max = _mm_set1_ps(255.0f);
    for (; i + 16 <= samples; i += 16) {
      const __m128i a = quantise4(_mm_loadu_ps(src + i), max);
      const __m128i b = quantise4(_mm_loadu_ps(src + i + 4), max);
      const __m128i c = quantise4(_mm_loadu_ps(src + i + 8), max);
      const __m128i d = quantise4(_mm_loadu_ps(src + i + 12), max);
      const __m128i bytes = _mm_packus_epi16(_mm_packs_epi32(a, b), _mm_packs_epi32(c, d));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + i), bytes);
    }
#endif
    for (; i < samples; ++i) dst[i] = quantise8(src[i]);
  } else {
#if defined(__SSE2__)
    const __m128 max = _mm_set1_ps(65535.0f);
    const __m128i bias = _mm_set1_epi32(32768);
    for (; i + 8 <= samples; i += 8) {
      // Signed saturating pack of values biased into int16 range, then unbiased and byte-swapped.
      const __m128i a = _mm_sub_epi32(quantise4(_mm_loadu_ps(src + i), max), bias);
      const __m128i b = _mm_sub_epi32(quantise4(_mm_loadu_ps(src + i + 4), max), bias);
      const __m128i u16 = _mm_xor_si128(_mm_packs_epi32(a, b), _mm_set1_epi16(-32768));
      const __m128i be = _mm_or_si128(_mm_slli_epi16(u16, 8), _mm_srli_epi16(u16, 8));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + 2 * i), be);
    }
#endif
    for (; i < samples; ++i) {
      const uint16_t q = quantise16(src[i]);
      dst[2 * i] = static_cast<uint8_t>(q >> 8);
      dst[2 * i + 1] = static_cast<uint8_t>(q);
    }
  }
}

// The Paeth predictor of a (left), b (above), c (above left), in the form with p = a + b - c
// taken out (|p - a| = |b - c| ...) and without short-circuits, which the compiler vectorises.
uint8_t paeth_predictor(int a, int b, int c) {
  const int pa = std::abs(b - c), pb = std::abs(a - c), pc = std::abs(a + b - 2 * c);
  const int b_or_c = pb <= pc ? b : c;
  return static_cast<uint8_t>((pa <= pb) & (pa <= pc) ? a : b_or_c);
}

// PNG filtering of one row (spec section 9.2); bpp = bytes per pixel, prev = the row above (zeros
// above the first row). Written so that every filter's loop is vectorised.
void filter_row(PngFilter f, const uint8_t* __restrict cur, const uint8_t* __restrict prev,
                size_t n, size_t bpp, uint8_t* __restrict out) {
  switch (f) {
    case PngFilter::none:
      std::copy(cur, cur + n, out);
      break;
    case PngFilter::sub:
      for (size_t i = 0; i < bpp; ++i) out[i] = cur[i];
      for (size_t i = bpp; i < n; ++i) out[i] = static_cast<uint8_t>(cur[i] - cur[i - bpp]);
      break;
    case PngFilter::up:
      for (size_t i = 0; i < n; ++i) out[i] = static_cast<uint8_t>(cur[i] - prev[i]);
      break;
    case PngFilter::paeth:
      for (size_t i = 0; i < bpp; ++i) out[i] = static_cast<uint8_t>(cur[i] - prev[i]);
      for (size_t i = bpp; i < n; ++i)
        out[i] =
            static_cast<uint8_t>(cur[i] - paeth_predictor(cur[i - bpp], prev[i], prev[i - bpp]));
      break;
  }
}

uint8_t filter_type(PngFilter f) {
  switch (f) {
    case PngFilter::none:
      return 0;
    case PngFilter::sub:
      return 1;
    case PngFilter::up:
      return 2;
    case PngFilter::paeth:
      return 4;
  }
  return 0;
}

// What one thread needs to encode bands, kept from band to band and from image to image:
// allocating zlib's state and the buffers afresh for each band (about 1 MB of new pages a band)
// spent more time in memset and page faults than the whole filtering and checksumming (measured
// on a 1080p frame). Only encode_band() touches it, and it runs no other TBB work meanwhile, so
// no other band can interleave on the same thread. About 1 MB per thread that has written a PNG.
class Workspace {
 public:
  std::vector<uint8_t> prev, cur, filtered, compressed;
  std::vector<float> encoded;  // a row through the sRGB transfer function (PngOptions::srgb)

  Workspace() = default;
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;
  ~Workspace() {
    if (ready_) deflateEnd(&zs_);
  }

  // Compresses `filtered` as raw deflate ending in `flush` (Z_SYNC_FLUSH or Z_FINISH) into
  // `compressed`, from a reset stream: the result depends only on the input and the options.
  void deflate_band(int level, bool rle, int flush) {
    start(level, rle);
    compressed.resize(deflateBound(&zs_, filtered.size()) + 16);
    zs_.next_in = filtered.data();
    zs_.avail_in = static_cast<uInt>(filtered.size());
    for (;;) {
      if (zs_.total_out == compressed.size()) compressed.resize(2 * compressed.size());
      zs_.next_out = compressed.data() + zs_.total_out;
      zs_.avail_out = static_cast<uInt>(compressed.size() - zs_.total_out);
      const int rc = deflate(&zs_, flush);
      if (rc == Z_STREAM_ERROR) throw std::runtime_error("png: zlib deflate failed");
      // Done when a finish reports the end, or a sync flush returns with output space left.
      if (flush == Z_FINISH ? rc == Z_STREAM_END : zs_.avail_in == 0 && zs_.avail_out != 0) break;
    }
    compressed.resize(zs_.total_out);
  }

 private:
  void start(int level, bool rle) {
    if (ready_ && level == level_ && rle == rle_) {
      if (deflateReset(&zs_) != Z_OK) throw std::runtime_error("png: zlib deflateReset failed");
      return;
    }
    if (ready_) deflateEnd(&zs_);
    ready_ = false;
    zs_ = z_stream{};
    if (deflateInit2(&zs_, level, Z_DEFLATED, -15, 8, rle ? Z_RLE : Z_DEFAULT_STRATEGY) != Z_OK)
      throw std::runtime_error("png: zlib deflateInit2 failed");
    ready_ = true;
    level_ = level;
    rle_ = rle;
  }

  z_stream zs_{};
  bool ready_ = false;
  int level_ = 0;
  bool rle_ = false;
};

thread_local Workspace workspace;

struct Band {
  std::string body;     // "IDAT" + this band's piece of the zlib stream
  uLong crc = 0;        // CRC-32 of body
  uLong adler = 1;      // Adler-32 of this band's filtered bytes
  size_t filtered = 0;  // how many filtered bytes
};

uLong crc_of(uLong crc, const std::string& s) {
  return crc32(crc, reinterpret_cast<const Bytef*>(s.data()), static_cast<uInt>(s.size()));
}

// The image to write: `row(y, dst)` puts row y's samples as PNG stores them (big-endian) at dst.
struct Rows {
  int width = 0, height = 0;
  int channels = 4;  // 1 grey, 3 RGB, 4 RGBA
  int bit_depth = 8;
  std::function<void(int, uint8_t*)> row;
  size_t row_bytes() const { return size_t(width) * size_t(channels) * size_t(bit_depth / 8); }
};

Band encode_band(const Rows& rows, const PngOptions& options, int y0, int y1, bool first,
                 bool last) {
  const size_t bpp = size_t(rows.channels) * size_t(rows.bit_depth / 8);
  const size_t row_bytes = rows.row_bytes();

  Workspace& ws = workspace;
  ws.prev.assign(row_bytes, 0);  // the row above the image is zeros
  ws.cur.resize(row_bytes);
  if (y0 > 0) rows.row(y0 - 1, ws.prev.data());

  ws.filtered.resize(static_cast<size_t>(y1 - y0) * (row_bytes + 1));
  uint8_t* out = ws.filtered.data();
  for (int y = y0; y < y1; ++y, out += row_bytes + 1) {
    rows.row(y, ws.cur.data());
    out[0] = filter_type(options.filter);
    filter_row(options.filter, ws.cur.data(), ws.prev.data(), row_bytes, bpp, out + 1);
    std::swap(ws.prev, ws.cur);
  }
  ws.deflate_band(options.level, options.rle, last ? Z_FINISH : Z_SYNC_FLUSH);

  Band band;
  band.filtered = ws.filtered.size();
  band.adler = adler32(1, ws.filtered.data(), static_cast<uInt>(ws.filtered.size()));
  band.body.reserve(6 + ws.compressed.size());
  band.body = "IDAT";
  // zlib header: deflate, 32 KiB window, FLEVEL 0 ("fastest"), no dictionary; 0x7801 % 31 == 0.
  if (first) band.body += "\x78\x01";
  band.body.append(ws.compressed.begin(), ws.compressed.end());
  band.crc = crc_of(0, band.body);
  return band;
}

std::string write_rows(const Rows& rows, const PngOptions& options);

}  // namespace

std::string write_png(const Image& image, int bit_depth, const PngOptions& options) {
  if (bit_depth != 8 && bit_depth != 16)
    throw std::runtime_error("png: bit depth must be 8 or 16, got " + std::to_string(bit_depth));
  if (image.width <= 0 || image.height <= 0)
    throw std::runtime_error("png: cannot encode an empty image");
  if (image.rgba.size() != 4 * static_cast<size_t>(image.width) * image.height)
    throw std::runtime_error("png: image pixel buffer does not match its size");

  // Row y's samples as they are quantised: the image's, or their sRGB encoding (in the band's
  // thread's workspace).
  Rows rows{image.width, image.height, 4, bit_depth, [&](int y, uint8_t* dst) {
              const size_t samples = 4 * size_t(image.width);
              const float* src = image.pixel(0, y);
              if (options.srgb) {
                std::vector<float>& encoded = workspace.encoded;
                encoded.resize(samples);
                linear_to_srgb_rgba(src, size_t(image.width), encoded.data());
                src = encoded.data();
              }
              quantise_row(src, samples, bit_depth, dst);
            }};
  return write_rows(rows, options);
}

std::string write_png_samples(const std::vector<uint16_t>& samples, int width, int height,
                              int channels, int bit_depth, const PngOptions& options) {
  if (bit_depth != 8 && bit_depth != 16)
    throw std::runtime_error("png: bit depth must be 8 or 16, got " + std::to_string(bit_depth));
  if (channels != 1 && channels != 3 && channels != 4)
    throw std::runtime_error("png: 1, 3 or 4 channels, got " + std::to_string(channels));
  if (width <= 0 || height <= 0) throw std::runtime_error("png: cannot encode an empty image");
  if (samples.size() != size_t(width) * size_t(height) * size_t(channels))
    throw std::runtime_error("png: samples do not match the image size");
  const size_t n = size_t(width) * size_t(channels);
  Rows rows{width, height, channels, bit_depth, [&](int y, uint8_t* dst) {
              const uint16_t* src = samples.data() + size_t(y) * n;
              if (bit_depth == 8) {
                for (size_t i = 0; i < n; ++i) dst[i] = static_cast<uint8_t>(src[i]);
              } else {
                for (size_t i = 0; i < n; ++i) {
                  dst[2 * i] = static_cast<uint8_t>(src[i] >> 8);
                  dst[2 * i + 1] = static_cast<uint8_t>(src[i]);
                }
              }
            }};
  return write_rows(rows, options);
}

namespace {

std::string write_rows(const Rows& image, const PngOptions& options) {
  const int bit_depth = image.bit_depth;
  const size_t row_bytes = image.row_bytes() + 1;
  // zlib counts in 32 bits and a chunk holds < 2^31 bytes: a band (at least one row) must fit.
  if (row_bytes > (size_t{1} << 30)) throw std::runtime_error("png: image too wide");
  const int band_rows = static_cast<int>(std::max<size_t>(1, kBandBytes / row_bytes));
  const int bands = (image.height + band_rows - 1) / band_rows;

  std::vector<Band> parts(bands);
  tbb::parallel_for(0, bands, [&](int b) {
    const int y0 = b * band_rows, y1 = std::min(image.height, y0 + band_rows);
    parts[b] = encode_band(image, options, y0, y1, b == 0, b == bands - 1);
  });
  throw_if_cancelled();  // bands left unencoded would make a corrupt file

  uLong adler = parts[0].adler;
  size_t total = 8 + 25 + 12 + 13;
  for (int b = 1; b < bands; ++b)
    adler = adler32_combine(adler, parts[b].adler, static_cast<z_off_t>(parts[b].filtered));
  for (const Band& p : parts) total += p.body.size() + 8;

  std::string png;
  png.reserve(total + 4);
  png.append("\x89PNG\r\n\x1a\n", 8);

  std::string ihdr = "IHDR";
  put_u32(ihdr, static_cast<uint32_t>(image.width));
  put_u32(ihdr, static_cast<uint32_t>(image.height));
  ihdr += static_cast<char>(bit_depth);
  // Colour type (0 grey, 2 RGB, 6 RGBA), deflate, adaptive filtering, not interlaced.
  ihdr += static_cast<char>(image.channels == 1 ? 0 : image.channels == 3 ? 2 : 6);
  ihdr.append("\x00\x00\x00", 3);
  // A chunk: length of the data, type + data (body), then the data's tail, CRC of all but length.
  auto put_chunk = [&png](const std::string& body, uLong body_crc, const std::string& tail) {
    put_u32(png, static_cast<uint32_t>(body.size() - 4 + tail.size()));
    png += body;
    png += tail;
    put_u32(png, static_cast<uint32_t>(crc_of(body_crc, tail)));
  };
  put_chunk(ihdr, crc_of(0, ihdr), "");
  if (options.srgb) {
    const std::string srgb("sRGB\x00", 5);  // rendering intent 0, perceptual
    put_chunk(srgb, crc_of(0, srgb), "");
  }
  // The zlib stream's Adler-32 trailer ends the last IDAT.
  std::string adler_tail;
  put_u32(adler_tail, static_cast<uint32_t>(adler));
  for (int b = 0; b < bands; ++b) {
    put_chunk(parts[b].body, parts[b].crc, b == bands - 1 ? adler_tail : "");
    std::string().swap(parts[b].body);  // freed as it is copied: the file is never held twice
  }
  put_chunk("IEND", crc_of(0, "IEND"), "");
  return png;
}

}  // namespace

}  // namespace lightcast::api
