// Standard base64 (RFC 4648 section 4: alphabet A-Z a-z 0-9 + /, '=' padding, no line breaks),
// the form of a browser's btoa() and of the *_b64 mesh fields. Decoding runs at about 12 GB/s
// with AVX2 and 3 GB/s table-driven without, encoding at about 1.2 GB/s (bench/parse_bench), so
// that a 16 MB buffer costs a millisecond or a few.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace lightcast::api {

struct Base64Error {
  size_t offset = 0;  // index in the input of the first offending character
  std::string message;
};

// Bytes that decoding `text` yields, or nullopt when its length is not a multiple of 4 or its
// padding is malformed (the characters themselves are checked by base64_decode).
std::optional<size_t> base64_decoded_size(std::string_view text);

// Decodes `text` into `out`, which must hold base64_decoded_size(text) bytes. Returns the error
// (bad character, misplaced '=', bad length) or nullopt. Padding bits that are not zero are
// accepted, as most decoders do.
std::optional<Base64Error> base64_decode(std::string_view text, uint8_t* out);

// Whether inline file data is base64: made only of the base64 alphabet ('=' padding, no line
// breaks); anything else is the file's text. A text model file always has spaces or line ends,
// which base64 never has, so the two cannot be confused.
bool looks_like_base64(std::string_view s);

// The portable table-driven decoder alone; base64_decode uses it for what AVX2 (where the CPU
// has it) does not do: the tail, and the exact place of an error. Exposed for tests.
std::optional<Base64Error> base64_decode_scalar(std::string_view text, uint8_t* out);

// Convenience: decodes into a new byte vector.
std::optional<Base64Error> base64_decode(std::string_view text, std::vector<uint8_t>& out);

// Appends the base64 of `size` bytes at `data` to `out`, padded.
void base64_encode_append(const void* data, size_t size, std::string& out);
std::string base64_encode(const void* data, size_t size);
// base64_encode_append in pieces of a few MB, checking for cancellation (core/cancellation.h)
// between them: the same bytes, for answers of hundreds of MB.
void base64_encode_append_polled(const void* data, size_t size, std::string& out);
inline std::string base64_encode(std::string_view bytes) {
  return base64_encode(bytes.data(), bytes.size());
}

}  // namespace lightcast::api
