// WebP files from 8-bit RGBA, in memory, with libwebp (the library under OpenImageIO's WebP
// plugin; used directly for its exact settings: lossless with the RGB under transparent pixels
// kept, and no alpha premultiplication round trip).
//
// Lossless (no quality): VP8L at libwebp's lossless preset 1 of 0..9 (a fast one; the default 6
// was not measured against it), every pixel decoded exactly as given, alpha and the colour under
// alpha 0 included. Lossy (quality 1..100): VP8 at that quality with libwebp's default preset
// and sharp RGB->YUV, alpha stored losslessly beside it. Alpha is straight (unassociated), as
// WebP defines it. One thread, so the bytes do not depend on the machine; libwebp is serial
// anyway. On the 1080p frame of bench/image_encode_bench: lossless 403 KB in 0.44 s of CPU,
// quality 80 25 KB in 0.35 s (the PNG writer: 696 KB, 0.10 s of CPU over its threads).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace lightcast::api {

// WebP's largest width and height (the format's 14-bit dimensions).
inline constexpr int kWebpMaxSide = 16383;

// The file of a width x height image of RGBA bytes (4 per pixel, rows top to bottom), in a
// string reserved at `reserve` bytes. Throws std::runtime_error on a size WebP cannot hold or an
// encoder failure, Cancelled when the request is cancelled while encoding.
std::string write_webp(const uint8_t* rgba, int width, int height, std::optional<int> quality,
                       size_t reserve = 0);

// An upper bound of write_webp()'s size (what memory admission counts for the answer).
size_t webp_size_bound(int width, int height);

}  // namespace lightcast::api
