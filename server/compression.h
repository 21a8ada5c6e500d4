// Compressing JSON answers. cpp-httplib would compress on its own, but it prefers brotli at
// its default quality 11 whenever a browser offers "br" — seconds for a 20 MB vertex answer —
// so the server decides instead: gzip at a fast level, for bodies where it pays.
#pragma once

#include <string>
#include <string_view>

namespace lightcast::server {

// Whether an Accept-Encoding value accepts gzip (or *) with a non-zero q-value.
bool accepts_gzip(std::string_view accept_encoding);

// gzip stream of `data` at zlib level `level` (1: fastest).
std::string gzip(std::string_view data, int level = 1);

// Bodies smaller than this go out as they are: the framing would eat the gain.
inline constexpr size_t kCompressMinBytes = 1024;

}  // namespace lightcast::server
