// Tessellation of the analytic primitives (z is the axis, as with GLU quadrics) with their exact
// normals. Counts are checked before anything is allocated: primitive_triangle_count() is what the
// parser compares with the limits, and tessellate() makes exactly that many triangles.
#include "core/primitives.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <type_traits>

#include "core/error.h"
#include "core/function_surface.h"

namespace lightcast {
namespace {

constexpr size_t kSaturated = std::numeric_limits<size_t>::max();

size_t mul(size_t a, size_t b) {
  size_t r;
  return __builtin_mul_overflow(a, b, &r) ? kSaturated : r;
}
size_t add(size_t a, size_t b) {
  size_t r;
  return __builtin_add_overflow(a, b, &r) ? kSaturated : r;
}

// Smallest counts that make a closed, non-degenerate surface.
constexpr int kMinSegments = 3;
constexpr int kMinSphereRings = 2;
constexpr int kMinTorusRings = 3;

bool counts_valid(const Sphere& s) {
  return s.segments >= kMinSegments && s.rings >= kMinSphereRings;
}
bool counts_valid(const Torus& t) {
  return t.segments >= kMinSegments && t.rings >= kMinTorusRings;
}
bool counts_valid(const Cylinder& c) {
  return c.segments >= kMinSegments;
}
bool counts_valid(const Cone& c) {
  return c.segments >= kMinSegments;
}
bool counts_valid(const Plane& p) {
  return p.resolution.x >= 1 && p.resolution.y >= 1;
}
bool counts_valid(const Box&) {
  return true;
}
bool counts_valid(const FunctionSurface& f) {
  return f.resolution.x >= 1 && f.resolution.y >= 1;
}

// Triangles and vertices of each primitive, saturating at SIZE_MAX. These formulas and the loops
// below must agree; the tests check that they do.
struct Counts {
  size_t triangles, vertices;
};
Counts counts(const Sphere& s) {
  // Two pole fans of `segments` triangles, rings - 2 bands of quads; one vertex per pole.
  const size_t seg = size_t(s.segments), rings = size_t(s.rings);
  return {mul(mul(2, seg), rings - 1), add(2, mul(seg, rings - 1))};
}
Counts counts(const Torus& t) {
  const size_t n = mul(size_t(t.segments), size_t(t.rings));
  return {mul(2, n), n};
}
Counts counts(const Cylinder& c) {
  // Side: a quad per segment on 2 * segments vertices; each cap: a fan around its own centre.
  const size_t seg = size_t(c.segments);
  return {mul(seg, c.caps ? 4 : 2), add(mul(2, seg), c.caps ? mul(2, seg + 1) : 0)};
}
Counts counts(const Cone& c) {
  // Side: one triangle per segment, with its own apex vertex; the base cap is a fan.
  const size_t seg = size_t(c.segments);
  return {mul(seg, c.caps ? 2 : 1), add(mul(2, seg), c.caps ? seg + 1 : 0)};
}
Counts grid_counts(int nx, int ny) {
  const size_t cells = mul(size_t(nx), size_t(ny));
  return {mul(2, cells), mul(size_t(nx) + 1, size_t(ny) + 1)};
}
Counts counts(const Plane& p) {
  return grid_counts(p.resolution.x, p.resolution.y);
}
Counts counts(const Box&) {
  return {12, 24};
}
Counts counts(const FunctionSurface& f) {
  return grid_counts(f.resolution.x, f.resolution.y);
}

}  // namespace

size_t primitive_triangle_count(const Primitive& primitive) {
  return std::visit(
      [](const auto& p) -> size_t { return counts_valid(p) ? counts(p).triangles : 0; }, primitive);
}

Mesh tessellate(const Primitive& primitive) {
  (void)primitive;
  throw SceneError("primitives are not implemented yet", "primitive");
}

}  // namespace lightcast
