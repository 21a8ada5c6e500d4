// A PNG writer that deflates horizontal bands of the image in parallel (the pigz scheme), because
// one-threaded zlib cannot write a 1920x1080 frame in the 40 ms a render answer may spend on it.
//
// The frame is cut into bands of whole scanlines whose size depends only on the image width and
// bit depth, never on the number of threads, so the bytes are the same on any machine. Each band
// is filtered and deflated on its own as raw deflate ending in a sync flush (byte-aligned, not
// final), the last with Z_FINISH; their concatenation behind a zlib header, with the Adler-32 of
// all the filtered bytes combined from the bands' (adler32_combine), is one valid zlib stream.
// Each band goes into its own IDAT chunk. A band does not see the previous band's bytes as
// history; measured on 1080p frames against one stream, that costs < 0.1 % with the default
// options (Z_RLE looks back one byte only) and up to 0.6 % with LZ77 at level 1.
#pragma once

#include <string>

#include "core/image.h"

namespace lightcast::api {

// The PNG row filter, one for every row (PNG filter types 0..4 without 3, "average").
enum class PngFilter { none, sub, up, paeth };

// The defaults are the choice for render answers, by measurement on 1080p frames with two cores
// (bench/image_encode_bench.cpp): Paeth + Z_RLE made the smallest files of the fast settings on
// smooth-shaded frames, 6-13 % below Sub + level 1 and up to 19 % below Sub + Z_RLE (worst case,
// a lit height field filling the frame: 1.21 MB, against 1.37 and 1.50 MB), in 2-5 ms more than
// those (23, 30 and 34 ms for the whole scene, a close-up and the height field). Flat-shaded
// frames are small whatever the choice (0.14-0.20 MB, within 5 %). Level 2 costs 20-30 % more
// time for 6-8 % less. OIIO's own writer takes 45-64 ms at level 1, 270-440 ms by default.
struct PngOptions {
  int level = 1;  // zlib level 1..9 (Z_RLE ignores it)
  PngFilter filter = PngFilter::paeth;
  bool rle = true;  // zlib strategy Z_RLE instead of Z_DEFAULT_STRATEGY
};

// 8- or 16-bit RGBA (colour type 6), values quantised as round(clamp(v,0,1) * (2^bits - 1)),
// alpha stored as given (PNG alpha is unassociated). No gAMA/sRGB/text chunks: values are
// written as computed, like the OpenGL framebuffer, and nothing varies from run to run.
// Throws std::runtime_error on a malformed image (empty, or rgba of the wrong size), a bit depth
// other than 8 or 16, or a zlib failure.
std::string write_png(const Image& image, int bit_depth, const PngOptions& options = {});

}  // namespace lightcast::api
