// Animated PNG (APNG 1.0: acTL, fcTL, fdAT) of frames that write_png encoded: every browser's
// <img> plays it, and a decoder without APNG shows frame 0. Each frame's compressed data is the
// one its PNG holds (the same deflate bands), frame 0 in IDAT chunks as the default image, the
// others in fdAT; every frame replaces the whole canvas (dispose none, blend source), so a
// transparent background stays transparent.
#pragma once

#include <string>
#include <vector>

namespace lightcast::api {

// The APNG of `frames` (PNG files from write_png, all of one IHDR), each shown `delay_ms`
// milliseconds, played `loops` times (0: forever). Throws std::runtime_error for no frames,
// malformed PNGs or frames of different sizes or depths.
std::string write_apng(const std::vector<std::string>& frames, int delay_ms, int loops);

}  // namespace lightcast::api
