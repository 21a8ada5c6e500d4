// Size arithmetic that saturates at SIZE_MAX instead of wrapping: costs and counts computed from
// untrusted request fields stay an upper bound, which a limit check then refuses.
#pragma once

#include <cstddef>
#include <limits>

namespace lightcast {

inline constexpr size_t kSaturated = std::numeric_limits<size_t>::max();

constexpr size_t saturating_mul(size_t a, size_t b) {
  size_t r;
  return __builtin_mul_overflow(a, b, &r) ? kSaturated : r;
}

constexpr size_t saturating_add(size_t a, size_t b) {
  size_t r;
  return __builtin_add_overflow(a, b, &r) ? kSaturated : r;
}

// a + b + ..., saturating.
template <class... T>
constexpr size_t saturating_sum(size_t a, T... rest) {
  ((a = saturating_add(a, rest)), ...);
  return a;
}

}  // namespace lightcast
