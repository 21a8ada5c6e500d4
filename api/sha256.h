// SHA-256 (OpenSSL's libcrypto) over typed items, for the geometry store's ids and cache keys:
// content-addressed names shared between clients, so a hash nobody can make collide.
#pragma once

#include <openssl/evp.h>

#include <bit>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace lightcast::api {

class Sha256 {
 public:
  Sha256() : ctx_(EVP_MD_CTX_new()) {
    if (!ctx_ || EVP_DigestInit_ex(ctx_, EVP_sha256(), nullptr) != 1)
      throw std::runtime_error("SHA-256 is not available");
  }
  ~Sha256() { EVP_MD_CTX_free(ctx_); }
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  void bytes(const void* p, size_t n) { EVP_DigestUpdate(ctx_, p, n); }
  void u64(uint64_t v) {
    uint8_t b[8];
    for (int i = 0; i < 8; ++i) b[i] = uint8_t(v >> (8 * i));  // little-endian on every host
    bytes(b, 8);
  }
  // Each variable-length item is preceded by its length, so no two contents run together.
  void item(std::string_view s) {
    u64(s.size());
    bytes(s.data(), s.size());
  }
  template <class T>
  void array(const std::vector<T>& v) {
    static_assert(std::endian::native == std::endian::little && sizeof(T) == 4);  // LE 32-bit
    u64(v.size());
    bytes(v.data(), v.size() * sizeof(T));
  }
  // A trivially copyable value as it lies in memory (matrices, enums, counts).
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&v, sizeof v);
  }
  std::string hex() {
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int n = 0;
    EVP_DigestFinal_ex(ctx_, digest, &n);
    static const char* kHex = "0123456789abcdef";
    std::string out;
    for (unsigned i = 0; i < n; ++i) out += kHex[digest[i] >> 4], out += kHex[digest[i] & 15];
    return out;
  }

 private:
  EVP_MD_CTX* ctx_;
};

}  // namespace lightcast::api
