// base64: RFC 4648 test vectors, float32 buffers encoded by hand (Python's base64 module as the
// independent reference), round trips across the decoder's block and tail paths, and errors.
#include "api/base64.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace lightcast::api {
namespace {

std::string decode_ok(std::string_view text) {
  std::vector<uint8_t> out;
  const auto error = base64_decode(text, out);
  EXPECT_FALSE(error) << text << ": " << (error ? error->message : "");
  return std::string(out.begin(), out.end());
}

Base64Error decode_error(std::string_view text) {
  std::vector<uint8_t> out;
  const auto error = base64_decode(text, out);
  EXPECT_TRUE(error) << text;
  return error.value_or(Base64Error{});
}

// RFC 4648 section 10.
TEST(Base64, Rfc4648VectorsEncode) {
  EXPECT_EQ(base64_encode(std::string_view("")), "");
  EXPECT_EQ(base64_encode(std::string_view("f")), "Zg==");
  EXPECT_EQ(base64_encode(std::string_view("fo")), "Zm8=");
  EXPECT_EQ(base64_encode(std::string_view("foo")), "Zm9v");
  EXPECT_EQ(base64_encode(std::string_view("foob")), "Zm9vYg==");
  EXPECT_EQ(base64_encode(std::string_view("fooba")), "Zm9vYmE=");
  EXPECT_EQ(base64_encode(std::string_view("foobar")), "Zm9vYmFy");
}

TEST(Base64, Rfc4648VectorsDecode) {
  EXPECT_EQ(decode_ok(""), "");
  EXPECT_EQ(decode_ok("Zg=="), "f");
  EXPECT_EQ(decode_ok("Zm8="), "fo");
  EXPECT_EQ(decode_ok("Zm9v"), "foo");
  EXPECT_EQ(decode_ok("Zm9vYg=="), "foob");
  EXPECT_EQ(decode_ok("Zm9vYmE="), "fooba");
  EXPECT_EQ(decode_ok("Zm9vYmFy"), "foobar");
}

TEST(Base64, DecodedSize) {
  EXPECT_EQ(base64_decoded_size(""), 0u);
  EXPECT_EQ(base64_decoded_size("Zg=="), 1u);
  EXPECT_EQ(base64_decoded_size("Zm8="), 2u);
  EXPECT_EQ(base64_decoded_size("Zm9vYmFy"), 6u);
  EXPECT_FALSE(base64_decoded_size("Zm9"));
  EXPECT_FALSE(base64_decoded_size("Zm9vY"));
}

TEST(Base64, Float32LittleEndian) {
  // 1.0f = 0x3F800000, -2.0f = 0xC0000000, stored low byte first.
  const float values[3] = {1.0f, 0.0f, -2.0f};
  EXPECT_EQ(base64_encode(values, sizeof values), "AACAPwAAAAAAAADA");
  float back[3];
  ASSERT_FALSE(base64_decode("AACAPwAAAAAAAADA", reinterpret_cast<uint8_t*>(back)));
  EXPECT_EQ(back[0], 1.0f);
  EXPECT_EQ(back[1], 0.0f);
  EXPECT_EQ(back[2], -2.0f);
}

TEST(Base64, AllByteValues) {
  std::string bytes(256, '\0');
  for (int i = 0; i < 256; ++i) bytes[i] = static_cast<char>(i);
  const std::string text = base64_encode(std::string_view(bytes));
  EXPECT_EQ(text.size(), 344u);  // ceil(256 / 3) * 4
  EXPECT_EQ(text.substr(0, 40), "AAECAwQFBgcICQoLDA0ODxAREhMUFRYXGBkaGxwd");
  EXPECT_EQ(text.substr(text.size() - 8), "/P3+/w==");  // fc fd fe ff -> "/P3+" "/w=="
  EXPECT_EQ(decode_ok(text), bytes);
}

// Every length from 0 to 200 crosses the 16-character block loop, the quad loop and each tail.
TEST(Base64, RoundTripEveryShortLength) {
  std::mt19937 rng(42);
  for (size_t n = 0; n <= 200; ++n) {
    std::string bytes(n, '\0');
    for (char& c : bytes) c = static_cast<char>(rng());
    const std::string text = base64_encode(std::string_view(bytes));
    ASSERT_EQ(text.size(), (n + 2) / 3 * 4);
    ASSERT_EQ(decode_ok(text), bytes) << n;
  }
}

TEST(Base64, RoundTripLarge) {
  std::mt19937 rng(7);
  std::vector<uint32_t> words(1 << 18);
  for (auto& w : words) w = rng();
  const std::string text = base64_encode(words.data(), words.size() * 4);
  std::vector<uint32_t> back(words.size());
  ASSERT_FALSE(base64_decode(text, reinterpret_cast<uint8_t*>(back.data())));
  EXPECT_EQ(back, words);
}

// The decoder's fast path (AVX2 where the CPU has it) and the portable one agree everywhere.
TEST(Base64, FastAndPortableDecodersAgree) {
  std::mt19937 rng(11);
  for (size_t n : {0u, 3u, 47u, 48u, 96u, 1000u, 4095u, 65536u, 1000003u}) {
    std::string bytes(n, '\0');
    for (char& c : bytes) c = static_cast<char>(rng());
    const std::string text = base64_encode(std::string_view(bytes));
    std::string fast(n, '\0'), portable(n, '\0');
    ASSERT_FALSE(base64_decode(text, reinterpret_cast<uint8_t*>(fast.data())));
    ASSERT_FALSE(base64_decode_scalar(text, reinterpret_cast<uint8_t*>(portable.data())));
    EXPECT_EQ(fast, bytes) << n;
    EXPECT_EQ(portable, bytes) << n;
  }
}

// Every byte value, placed deep inside a long text (where the vector loop runs): accepted with
// its RFC 4648 value exactly when it is one of the 64 characters, else reported at its offset.
TEST(Base64, EveryByteValueInsideALongText) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  for (int c = 0; c < 256; ++c) {
    std::string text(4096, 'A');        // 'A' is 0: all bytes zero but the probed one
    text[1000] = static_cast<char>(c);  // first character of quad 250 -> top 6 bits of byte 750
    std::vector<uint8_t> out(3072);
    const auto value = alphabet.find(static_cast<char>(c));
    for (bool fast : {true, false}) {
      const auto error =
          fast ? base64_decode(text, out.data()) : base64_decode_scalar(text, out.data());
      if (value == std::string::npos) {
        ASSERT_TRUE(error) << c;
        EXPECT_EQ(error->offset, 1000u) << c;
      } else {
        ASSERT_FALSE(error) << c;
        EXPECT_EQ(out[750], value << 2) << c;
        EXPECT_EQ(out[749], 0) << c;
        EXPECT_EQ(out[751], 0) << c;
      }
    }
  }
}

