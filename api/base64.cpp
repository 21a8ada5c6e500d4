#include "api/base64.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>

#include "core/cancellation.h"

#if defined(__x86_64__)
#include <immintrin.h>
#endif

// The tables are laid out for little-endian words (and the wire's float32 buffers are
// little-endian, read in place by the scene parser).
static_assert(std::endian::native == std::endian::little, "lightcast assumes a little-endian host");

namespace lightcast::api {
namespace {

constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
constexpr uint32_t kBad = 0x01000000;  // above the 24 data bits: one OR of four lookups flags any

// kDecode[k][c]: the 6 bits of character c placed where the k-th character of a quad goes in the
// three output bytes, read as a little-endian 24-bit word (byte 0 = bits 0..7). So a quad decodes
// with four lookups and three ORs, and writes with one 4-byte store.
constexpr std::array<std::array<uint32_t, 256>, 4> make_decode_tables() {
  std::array<std::array<uint32_t, 256>, 4> t{};
  for (auto& table : t) table.fill(kBad);
  for (uint32_t v = 0; v < 64; ++v) {
    const auto c = static_cast<unsigned char>(kAlphabet[v]);
    // 24-bit group g = v0<<18 | v1<<12 | v2<<6 | v3; output bytes g>>16, g>>8, g.
    t[0][c] = (v << 2);                              // byte 0 bits 7..2
    t[1][c] = (v >> 4) | ((v & 0x0F) << 12);         // byte 0 bits 1..0, byte 1 bits 7..4
    t[2][c] = ((v >> 2) << 8) | ((v & 0x03) << 22);  // byte 1 bits 3..0, byte 2 bits 7..6
    t[3][c] = v << 16;                               // byte 2 bits 5..0
  }
  return t;
}
constexpr auto kDecode = make_decode_tables();

// Two output characters for every 12-bit value: an encoded triple is two lookups.
// Stored little-endian: the first character is the low byte.
constexpr std::array<uint16_t, 4096> make_encode_table() {
  std::array<uint16_t, 4096> t{};
  for (int i = 0; i < 4096; ++i) {
    t[i] = static_cast<uint16_t>(static_cast<unsigned char>(kAlphabet[i >> 6]) |
                                 static_cast<unsigned char>(kAlphabet[i & 63]) << 8);
  }
  return t;
}
constexpr auto kEncode = make_encode_table();

inline uint32_t decode_quad(const unsigned char* p) {
  return kDecode[0][p[0]] | kDecode[1][p[1]] | kDecode[2][p[2]] | kDecode[3][p[3]];
}

// Where the first invalid character of a quad is, for the error message (slow path only).
Base64Error bad_quad(std::string_view text, size_t quad_start) {
  for (size_t i = quad_start; i < quad_start + 4 && i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (kDecode[0][c] == kBad) {
      std::string shown;
      if (c == '=') {
        return {i, "misplaced '=' padding at offset " + std::to_string(i)};
      }
      if (c >= 0x20 && c < 0x7F) {
        shown = std::string("'") + static_cast<char>(c) + "'";
      } else {
        static constexpr char kHex[] = "0123456789abcdef";
        shown = std::string("byte 0x") + kHex[c >> 4] + kHex[c & 15];
      }
      return {i, "invalid base64 character " + shown + " at offset " + std::to_string(i)};
    }
  }
  return {quad_start, "invalid base64 at offset " + std::to_string(quad_start)};
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define LIGHTCAST_BASE64_AVX2 1

// 32 characters -> 24 bytes per step with AVX2 (W. Mula and D. Lemire, "Faster Base64 Encoding
// and Decoding Using AVX2 Instructions", ACM TWEB 2018): classify by nibble lookups, translate
// by a per-class offset, pack 4 x 6 bits with two multiply-adds. Three to four times the scalar
// loop. Stops before a block with anything but the 64 alphabet characters ('=' included), and
// leaves the last 16 characters, so that the scalar code does the tail and every error report.
// Each step stores 32 bytes for 24: the 16 characters left keep that inside `out`.
__attribute__((target("avx2"))) size_t decode_avx2(const unsigned char* in, size_t size,
                                                   uint8_t* out) {
  // Bit k of lut_hi[hi nibble] is the character class; lut_lo[lo nibble] has the bits of the
  // classes in which that low nibble is NOT a base64 character (bit 4: any byte >= 0x80 or < 0x20).
  const __m256i lut_lo =
      _mm256_setr_epi8(0x15, 0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x13, 0x1A, 0x1B,
                       0x1B, 0x1B, 0x1A, 0x15, 0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x11,
                       0x13, 0x1A, 0x1B, 0x1B, 0x1B, 0x1A);
  const __m256i lut_hi =
      _mm256_setr_epi8(0x10, 0x10, 0x01, 0x02, 0x04, 0x08, 0x04, 0x08, 0x10, 0x10, 0x10, 0x10, 0x10,
                       0x10, 0x10, 0x10, 0x10, 0x10, 0x01, 0x02, 0x04, 0x08, 0x04, 0x08, 0x10, 0x10,
                       0x10, 0x10, 0x10, 0x10, 0x10, 0x10);
  // Offset from character to value by class: '/' (63) is class 1, '+' (62) class 2, digits 3,
  // A-O 4, P-Z 5, a-o 6, p-z 7.
  const __m256i lut_roll =
      _mm256_setr_epi8(0, 16, 19, 4, -65, -65, -71, -71, 0, 0, 0, 0, 0, 0, 0, 0, 0, 16, 19, 4, -65,
                       -65, -71, -71, 0, 0, 0, 0, 0, 0, 0, 0);
  const __m256i mask_2f = _mm256_set1_epi8(0x2F);  // '/', and a nibble mask (pshufb ignores bit 5)
  const __m256i pack_pairs = _mm256_set1_epi32(0x01400140);  // a<<6 | b, c<<6 | d
  const __m256i pack_quads = _mm256_set1_epi32(0x00011000);  // ab<<12 | cd
  const __m256i order = _mm256_setr_epi8(2, 1, 0, 6, 5, 4, 10, 9, 8, 14, 13, 12, -1, -1, -1, -1, 2,
                                         1, 0, 6, 5, 4, 10, 9, 8, 14, 13, 12, -1, -1, -1, -1);
  const __m256i join = _mm256_setr_epi32(0, 1, 2, 4, 5, 6, -1, -1);
  size_t done = 0;
  for (; done + 48 <= size; done += 32, out += 24) {
    const __m256i chars = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(in + done));
    const __m256i hi_nibbles = _mm256_and_si256(_mm256_srli_epi32(chars, 4), mask_2f);
    const __m256i lo_nibbles = _mm256_and_si256(chars, mask_2f);
    const __m256i lo = _mm256_shuffle_epi8(lut_lo, lo_nibbles);
    const __m256i hi = _mm256_shuffle_epi8(lut_hi, hi_nibbles);
    if (!_mm256_testz_si256(lo, hi)) break;
    const __m256i is_slash = _mm256_cmpeq_epi8(chars, mask_2f);
    const __m256i roll = _mm256_shuffle_epi8(lut_roll, _mm256_add_epi8(is_slash, hi_nibbles));
    const __m256i values = _mm256_add_epi8(chars, roll);
    const __m256i pairs = _mm256_maddubs_epi16(values, pack_pairs);
    const __m256i quads = _mm256_madd_epi16(pairs, pack_quads);
    const __m256i bytes = _mm256_permutevar8x32_epi32(_mm256_shuffle_epi8(quads, order), join);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out), bytes);
  }
  return done;
}

