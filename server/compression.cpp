#include "server/compression.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <stdexcept>
#include <string>

namespace lightcast::server {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

}  // namespace

bool accepts_gzip(std::string_view header) {
  bool gzip_seen = false, gzip_ok = false, star_ok = false;
  while (!header.empty()) {
    const size_t comma = header.find(',');
    std::string_view item = header.substr(0, comma);
    header = comma == std::string_view::npos ? std::string_view() : header.substr(comma + 1);
    const size_t semi = item.find(';');
    const std::string_view coding = trim(item.substr(0, semi));
    double q = 1.0;
    if (semi != std::string_view::npos) {
      std::string_view params = trim(item.substr(semi + 1));
      if (params.size() > 2 && (params[0] == 'q' || params[0] == 'Q') && params[1] == '=') {
        try {
          q = std::stod(std::string(params.substr(2)));
        } catch (const std::exception&) {
          q = 0.0;
        }
      }
    }
    if (iequals(coding, "gzip") || iequals(coding, "x-gzip")) {
      gzip_seen = true;
      gzip_ok = q > 0.0;
    } else if (coding == "*") {
      star_ok = q > 0.0;
    }
  }
  return gzip_seen ? gzip_ok : star_ok;
}

std::string gzip(std::string_view data, int level) {
  z_stream z{};
  if (deflateInit2(&z, level, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw std::runtime_error("deflateInit2 failed");
  // The answer grows as deflate writes it, through a small buffer: a deflateBound-sized string
  // would be resident in full (zero-filled) beside the answer it compresses, while JSON answers
  // compress to a third or less.
  std::string out;
  out.reserve(data.size() / 4 + 64);
  char chunk[64 * 1024];
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  int rc = Z_OK;
  size_t offered = 0;
  while (rc != Z_STREAM_END) {
    if (z.avail_in == 0 && offered < data.size()) {
      // avail_in is 32-bit: feed at most 1 GiB at a time.
      const size_t n = std::min<size_t>(data.size() - offered, size_t{1} << 30);
      z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data() + offered));
      z.avail_in = static_cast<uInt>(n);
      offered += n;
    }
    z.next_out = reinterpret_cast<Bytef*>(chunk);
    z.avail_out = sizeof chunk;
    rc = deflate(&z, offered == data.size() ? Z_FINISH : Z_NO_FLUSH);
    if (rc != Z_OK && rc != Z_STREAM_END && rc != Z_BUF_ERROR) break;
    out.append(chunk, sizeof chunk - z.avail_out);
  }
  deflateEnd(&z);
  if (rc != Z_STREAM_END) throw std::runtime_error("deflate failed");
  return out;
}

}  // namespace lightcast::server
