#include "api/apng_writer.h"

#include <zlib.h>

#include <cstdint>
#include <stdexcept>
#include <string_view>

namespace lightcast::api {
namespace {

constexpr std::string_view kSignature("\x89PNG\r\n\x1a\n", 8);

void put_u32(std::string& out, uint32_t v) {
  const char b[4] = {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
  out.append(b, 4);
}
void put_u16(std::string& out, uint16_t v) {
  const char b[2] = {char(v >> 8), char(v)};
  out.append(b, 2);
}
uint32_t get_u32(std::string_view s, size_t at) {
  return uint32_t(uint8_t(s[at])) << 24 | uint32_t(uint8_t(s[at + 1])) << 16 |
         uint32_t(uint8_t(s[at + 2])) << 8 | uint32_t(uint8_t(s[at + 3]));
}

// type + data, with its length before and CRC after.
void put_chunk(std::string& out, std::string_view type, std::string_view data) {
  put_u32(out, uint32_t(data.size()));
  uLong crc = crc32(0, reinterpret_cast<const Bytef*>(type.data()), uInt(type.size()));
  crc = crc32(crc, reinterpret_cast<const Bytef*>(data.data()), uInt(data.size()));
  out.append(type);
  out.append(data);
  put_u32(out, uint32_t(crc));
}

struct Chunk {
  std::string_view type, data;
};

// A PNG's chunks (its CRCs are write_png's, not checked again).
std::vector<Chunk> chunks_of(std::string_view png) {
  if (png.substr(0, 8) != kSignature) throw std::runtime_error("apng: a frame is not a PNG");
  std::vector<Chunk> chunks;
  size_t at = 8;
  while (at + 12 <= png.size()) {
    const size_t length = get_u32(png, at);
    if (length > png.size() - at - 12) throw std::runtime_error("apng: a frame's chunk is cut");
    chunks.push_back({png.substr(at + 4, 4), png.substr(at + 8, length)});
    at += 12 + length;
  }
  return chunks;
}

}  // namespace

std::string write_apng(const std::vector<std::string>& frames, int delay_ms, int loops) {
  if (frames.empty()) throw std::runtime_error("apng: no frames");
  std::vector<std::vector<Chunk>> parsed;
  parsed.reserve(frames.size());
  size_t total = 8 + 25 + 20 + 12;
  for (const std::string& f : frames) {
    parsed.push_back(chunks_of(f));
    if (parsed.back().empty() || parsed.back()[0].type != "IHDR" ||
        parsed.back()[0].data != parsed[0][0].data)
      throw std::runtime_error("apng: the frames differ in size or depth");
    total += f.size() + 38;
  }
  const std::string_view ihdr = parsed[0][0].data;
  std::string out;
  out.reserve(total + 16 * frames.size());
  out.append(kSignature);
  put_chunk(out, "IHDR", ihdr);
  std::string actl;
  put_u32(actl, uint32_t(frames.size()));
  put_u32(actl, uint32_t(loops));
  put_chunk(out, "acTL", actl);
  uint32_t sequence = 0;  // fcTL and fdAT share one sequence
  for (size_t k = 0; k < parsed.size(); ++k) {
    std::string fctl;
    put_u32(fctl, sequence++);
    fctl.append(ihdr.substr(0, 8));  // width, height: the whole canvas
    put_u32(fctl, 0);                // x offset
    put_u32(fctl, 0);                // y offset
    put_u16(fctl, uint16_t(delay_ms));
    put_u16(fctl, 1000);  // delay in milliseconds
    fctl += '\0';         // APNG_DISPOSE_OP_NONE
    fctl += '\0';         // APNG_BLEND_OP_SOURCE
    put_chunk(out, "fcTL", fctl);
    for (const Chunk& c : parsed[k]) {
      if (c.type != "IDAT") continue;
      if (k == 0) {
        put_chunk(out, "IDAT", c.data);
        continue;
      }
      std::string fdat;
      fdat.reserve(4 + c.data.size());
      put_u32(fdat, sequence++);
      fdat.append(c.data);
      put_chunk(out, "fdAT", fdat);
    }
  }
  put_chunk(out, "IEND", "");
  return out;
}

}  // namespace lightcast::api