bool has_avx2() {
  static const bool yes = __builtin_cpu_supports("avx2");
  return yes;
}
#endif

}  // namespace

std::optional<size_t> base64_decoded_size(std::string_view text) {
  if (text.size() % 4 != 0) return std::nullopt;
  if (text.empty()) return size_t{0};
  size_t pad = 0;
  if (text.back() == '=') pad = text[text.size() - 2] == '=' ? 2 : 1;
  return text.size() / 4 * 3 - pad;
}

namespace {

std::optional<Base64Error> decode(std::string_view text, uint8_t* out, bool simd) {
  if (text.size() % 4 != 0) {
    return Base64Error{text.size(), "base64 length " + std::to_string(text.size()) +
                                        " is not a multiple of 4 (padding with '=' is required)"};
  }
  if (text.empty()) return std::nullopt;
  const auto* in = reinterpret_cast<const unsigned char*>(text.data());
  const size_t quads = text.size() / 4;

  // Every quad but the last cannot hold padding, and has a successor, so its 4-byte store may
  // spill one byte into the next quad's output, which that quad overwrites.
  size_t q = 0;
  uint8_t* o = out;
#ifdef LIGHTCAST_BASE64_AVX2
  if (simd && has_avx2()) {
    const size_t done = decode_avx2(in, text.size(), out);  // a multiple of 32 characters
    q = done / 4;
    in += done;
    o += done / 4 * 3;
  }
#endif
  // Blocks of 4 quads: one error test per 16 characters keeps the loop branch-light.
  for (; q + 5 <= quads; q += 4, in += 16, o += 12) {
    const uint32_t a = decode_quad(in), b = decode_quad(in + 4), c = decode_quad(in + 8),
                   d = decode_quad(in + 12);
    if ((a | b | c | d) & kBad) break;  // redone quad by quad below to find the culprit
    std::memcpy(o, &a, 4);
    std::memcpy(o + 3, &b, 4);
    std::memcpy(o + 6, &c, 4);
    std::memcpy(o + 9, &d, 4);
  }
  for (; q + 1 < quads; ++q, in += 4, o += 3) {
    const uint32_t w = decode_quad(in);
    if (w & kBad) return bad_quad(text, q * 4);
    std::memcpy(o, &w, 4);
  }

  // The last quad: "xxxx", "xxx=" or "xx==".
  const size_t last = q * 4;
  size_t pad = 0;
  if (in[3] == '=') pad = in[2] == '=' ? 2 : 1;
  unsigned char tail[4] = {in[0], in[1], in[2], in[3]};
  for (size_t i = 4 - pad; i < 4; ++i) tail[i] = 'A';  // zero bits in place of padding
  const uint32_t w = decode_quad(tail);
  if (w & kBad) return bad_quad(text, last);
  const uint8_t bytes[3] = {static_cast<uint8_t>(w), static_cast<uint8_t>(w >> 8),
                            static_cast<uint8_t>(w >> 16)};
  std::memcpy(o, bytes, 3 - pad);
  return std::nullopt;
}

}  // namespace

