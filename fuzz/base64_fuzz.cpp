// base64 (api/base64.h): the input decoded as text, by the AVX2 and the scalar decoder (the same
// bytes or the same error), into a buffer of exactly base64_decoded_size bytes (ASan sees any
// write past it); and the input's bytes encoded and decoded back to themselves.
#include <cstring>
#include <vector>

#include "api/base64.h"
#include "fuzz/fuzz_common.h"

using namespace lightcast;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text = fuzz::as_text(data, size);

  const std::optional<size_t> decoded_size = api::base64_decoded_size(text);
  if (decoded_size) {
    // Exactly that size: ASan sees a byte written past it.
    std::vector<uint8_t> fast(*decoded_size), slow(*decoded_size);
    const auto e1 = api::base64_decode(text, fast.data());
    const auto e2 = api::base64_decode_scalar(text, slow.data());
    if (e1.has_value() != e2.has_value()) fuzz::fail("the decoders disagree on an error");
    if (e1) {
      if (e1->offset != e2->offset || e1->message != e2->message)
        fuzz::fail("the decoders report different errors: " + e1->message + " / " + e2->message);
      if (e1->offset > size) fuzz::fail("an error past the end");
      if (e1->message.empty()) fuzz::fail("an error without a message");
    } else {
      if (fast != slow) fuzz::fail("the decoders decode differently");
      // Encoded again and decoded, the same bytes (the text itself may differ only in padding
      // bits, which decoding ignores).
      const std::string again = api::base64_encode(fast.data(), fast.size());
      if (again.size() != size) fuzz::fail("re-encoded to another length");
      std::vector<uint8_t> back;
      if (api::base64_decode(again, back) || back != fast) fuzz::fail("re-encoding round trip");
    }
    std::vector<uint8_t> convenience;
    const auto e3 = api::base64_decode(text, convenience);
    if (e3.has_value() != e1.has_value() || (!e3 && convenience != fast))
      fuzz::fail("the vector decoder differs");
  } else {
    std::vector<uint8_t> out;
    if (!api::base64_decode(text, out)) fuzz::fail("a text of no decoded size decoded");
  }

  // Any bytes: encoded, then decoded back to themselves.
  const std::string encoded = api::base64_encode(data, size);
  if (encoded.size() != (size + 2) / 3 * 4) fuzz::fail("encoded to the wrong length");
  std::string polled;
  api::base64_encode_append_polled(data, size, polled);
  if (polled != encoded) fuzz::fail("the polled encoder differs");
  std::vector<uint8_t> decoded;
  if (const auto e = api::base64_decode(encoded, decoded))
    fuzz::fail("the encoder's output does not decode: " + e->message);
  if (decoded.size() != size || (size > 0 && std::memcmp(decoded.data(), data, size) != 0))
    fuzz::fail("encode/decode round trip");
  return 0;
}