TEST(Base64, ErrorsInsideALongText) {
  for (size_t at : {0u, 5u, 31u, 32u, 500u, 4000u, 4090u}) {
    std::string text(4096, 'Q');
    text[at] = '=';
    const Base64Error e = decode_error(text);
    EXPECT_EQ(e.offset, at);
    EXPECT_NE(e.message.find("'='"), std::string::npos);
  }
}

TEST(Base64, EncodeAppends) {
  std::string out = "x:";
  base64_encode_append("foo", 3, out);
  EXPECT_EQ(out, "x:Zm9v");
}

TEST(Base64, LengthNotMultipleOfFour) {
  EXPECT_NE(decode_error("Zm9").message.find("multiple of 4"), std::string::npos);
  EXPECT_NE(decode_error("Zm9vYmF").message.find("multiple of 4"), std::string::npos);
}

TEST(Base64, BadCharacterOffsets) {
  EXPECT_EQ(decode_error("Zm*v").offset, 2u);
  EXPECT_EQ(decode_error("Zm9v Zm9vAAA").offset, 4u);  // whitespace is not base64
  EXPECT_EQ(decode_error("Zm9-").offset, 3u);          // base64url's '-' is not standard base64
  EXPECT_EQ(decode_error("Zm9_").offset, 3u);
  // Inside the 16-character block loop: the block is redone quad by quad to find it.
  std::string long_text(64, 'A');
  long_text[37] = '!';
  const Base64Error e = decode_error(long_text);
  EXPECT_EQ(e.offset, 37u);
  EXPECT_NE(e.message.find("'!'"), std::string::npos);
  // A non-ASCII byte is shown as hex.
  EXPECT_NE(decode_error("Zm9\xC3").message.find("0xc3"), std::string::npos);
}

TEST(Base64, MisplacedPadding) {
  EXPECT_EQ(decode_error("Zg==Zm9v").offset, 2u);  // padding before the end
  EXPECT_EQ(decode_error("Z===").offset, 1u);
  EXPECT_EQ(decode_error("====").offset, 0u);
  EXPECT_EQ(decode_error("Zm=v").offset, 2u);
  EXPECT_NE(decode_error("Z===").message.find("'='"), std::string::npos);
}

}  // namespace
}  // namespace lightcast::api
