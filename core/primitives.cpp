// Tessellation of the analytic primitives (z is the axis, as with GLU quadrics) with their exact
// normals. Counts are checked before anything is allocated: primitive_triangle_count() is what the
// parser compares with the limits, and tessellate() makes exactly that many triangles.
#include "core/primitives.h"

#include <tbb/parallel_invoke.h>

#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/cancellation.h"
#include "core/error.h"
#include "core/function_surface.h"
#include "core/memory.h"
#include "core/saturating.h"

namespace lightcast {
namespace {

// Smallest counts that make a closed surface without zero-area triangles (a torus of 2 rings
// would be two coincident flat annuli).
constexpr int kMinSegments = 3;
constexpr int kMinSphereRings = 2;
constexpr int kMinTorusRings = 3;

// Why the counts of a primitive are too small for a surface, or nullopt; tessellate() refuses
// those (the parser should have already).
std::optional<SceneError> at_least(int value, int minimum, const char* field) {
  if (value >= minimum) return std::nullopt;
  return SceneError(std::string(field) + " must be at least " + std::to_string(minimum) + ", got " +
                        std::to_string(value),
                    std::string("primitive/") + field);
}
std::optional<SceneError> grid_at_least_one(glm::ivec2 resolution) {
  if (resolution.x >= 1 && resolution.y >= 1) return std::nullopt;
  return SceneError("resolution must be at least [1, 1]", "primitive/resolution");
}
struct CountError {
  std::optional<SceneError> operator()(const Sphere& s) const {
    if (auto e = at_least(s.segments, kMinSegments, "segments")) return e;
    return at_least(s.rings, kMinSphereRings, "rings");
  }
  std::optional<SceneError> operator()(const Torus& t) const {
    if (auto e = at_least(t.segments, kMinSegments, "segments")) return e;
    return at_least(t.rings, kMinTorusRings, "rings");
  }
  std::optional<SceneError> operator()(const Cylinder& c) const {
    return at_least(c.segments, kMinSegments, "segments");
  }
  std::optional<SceneError> operator()(const Cone& c) const {
    return at_least(c.segments, kMinSegments, "segments");
  }
  std::optional<SceneError> operator()(const Plane& p) const {
    return grid_at_least_one(p.resolution);
  }
  std::optional<SceneError> operator()(const Box&) const { return std::nullopt; }
  std::optional<SceneError> operator()(const FunctionSurface& f) const {
    return grid_at_least_one(f.resolution);
  }
};

// Triangles and vertices of each primitive, saturating at SIZE_MAX. These formulas and the loops
// below must agree; the tests check that they do.
struct Counts {
  size_t triangles, vertices;
};
Counts counts(const Sphere& s) {
  // Two pole fans of `segments` triangles, rings - 2 bands of quads; one vertex per pole.
  const size_t seg = size_t(s.segments), rings = size_t(s.rings);
  return {saturating_mul(saturating_mul(2, seg), rings - 1),
          saturating_add(2, saturating_mul(seg, rings - 1))};
}
Counts counts(const Torus& t) {
  const size_t n = saturating_mul(size_t(t.segments), size_t(t.rings));
  return {saturating_mul(2, n), n};
}
Counts counts(const Cylinder& c) {
  // Side: a quad per segment on 2 * segments vertices; each cap: a fan around its own centre.
  const size_t seg = size_t(c.segments);
  return {saturating_mul(seg, c.caps ? 4 : 2),
          saturating_add(saturating_mul(2, seg), c.caps ? saturating_mul(2, seg + 1) : 0)};
}
Counts counts(const Cone& c) {
  // Side: one triangle per segment, with its own apex vertex; the base cap is a fan.
  const size_t seg = size_t(c.segments);
  return {saturating_mul(seg, c.caps ? 2 : 1),
          saturating_add(saturating_mul(2, seg), c.caps ? seg + 1 : 0)};
}
Counts grid_counts(int nx, int ny) {
  const size_t cells = saturating_mul(size_t(nx), size_t(ny));
  return {saturating_mul(2, cells), saturating_mul(size_t(nx) + 1, size_t(ny) + 1)};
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

// Indices are uint32 (and UINT32_MAX means "no vertex" in ShadedMesh). The parser's limits keep
// counts far below this; the check only keeps an unchecked call from wrapping indices.
void check_indexable(Counts c) {
  if (c.triangles == kSaturated || c.vertices >= std::numeric_limits<uint32_t>::max())
    throw SceneError("primitive has too many triangles", "primitive");
}

// Collects vertices and triangles, sized up front from Counts. Every vertex and triangle is a step
// of the cancellation poll: the loops that make them are as long as the request's counts.
class MeshBuilder {
 public:
  explicit MeshBuilder(Counts c) {
    check_indexable(c);
    reserve_huge(mesh_.positions, 3 * c.vertices);
    reserve_huge(mesh_.normals, 3 * c.vertices);
    reserve_huge(mesh_.indices, 3 * c.triangles);
  }
  // `n` must be unit length.
  uint32_t vertex(glm::dvec3 p, glm::dvec3 n) {
    poll_.tick();
    const auto index = uint32_t(mesh_.positions.size() / 3);
    for (int k = 0; k < 3; ++k) {
      mesh_.positions.push_back(float(p[k]));
      mesh_.normals.push_back(float(n[k]));
    }
    return index;
  }
  // Counter-clockwise seen from the side the normals point to.
  void triangle(uint32_t a, uint32_t b, uint32_t c) {
    poll_.tick();
    mesh_.indices.insert(mesh_.indices.end(), {a, b, c});
  }
  Mesh take() { return std::move(mesh_); }

 private:
  Mesh mesh_;
  CancelPoll poll_;
};

void require_positive(double value, const char* field) {
  if (!(std::isfinite(value) && value > 0.0))
    throw SceneError(std::string(field) + " must be a positive finite number",
                     std::string("primitive/") + field);
}

// cos and sin of 2 pi i / n for i = 0..n-1, computed once per primitive.
struct Circle {
  std::vector<double> c, s;
  explicit Circle(int n, double offset = 0.0) {
    CancelPoll poll;
    for (int i = 0; i < n; ++i) {
      poll.tick();
      const double a = 2.0 * std::numbers::pi * (i + offset) / n;
      c.push_back(std::cos(a));
      s.push_back(std::sin(a));
    }
  }
};

// Vertices (i, j) of an (nx + 1) x (ny + 1) grid are numbered j * (nx + 1) + i. With x
// growing along i and y along j the cells face +z; `flip` reverses them (a mirrored grid).
void grid_triangles(std::vector<uint32_t>& out, int nx, int ny, bool flip) {
  const uint32_t row = uint32_t(nx) + 1;
  CancelPoll poll;
  for (uint32_t j = 0; j < uint32_t(ny); ++j)
    for (uint32_t i = 0; i < uint32_t(nx); ++i) {
      poll.tick();
      const uint32_t v00 = j * row + i, v10 = v00 + 1, v01 = v00 + row, v11 = v01 + 1;
      if (flip)
        out.insert(out.end(), {v00, v11, v10, v00, v01, v11});
      else
        out.insert(out.end(), {v00, v10, v11, v00, v11, v01});
    }
}

Mesh make(const Sphere& s, Counts c) {
  require_positive(s.radius, "radius");
  MeshBuilder b(c);
  const double r = s.radius;
  const int seg = s.segments, rings = s.rings;
  const Circle around(seg);
  // The poles are single vertices shared by a fan: no zero-area triangles there.
  const uint32_t north = b.vertex({0, 0, r}, {0, 0, 1});
  for (int j = 1; j < rings; ++j) {
    const double theta = std::numbers::pi * j / rings;  // from +z
    const double st = std::sin(theta), ct = std::cos(theta);
    for (int i = 0; i < seg; ++i) {
      const glm::dvec3 n{st * around.c[i], st * around.s[i], ct};
      b.vertex(r * n, n);
    }
  }
  const uint32_t south = b.vertex({0, 0, -r}, {0, 0, -1});
  auto ring = [&](int j, int i) { return uint32_t(1 + (j - 1) * seg + (i % seg)); };
  for (int i = 0; i < seg; ++i) b.triangle(north, ring(1, i), ring(1, i + 1));
  // theta grows downwards and phi counter-clockwise about +z: d/dtheta x d/dphi points outwards.
  for (int j = 1; j + 1 < rings; ++j)
    for (int i = 0; i < seg; ++i) {
      b.triangle(ring(j, i), ring(j + 1, i), ring(j + 1, i + 1));
      b.triangle(ring(j, i), ring(j + 1, i + 1), ring(j, i + 1));
    }
  for (int i = 0; i < seg; ++i) b.triangle(south, ring(rings - 1, i + 1), ring(rings - 1, i));
  return b.take();
}

Mesh make(const Torus& t, Counts c) {
  require_positive(t.major_radius, "major_radius");
  require_positive(t.minor_radius, "minor_radius");
  MeshBuilder b(c);
  const int seg = t.segments, rings = t.rings;
  const Circle around(seg), tube(rings);
  for (int i = 0; i < seg; ++i)
    for (int j = 0; j < rings; ++j) {
      // The normal points from the tube's centre line to the vertex.
      const glm::dvec3 centre{t.major_radius * around.c[i], t.major_radius * around.s[i], 0};
      const glm::dvec3 n{tube.c[j] * around.c[i], tube.c[j] * around.s[i], tube.s[j]};
      b.vertex(centre + double(t.minor_radius) * n, n);
    }
  auto v = [&](int i, int j) { return uint32_t((i % seg) * rings + (j % rings)); };
  // d/du (around z) x d/dv (around the tube) points outwards.
  for (int i = 0; i < seg; ++i)
    for (int j = 0; j < rings; ++j) {
      b.triangle(v(i, j), v(i + 1, j), v(i + 1, j + 1));
      b.triangle(v(i, j), v(i + 1, j + 1), v(i, j + 1));
    }
  return b.take();
}

// A flat disc at height z facing `up` (+z) or down, as a fan around its own centre vertex.
void cap(MeshBuilder& b, const Circle& around, double radius, double z, bool up) {
  const glm::dvec3 n{0, 0, up ? 1 : -1};
  const uint32_t centre = b.vertex({0, 0, z}, n);
  const int seg = int(around.c.size());
  for (int i = 0; i < seg; ++i) b.vertex({radius * around.c[i], radius * around.s[i], z}, n);
  auto rim = [&](int i) { return centre + 1 + uint32_t(i % seg); };
  for (int i = 0; i < seg; ++i) {
    if (up)
      b.triangle(centre, rim(i), rim(i + 1));
    else
      b.triangle(centre, rim(i + 1), rim(i));
  }
}

Mesh make(const Cylinder& cyl, Counts c) {
  require_positive(cyl.radius, "radius");
  require_positive(cyl.height, "height");
  MeshBuilder b(c);
  const int seg = cyl.segments;
  const double r = cyl.radius, z = 0.5 * double(cyl.height);
  const Circle around(seg);
  for (int i = 0; i < seg; ++i) {
    const glm::dvec3 n{around.c[i], around.s[i], 0};
    b.vertex({r * n.x, r * n.y, -z}, n);  // 2i: bottom
    b.vertex({r * n.x, r * n.y, z}, n);   // 2i + 1: top
  }
  auto bottom = [&](int i) { return uint32_t(2 * (i % seg)); };
  auto top = [&](int i) { return uint32_t(2 * (i % seg) + 1); };
  for (int i = 0; i < seg; ++i) {
    b.triangle(bottom(i), bottom(i + 1), top(i + 1));
    b.triangle(bottom(i), top(i + 1), top(i));
  }
  if (cyl.caps) {
    cap(b, around, r, -z, false);
    cap(b, around, r, z, true);
  }
  return b.take();
}

Mesh make(const Cone& cone, Counts c) {
  require_positive(cone.radius, "radius");
  require_positive(cone.height, "height");
  MeshBuilder b(c);
  const int seg = cone.segments;
  const double r = cone.radius, h = cone.height, z = 0.5 * h;
  // The side is rho = r (h/2 - z) / h; the gradient of rho - r (h/2 - z) / h is
  // (cos phi, sin phi, r / h), so the unit normal is (h cos phi, h sin phi, r) / sqrt(h^2 + r^2).
  const double slant = std::hypot(h, r);
  auto normal = [&](double cos_phi, double sin_phi) {
    return glm::dvec3{h * cos_phi, h * sin_phi, r} / slant;
  };
  const Circle around(seg), middle(seg, 0.5);
  for (int i = 0; i < seg; ++i) {
    b.vertex({r * around.c[i], r * around.s[i], -z}, normal(around.c[i], around.s[i]));  // 2i
    // The normal is undefined at the apex: each segment gets its own apex vertex with the
    // normal of the middle of its side.
    b.vertex({0, 0, z}, normal(middle.c[i], middle.s[i]));  // 2i + 1
  }
  for (int i = 0; i < seg; ++i)
    b.triangle(uint32_t(2 * i), uint32_t(2 * ((i + 1) % seg)), uint32_t(2 * i + 1));
  if (cone.caps) cap(b, around, r, -z, false);
  return b.take();
}

Mesh make(const Plane& p, Counts c) {
  require_positive(p.size.x, "size");
  require_positive(p.size.y, "size");
  MeshBuilder b(c);
  const int nx = p.resolution.x, ny = p.resolution.y;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i)
      b.vertex({p.size.x * (double(i) / nx - 0.5), p.size.y * (double(j) / ny - 0.5), 0},
               {0, 0, 1});
  Mesh mesh = b.take();
  grid_triangles(mesh.indices, nx, ny, false);
  return mesh;
}

Mesh make(const Box& box, Counts c) {
  for (int k = 0; k < 3; ++k) require_positive(box.size[k], "size");
  MeshBuilder b(c);
  const glm::dvec3 half = 0.5 * glm::dvec3(box.size);
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {1, -1}) {
      // Tangents u, v with u x v = n: the next two axes in cyclic order, swapped for -n.
      glm::dvec3 n(0.0), u(0.0), v(0.0);
      n[axis] = sign;
      u[(axis + (sign > 0 ? 1 : 2)) % 3] = 1;
      v[(axis + (sign > 0 ? 2 : 1)) % 3] = 1;
      const glm::dvec3 centre = n * half, hu = u * half, hv = v * half;
      const uint32_t first = b.vertex(centre - hu - hv, n);
      b.vertex(centre + hu - hv, n);
      b.vertex(centre + hu + hv, n);
      b.vertex(centre - hu + hv, n);
      b.triangle(first, first + 1, first + 2);
      b.triangle(first, first + 2, first + 3);
    }
  return b.take();
}

Mesh make(const FunctionSurface& f, Counts c) {
  const auto check_range = [](glm::vec2 range, const char* field) {
    if (!std::isfinite(range[0]) || !std::isfinite(range[1]) || range[0] == range[1])
      throw SceneError(std::string(field) + " range must be two different finite numbers",
                       std::string("primitive/") + field);
  };
  check_range(f.x_range, "x");
  check_range(f.y_range, "y");
  check_indexable(c);
  Mesh mesh;
  reserve_huge(mesh.positions, 3 * c.vertices);
  reserve_huge(mesh.normals, 3 * c.vertices);
  mesh.positions.resize(3 * c.vertices);
  mesh.normals.resize(3 * c.vertices);
  // A reversed range mirrors the grid; the normal still points to +z, so the winding must flip.
  const bool mirrored = (f.x_range[1] - f.x_range[0] < 0) != (f.y_range[1] - f.y_range[0] < 0);
  // The indices do not depend on f: make them while the (parallel) sampling runs.
  tbb::parallel_invoke(
      [&] { sample_function_surface(f, mesh.positions.data(), mesh.normals.data()); },
      [&] {
        reserve_huge(mesh.indices, 3 * c.triangles);
        grid_triangles(mesh.indices, f.resolution.x, f.resolution.y, mirrored);
      });
  throw_if_cancelled();
  return mesh;
}

}  // namespace

size_t primitive_triangle_count(const Primitive& primitive) {
  return std::visit(
      [](const auto& p) -> size_t { return CountError{}(p) ? 0 : counts(p).triangles; }, primitive);
}

Mesh tessellate(const Primitive& primitive) {
  return std::visit(
      [](const auto& p) {
        if (auto error = CountError{}(p)) throw *error;
        return make(p, counts(p));
      },
      primitive);
}

}  // namespace lightcast
