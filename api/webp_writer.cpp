#include "api/webp_writer.h"

#include <webp/encode.h>

#include <stdexcept>

#include "core/cancellation.h"

namespace lightcast::api {
namespace {

int append_to_string(const uint8_t* data, size_t size, const WebPPicture* picture) {
  static_cast<std::string*>(picture->custom_ptr)->append(reinterpret_cast<const char*>(data), size);
  return 1;
}

// Called by the encoder as it goes: 0 aborts it (the request's deadline or shutdown).
int still_wanted(int /*percent*/, const WebPPicture* /*picture*/) {
  return tbb::is_current_task_group_canceling() ? 0 : 1;
}

const char* error_text(WebPEncodingError e) {
  switch (e) {
    case VP8_ENC_ERROR_OUT_OF_MEMORY:
    case VP8_ENC_ERROR_BITSTREAM_OUT_OF_MEMORY:
      return "out of memory";
    case VP8_ENC_ERROR_BAD_DIMENSION:
      return "bad dimension";
    case VP8_ENC_ERROR_FILE_TOO_BIG:
      return "file too big";
    default:
      return "encoder error";
  }
}

// Frees the picture's buffers on every way out.
struct Picture {
  WebPPicture p;
  Picture() {
    if (!WebPPictureInit(&p)) throw std::runtime_error("webp: libwebp version mismatch");
  }
  ~Picture() { WebPPictureFree(&p); }
  Picture(const Picture&) = delete;
  Picture& operator=(const Picture&) = delete;
};

}  // namespace

std::string write_webp(const uint8_t* rgba, int width, int height, std::optional<int> quality,
                       size_t reserve) {
  if (width <= 0 || height <= 0 || width > kWebpMaxSide || height > kWebpMaxSide)
    throw std::runtime_error("webp: cannot encode a " + std::to_string(width) + "x" +
                             std::to_string(height) + " image");
  WebPConfig config;
  if (quality) {
    if (!WebPConfigPreset(&config, WEBP_PRESET_DEFAULT, float(*quality)))
      throw std::runtime_error("webp: libwebp version mismatch");
  } else {
    if (!WebPConfigInit(&config) || !WebPConfigLosslessPreset(&config, 1))
      throw std::runtime_error("webp: libwebp version mismatch");
  }
  // The colour under transparent pixels is kept: our alpha is straight, and a client may
  // composite or threshold it itself.
  config.exact = 1;
  config.thread_level = 0;
  // Lossy VP8 stores chroma at half resolution: the sharp (iterative) RGB->YUV conversion keeps
  // rendered silhouettes (a red sphere on blue) from bleeding, for a little more time.
  if (quality) config.use_sharp_yuv = 1;
  if (!WebPValidateConfig(&config)) throw std::runtime_error("webp: invalid configuration");

  Picture picture;
  WebPPicture& pic = picture.p;
  pic.width = width;
  pic.height = height;
  // Imported as ARGB: lossless encodes it; for lossy, WebPEncode converts it to YUVA itself, the
  // sharp way (an import straight to YUVA would take the plain conversion).
  pic.use_argb = 1;
  if (!WebPPictureImportRGBA(&pic, rgba, width * 4))
    throw std::runtime_error("webp: out of memory importing the image");
  std::string out;
  out.reserve(reserve);
  pic.writer = append_to_string;
  pic.custom_ptr = &out;
  pic.progress_hook = still_wanted;
  if (!WebPEncode(&config, &pic)) {
    if (pic.error_code == VP8_ENC_ERROR_USER_ABORT) throw Cancelled();
    throw std::runtime_error(std::string("webp: ") + error_text(pic.error_code));
  }
  return out;
}

size_t webp_size_bound(int width, int height) {
  const size_t pixels = size_t(width > 0 ? width : 0) * size_t(height > 0 ? height : 0);
  // Incompressible pixels cost about their 4 bytes in VP8L (a Huffman-coded literal per channel,
  // about 8 bits each for noise), and less in VP8 at quality 100 with its lossless alpha plane;
  // headers, chunks and code tables well within 64 KB; the 1/8 is margin. Not a proof: checked
  // on noise, lossless and at qualities 1 and 100 (Webp.SizeBoundHoldsForNoise). A file over it
  // only grows the answer's string (admission counted the bound).
  return pixels * 4 + pixels / 8 + 65536;
}

}  // namespace lightcast::api
