// Rendered images to file bytes, in memory: PNG, JPEG, TIFF, OpenEXR.
//
// Values are written as computed (no gamma, like the OpenGL framebuffer), integers quantised as
// round(clamp(v, 0, 1) * (2^bits - 1)); floats (EXR) unclamped. Alpha is unassociated (straight),
// as the image holds it and as API.md promises, in every format that has alpha:
//   png   8 or 16 bit RGBA: our own parallel writer (png_writer.h), Paeth filter, zlib Z_RLE.
//   jpeg  8 bit RGB, quality 95, 4:4:4 chroma (no subsampling): JPEG has no alpha, so alpha is
//         dropped (the colour is written as it is, not composited over anything).
//   tiff  8 or 16 bit RGBA, deflate with the horizontal predictor; ExtraSamples says
//         "unassociated alpha".
//   exr   16 (half) or 32 (float) bit RGBA, zip compression. Note that OpenEXR's convention is
//         associated alpha: an EXR reader that follows it will take our straight colour as
//         premultiplied where alpha < 1. Always linear: color_space srgb is refused.
//   webp  8 bit RGBA (straight alpha, as WebP defines it), lossless unless `quality` is given
//         (api/webp_writer.h, libwebp).
// With color_space srgb, R, G and B go through the sRGB transfer function (api/srgb.h) before
// they are quantised, as GL_FRAMEBUFFER_SRGB writes them; alpha does not. jpeg's quality is
// output.quality, 95 by default.
// JPEG, TIFF and EXR are written by OpenImageIO into memory through its IOVecOutput proxy (OIIO
// 2.4's writers support "ioproxy"), PNG by our own code: no temporary files. The same image and
// settings give the same bytes (no time stamps, thread counts do not matter). One caveat: OIIO's
// TIFF writer checkpoints the directory when a write has taken over 5 s, which may move bytes; a
// 1080p TIFF takes a quarter of a second.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "core/image.h"
#include "core/scene.h"

namespace lightcast::api {

// nullopt when the format can be written at that bit depth, else a message naming the problem
// (for validation before rendering): png/tiff 8 or 16, jpeg 8, exr 16 or 32.
std::optional<std::string> check_output(const OutputSettings& output);

// check_output(), plus what depends on the answer's size (webp's 16383 pixels a side: the
// region's, if any), with the JSON Pointer of the field to blame.
struct OutputProblem {
  std::string pointer;
  std::string message;
};
std::optional<OutputProblem> output_problem(const OutputSettings& output,
                                            const ImageSettings& image);

// The file's bytes. Throws std::runtime_error when check_output() rejects the settings, the image
// is empty or malformed, or an encoder fails.
std::string encode_image(const Image& image, const OutputSettings& output);

// An upper bound of encode_image()'s size for an image of width x height (what memory admission
// counts for the answer, and what the OIIO writers reserve for it).
size_t encoded_size_bound(int width, int height, ImageFormat format, int bit_depth);

namespace detail {
// encode_image, handing the OIIO writers (jpeg, tiff, exr) `rows_per_write` rows per call
// (0: a few MB worth, as encode_image does, checking for cancellation in between; -1: the whole
// image in one write_image call). For tests: the bytes must not depend on it.
std::string encode_image_in_pieces(const Image& image, const OutputSettings& output,
                                   int rows_per_write);
}  // namespace detail

// The format's name as output.format spells it: png, jpeg, tiff, exr, webp.
const char* format_name(ImageFormat format);

// image/png, image/jpeg, image/tiff, image/x-exr, image/webp.
std::string content_type(ImageFormat format);

// By the file name's extension, case-insensitive: .png, .jpg/.jpeg, .tif/.tiff, .exr, .webp.
std::optional<ImageFormat> format_from_extension(std::string_view path);

}  // namespace lightcast::api
