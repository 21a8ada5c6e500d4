// A PNG writer that deflates horizontal bands of the image in parallel (the pigz scheme), because
// one-threaded zlib cannot write a 1920x1080 frame in the 40 ms a render answer may spend on it.
//
// The frame is cut into bands of whole scanlines whose size depends only on the image width and
// bit depth, never on the number of threads, so the bytes are the same on any machine. Each band
// is filtered and deflated on its own as raw deflate ending in a sync flush (byte-aligned, not
// final), the last with Z_FINISH; their concatenation behind a zlib header, with the Adler-32 of
// all the filtered bytes combined from the bands' (adler32_combine), is one valid zlib stream.
// Each band goes into its own IDAT chunk. A band does not see the previous band's bytes as
// history, which costs little in size: the default strategy (Z_RLE) looks back one byte only.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/image.h"

namespace lightcast::api {

// The PNG row filter, one for every row (PNG filter types 0..4 without 3, "average").
enum class PngFilter { none, sub, up, paeth };

// The defaults are the choice for render answers, by measurement on 1080p frames
// (bench/image_encode_bench, figures in docs/PERFORMANCE.md): Paeth + Z_RLE makes the smallest
// files of the fast settings on smooth-shaded frames for a little more time; flat-shaded frames
// are small whatever the choice; higher levels cost more time than they save in bytes.
struct PngOptions {
  int level = 1;  // zlib level 1..9 (Z_RLE ignores it)
  PngFilter filter = PngFilter::paeth;
  bool rle = true;  // zlib strategy Z_RLE instead of Z_DEFAULT_STRATEGY
  // R, G, B through the sRGB transfer function (api/srgb.h) before quantising, alpha as it is;
  // the file then has an sRGB chunk (rendering intent perceptual) saying so.
  bool srgb = false;
};

// 8- or 16-bit RGBA (colour type 6), values quantised as round(clamp(v,0,1) * (2^bits - 1)),
// alpha stored as given (PNG alpha is unassociated). No gAMA/sRGB/text chunks: values are
// written as computed, like the OpenGL framebuffer, and nothing varies from run to run.
// Throws std::runtime_error on a malformed image (empty, or rgba of the wrong size), a bit depth
// other than 8 or 16, or a zlib failure.
std::string write_png(const Image& image, int bit_depth, const PngOptions& options = {});

// Integer samples as they are (each below 2^bit_depth), `channels` per pixel: 1 grey (colour
// type 0), 3 RGB (2) or 4 RGBA (6), rows from the top. For the image passes
// (api/pass_encoder.h): 16-bit depth and object IDs, normals as RGB. Throws as write_png().
std::string write_png_samples(const std::vector<uint16_t>& samples, int width, int height,
                              int channels, int bit_depth, const PngOptions& options = {});

}  // namespace lightcast::api
