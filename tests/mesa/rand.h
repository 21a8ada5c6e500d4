// Random numbers for the randomised conformance tests: a thin layer over std::mt19937, so that a
// seed gives the same scenes on every machine with the same compiler (the distributions are
// libstdc++'s). Not across compilers: several draws in one expression (a constructor's
// arguments, both operands of a product) are evaluated in an unspecified order, which GCC and
// clang choose differently, so the asan (clang) build tests other random scenes than Release.
#pragma once

#include <cmath>
#include <glm/glm.hpp>
#include <random>

#include "core/scene.h"

namespace lightcast::mesa {

class Rand {
 public:
  explicit Rand(unsigned seed) : own_(seed), g_(own_) {}
  explicit Rand(std::mt19937& engine) : g_(engine) {}  // draws from the caller's engine
  Rand(const Rand&) = delete;
  Rand& operator=(const Rand&) = delete;

  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(g_); }
  float uniformf(double a, double b) { return static_cast<float>(uniform(a, b)); }
  int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(g_); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  // An exponent (shininess, spot exponent) in [a, b]: half the time a whole number, which the
  // lighting kernel raises by square-and-multiply, otherwise through exp2(s log2 x).
  float exponentf(double a, double b) {
    const float s = uniformf(a, b);
    return chance(0.5) ? std::round(s) : s;
  }
  // A uniformly distributed unit vector, in float or in double.
  glm::vec3 unit() { return unit_of<float>(); }
  glm::dvec3 unit_d() { return unit_of<double>(); }
  glm::vec3 in_box(double h) {
    return glm::vec3(uniformf(-h, h), uniformf(-h, h), uniformf(-h, h));
  }
  // RGB in [lo, hi], alpha in [alpha_lo, 1].
  Color color(double lo, double hi, double alpha_lo) {
    return Color(uniformf(lo, hi), uniformf(lo, hi), uniformf(lo, hi), uniformf(alpha_lo, 1.0));
  }

 private:
  template <class T>
  glm::vec<3, T> unit_of() {
    std::normal_distribution<T> n;
    for (;;) {
      const glm::vec<3, T> v(n(g_), n(g_), n(g_));
      if (glm::length(v) > T(1e-3)) return glm::normalize(v);
    }
  }

  std::mt19937 own_;
  std::mt19937& g_;
};

}  // namespace lightcast::mesa