std::optional<Base64Error> base64_decode(std::string_view text, uint8_t* out) {
  return decode(text, out, true);
}

std::optional<Base64Error> base64_decode_scalar(std::string_view text, uint8_t* out) {
  return decode(text, out, false);
}

std::optional<Base64Error> base64_decode(std::string_view text, std::vector<uint8_t>& out) {
  const auto size = base64_decoded_size(text);
  if (!size) return base64_decode(text, static_cast<uint8_t*>(nullptr));  // reports the length
  out.resize(*size);
  auto error = base64_decode(text, out.data());
  if (error) out.clear();
  return error;
}

void base64_encode_append(const void* data, size_t size, std::string& out) {
  const auto* in = static_cast<const uint8_t*>(data);
  const size_t start = out.size();
  out.resize(start + (size + 2) / 3 * 4);
  char* o = out.data() + start;
  size_t i = 0;
  for (; i + 3 <= size; i += 3, o += 4) {
    const uint32_t g = uint32_t{in[i]} << 16 | uint32_t{in[i + 1]} << 8 | in[i + 2];
    std::memcpy(o, &kEncode[g >> 12], 2);
    std::memcpy(o + 2, &kEncode[g & 0xFFF], 2);
  }
  if (const size_t rest = size - i; rest > 0) {
    const uint32_t g = uint32_t{in[i]} << 16 | (rest == 2 ? uint32_t{in[i + 1]} << 8 : 0);
    o[0] = kAlphabet[g >> 18];
    o[1] = kAlphabet[(g >> 12) & 63];
    o[2] = rest == 2 ? kAlphabet[(g >> 6) & 63] : '=';
    o[3] = '=';
  }
}

void base64_encode_append_polled(const void* data, size_t size, std::string& out) {
  // A multiple of 3 bytes: the pieces' encodings join without padding in between.
  constexpr size_t kPiece = size_t{3} << 20;
  const auto* in = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < size; i += kPiece) {
    throw_if_cancelled();
    base64_encode_append(in + i, std::min(kPiece, size - i), out);
  }
}

std::string base64_encode(const void* data, size_t size) {
  std::string out;
  base64_encode_append(data, size, out);
  return out;
}

bool looks_like_base64(std::string_view s) {
  if (s.empty() || s.size() % 4 != 0) return false;
  for (size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    const bool alphabet = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') ||
                          (c >= '0' && c <= '9') || c == '+' || c == '/';
    if (!alphabet && !(c == '=' && i + 2 >= s.size())) return false;
  }
  return true;
}

}  // namespace lightcast::api
