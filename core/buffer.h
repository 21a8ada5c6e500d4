// A vector whose resize() leaves new elements of trivial types uninitialised: for large outputs
// that are written in full right after they are sized. std::vector<float>::resize zero-fills
// first, and for the per-vertex outputs that fill was a quarter of the whole per-vertex path
// (bench/mesa_lighting_bench, lightcast/shade_vertices).
#pragma once

#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

namespace lightcast {

template <class T>
struct DefaultInitAllocator : std::allocator<T> {
  using value_type = T;
  template <class U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  DefaultInitAllocator() = default;
  template <class U>
  DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}

  // Default-initialisation (nothing for float), not value-initialisation (zero).
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

template <class T>
using Buffer = std::vector<T, DefaultInitAllocator<T>>;

}  // namespace lightcast
