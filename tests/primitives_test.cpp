// Tessellated primitives checked against their analytic surfaces: every expected position and
// normal here is computed from the surface's equation, independently of core/primitives.cpp.
#include "core/primitives.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <glm/glm.hpp>
#include <limits>
#include <numbers>

#include "core/error.h"

namespace lightcast {
namespace {

glm::vec3 position(const Mesh& m, size_t v) {
  return {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]};
}
glm::vec3 normal(const Mesh& m, size_t v) {
  return {m.normals[3 * v], m.normals[3 * v + 1], m.normals[3 * v + 2]};
}

// Float positions and normals made from double math: a few ulps of 1.
constexpr float kTol = 2e-6f;

void expect_near(glm::vec3 actual, glm::vec3 expected, float tol, const char* what, size_t v) {
  EXPECT_LT(glm::length(actual - expected), tol)
      << what << " of vertex " << v << ": (" << actual.x << ", " << actual.y << ", " << actual.z
      << ") vs (" << expected.x << ", " << expected.y << ", " << expected.z << ")";
}

// What every primitive must satisfy: the promised triangle count, valid indices, unit normals,
// no zero-area triangle, and counter-clockwise winding seen from the side the normals point to.
void check_mesh(const Primitive& p, const Mesh& m) {
  EXPECT_EQ(m.indices.size() % 3, 0u);
  EXPECT_EQ(m.indices.size() / 3, primitive_triangle_count(p));
  ASSERT_EQ(m.positions.size() % 3, 0u);
  ASSERT_EQ(m.normals.size(), m.positions.size());
  const size_t n = m.vertex_count();
  for (size_t v = 0; v < n; ++v)
    ASSERT_NEAR(glm::length(normal(m, v)), 1.0f, kTol) << "normal of vertex " << v;
  int bad_winding = 0, degenerate = 0;
  for (size_t t = 0; t < m.indices.size(); t += 3) {
    const uint32_t a = m.indices[t], b = m.indices[t + 1], c = m.indices[t + 2];
    ASSERT_LT(a, n);
    ASSERT_LT(b, n);
    ASSERT_LT(c, n);
    const glm::vec3 g =
        glm::cross(position(m, b) - position(m, a), position(m, c) - position(m, a));
    if (!(glm::length(g) > 0.0f)) ++degenerate;
    for (uint32_t v : {a, b, c})
      if (!(glm::dot(g, normal(m, v)) > 0.0f)) ++bad_winding;
  }
  EXPECT_EQ(degenerate, 0);
  EXPECT_EQ(bad_winding, 0);
}

void expect_bounds(const Mesh& m, glm::vec3 lo, glm::vec3 hi, float tol) {
  glm::vec3 mn(std::numeric_limits<float>::max()), mx(-std::numeric_limits<float>::max());
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    mn = glm::min(mn, position(m, v));
    mx = glm::max(mx, position(m, v));
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(mn[k], lo[k], tol) << "min, axis " << k;
    EXPECT_NEAR(mx[k], hi[k], tol) << "max, axis " << k;
  }
}

TEST(PrimitiveSphere, VerticesOnTheSphereWithRadialNormals) {
  const Sphere s{.radius = 2.5f, .segments = 16, .rings = 8};
  const Mesh m = tessellate(s);
  check_mesh(s, m);
  // Two pole fans of 16 and 6 bands of 16 quads.
  EXPECT_EQ(m.indices.size() / 3, 2u * 16 + 6u * 16 * 2);
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const glm::vec3 p = position(m, v);
    EXPECT_NEAR(glm::length(p), s.radius, kTol * s.radius);
    expect_near(normal(m, v), p / s.radius, kTol, "normal", v);
  }
  expect_bounds(m, glm::vec3(-s.radius), glm::vec3(s.radius), kTol * s.radius);
}

TEST(PrimitiveSphere, FewestRings) {
  const Sphere s{.radius = 1.0f, .segments = 3, .rings = 2};
  const Mesh m = tessellate(s);
  check_mesh(s, m);
  EXPECT_EQ(m.indices.size() / 3, 6u);
}

TEST(PrimitiveTorus, NormalsPointAwayFromTheTubeCentre) {
  const Torus t{.major_radius = 2.0f, .minor_radius = 0.5f, .segments = 24, .rings = 12};
  const Mesh m = tessellate(t);
  check_mesh(t, m);
  EXPECT_EQ(m.indices.size() / 3, 2u * 24 * 12);
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const glm::vec3 p = position(m, v);
    const glm::vec3 centre = t.major_radius * glm::normalize(glm::vec3(p.x, p.y, 0.0f));
    EXPECT_NEAR(glm::length(p - centre), t.minor_radius, kTol * 4);
    expect_near(normal(m, v), (p - centre) / t.minor_radius, 1e-5f, "normal", v);
  }
  const float outer = t.major_radius + t.minor_radius;
  expect_bounds(m, {-outer, -outer, -t.minor_radius}, {outer, outer, t.minor_radius}, 1e-5f);
}

TEST(PrimitiveCylinder, RadialSideNormalsAndFlatCaps) {
  const Cylinder c{.radius = 1.5f, .height = 3.0f, .segments = 20, .caps = true};
  const Mesh m = tessellate(c);
  check_mesh(c, m);
  EXPECT_EQ(m.indices.size() / 3, 2u * 20 + 2u * 20);
  int cap_vertices = 0;
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const glm::vec3 p = position(m, v), n = normal(m, v);
    const float rho = std::hypot(p.x, p.y);
    if (std::abs(n.z) > 0.5f) {  // a cap: flat, facing away from the middle
      ++cap_vertices;
      EXPECT_NEAR(std::abs(p.z), c.height / 2, kTol);
      expect_near(n, {0, 0, std::copysign(1.0f, p.z)}, kTol, "cap normal", v);
      EXPECT_LE(rho, c.radius * (1 + kTol));
    } else {
      EXPECT_NEAR(rho, c.radius, kTol * 2);
      expect_near(n, {p.x / c.radius, p.y / c.radius, 0.0f}, kTol, "side normal", v);
    }
  }
  EXPECT_EQ(cap_vertices, 2 * (20 + 1));
  expect_bounds(m, {-1.5f, -1.5f, -1.5f}, {1.5f, 1.5f, 1.5f}, 1e-5f);

  const Cylinder open{.radius = 1.0f, .height = 1.0f, .segments = 7, .caps = false};
  const Mesh o = tessellate(open);
  check_mesh(open, o);
  EXPECT_EQ(o.indices.size() / 3, 14u);
}

TEST(PrimitiveCone, SlantedNormalsAndNoZeroNormalAtTheApex) {
  const float r = 1.0f, h = 2.0f;
  const Cone c{.radius = r, .height = h, .segments = 12, .caps = true};
  const Mesh m = tessellate(c);
  check_mesh(c, m);
  EXPECT_EQ(m.indices.size() / 3, 12u + 12u);
  // The side is the zero set of F = sqrt(x^2 + y^2) - r (h/2 - z) / h; grad F is
  // (x / rho, y / rho, r / h), normalized.
  const float slant = std::sqrt(1.0f + (r / h) * (r / h));
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const glm::vec3 p = position(m, v), n = normal(m, v);
    const float rho = std::hypot(p.x, p.y);
    if (n.z < -0.5f) {  // base cap
      EXPECT_NEAR(p.z, -h / 2, kTol);
      expect_near(n, {0, 0, -1}, kTol, "cap normal", v);
    } else if (rho < 1e-6f) {  // apex: any direction around, but the cone's slope
      EXPECT_NEAR(p.z, h / 2, kTol);
      EXPECT_NEAR(n.z, (r / h) / slant, kTol);
    } else {
      EXPECT_NEAR(rho, r * (h / 2 - p.z) / h, kTol * 2);
      expect_near(n, glm::vec3(p.x / rho, p.y / rho, r / h) / slant, kTol, "side normal", v);
    }
  }
  // Each side triangle's apex normal is the normal in the middle of its base edge.
  for (size_t t = 0; t < m.indices.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      const uint32_t apex = m.indices[t + k];
      const glm::vec3 pa = position(m, apex);
      if (std::hypot(pa.x, pa.y) > 1e-6f || normal(m, apex).z < 0) continue;
      const glm::vec3 mid = 0.5f * (position(m, m.indices[t + (k + 1) % 3]) +
                                    position(m, m.indices[t + (k + 2) % 3]));
      const float rho = std::hypot(mid.x, mid.y);
      expect_near(normal(m, apex), glm::vec3(mid.x / rho, mid.y / rho, r / h) / slant, kTol,
                  "apex normal", apex);
    }
  expect_bounds(m, {-r, -r, -h / 2}, {r, r, h / 2}, 1e-5f);
}

TEST(PrimitivePlane, GridFacingUp) {
  const Plane p{.size = {4.0f, 2.0f}, .resolution = {3, 5}};
  const Mesh m = tessellate(p);
  check_mesh(p, m);
  EXPECT_EQ(m.indices.size() / 3, 2u * 3 * 5);
  EXPECT_EQ(m.vertex_count(), 4u * 6);
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    EXPECT_EQ(position(m, v).z, 0.0f);
    expect_near(normal(m, v), {0, 0, 1}, 0.0f + kTol, "normal", v);
  }
  expect_bounds(m, {-2, -1, 0}, {2, 1, 0}, 1e-6f);
}

TEST(PrimitiveBox, TwentyFourVerticesWithFaceNormals) {
  const Box b{.size = {1.0f, 2.0f, 3.0f}};
  const Mesh m = tessellate(b);
  check_mesh(b, m);
  EXPECT_EQ(m.indices.size() / 3, 12u);
  ASSERT_EQ(m.vertex_count(), 24u);
  const glm::vec3 half = b.size / 2.0f;
  int per_face[3][2] = {};
  for (size_t v = 0; v < 24; ++v) {
    const glm::vec3 p = position(m, v), n = normal(m, v);
    // A corner of the box, and the normal is the axis of one face it lies on.
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(std::abs(p[k]), half[k], 1e-6f);
    int axis = -1;
    for (int k = 0; k < 3; ++k)
      if (std::abs(n[k]) > 0.5f) axis = k;
    ASSERT_GE(axis, 0);
    glm::vec3 expected(0.0f);
    expected[axis] = std::copysign(1.0f, p[axis]);
    expect_near(n, expected, 1e-6f, "normal", v);
    ++per_face[axis][p[axis] > 0];
  }
  for (auto& face : per_face)
    for (int count : face) EXPECT_EQ(count, 4);
  expect_bounds(m, -half, half, 1e-6f);
}

// z = f(x, y) must match the expression at every vertex and the normal normalize(-fx, -fy, 1).
// The gradient is a central difference whose error (~2e-10, see function_surface.cpp) is far
// below the float rounding of the normal (measured: at most 9e-8 here, all of it rounding), so
// the tolerance is the float one, kTol; 1e-4 would let a wrong derivative step pass.
void check_function(const FunctionSurface& s, const std::function<double(double, double)>& f,
                    const std::function<glm::dvec2(double, double)>& grad) {
  const Mesh m = tessellate(s);
  check_mesh(s, m);
  EXPECT_EQ(m.vertex_count(), size_t(s.resolution.x + 1) * size_t(s.resolution.y + 1));
  EXPECT_EQ(m.indices.size() / 3, 2u * s.resolution.x * s.resolution.y);
  double zmin = 1e300, zmax = -1e300;
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const glm::vec3 p = position(m, v);
    const double z = f(p.x, p.y);
    const glm::dvec2 g = grad(p.x, p.y);
    zmin = std::min(zmin, z), zmax = std::max(zmax, z);
    // z was computed at the double grid point and rounded to float, as were x and y.
    const double z_tol = 1e-6 + 2e-7 * (std::abs(z) + std::abs(g.x * p.x) + std::abs(g.y * p.y));
    EXPECT_NEAR(p.z, z, z_tol) << "x=" << p.x << " y=" << p.y;
    expect_near(normal(m, v), glm::vec3(glm::normalize(glm::dvec3(-g.x, -g.y, 1.0))), kTol,
                "normal", v);
  }
  const float x0 = std::min(s.x_range[0], s.x_range[1]), x1 = std::max(s.x_range[0], s.x_range[1]);
  const float y0 = std::min(s.y_range[0], s.y_range[1]), y1 = std::max(s.y_range[0], s.y_range[1]);
  expect_bounds(m, {x0, y0, float(zmin)}, {x1, y1, float(zmax)},
                1e-6f * float(1 + std::abs(zmin) + std::abs(zmax)));
}

TEST(FunctionSurface, ParabolicSheet) {
  check_function(
      {.z = "x*x + y", .x_range = {-2, 2}, .y_range = {-1, 3}, .resolution = {16, 8}},
      [](double x, double y) { return x * x + y; },
      [](double x, double) { return glm::dvec2(2 * x, 1); });
}

TEST(FunctionSurface, DefaultWaves) {
  check_function(
      {},  // sin(x)*cos(y) on [-3,3]^2, 128x128
      [](double x, double y) { return std::sin(x) * std::cos(y); },
      [](double x, double y) {
        return glm::dvec2(std::cos(x) * std::cos(y), -std::sin(x) * std::sin(y));
      });
}

TEST(FunctionSurface, SteepAndFarFromTheOrigin) {
  // Large coordinates and slopes: the step must scale with them.
  check_function(
      {.z = "exp(x/10) + 50*y",
       .x_range = {40, 41},
       .y_range = {-1000, -999},
       .resolution = {5, 7}},
      [](double x, double y) { return std::exp(x / 10) + 50 * y; },
      [](double x, double) { return glm::dvec2(std::exp(x / 10) / 10, 50); });
}

TEST(FunctionSurface, ReversedRangeKeepsWindingConsistent) {
  check_function(
      {.z = "x*y", .x_range = {2, -2}, .y_range = {-1, 1}, .resolution = {4, 4}},
      [](double x, double y) { return x * y; },
      [](double x, double y) { return glm::dvec2(y, x); });
  check_function(
      {.z = "x*y", .x_range = {2, -2}, .y_range = {1, -1}, .resolution = {4, 4}},
      [](double x, double y) { return x * y; },
      [](double x, double y) { return glm::dvec2(y, x); });
}

TEST(FunctionSurface, PoleOnTheGridThrows) {
  const FunctionSurface s{.z = "1/x", .x_range = {-1, 1}, .y_range = {-1, 1}, .resolution = {4, 4}};
  try {
    tessellate(s);
    FAIL() << "expected SceneError";
  } catch (const SceneError& e) {
    // The first bad vertex in row-major order (y = -1 is the first row).
    EXPECT_NE(std::string(e.what()).find("not finite at x=0, y=-1"), std::string::npos) << e.what();
    EXPECT_EQ(e.field(), "primitive/z");
  }
}

TEST(FunctionSurface, ErrorNamesTheSamePointEveryTime) {
  // Sampled in parallel: the report must still be the first bad vertex, x = 0.5 in row y = -1.
  const FunctionSurface s{
      .z = "1/(x-0.5)", .x_range = {-1, 1}, .y_range = {-1, 1}, .resolution = {512, 512}};
  for (int run = 0; run < 5; ++run) {
    try {
      tessellate(s);
      FAIL() << "expected SceneError";
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find("at x=0.5, y=-1"), std::string::npos) << e.what();
    }
  }
}

TEST(FunctionSurface, NonFiniteGradientThrows) {
  // sqrt is finite at x = 0 but has no derivative there (and no value left of it).
  const FunctionSurface s{
      .z = "sqrt(x)", .x_range = {0, 1}, .y_range = {0, 1}, .resolution = {2, 2}};
  try {
    tessellate(s);
    FAIL() << "expected SceneError";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("gradient of function z is not finite at x=0, y=0"),
              std::string::npos)
        << e.what();
  }
  // A float overflow of z is not finite either.
  EXPECT_THROW(tessellate(FunctionSurface{.z = "1e30*1e30"}), SceneError);
}

TEST(FunctionSurface, BadExpressionThrowsSceneError) {
  for (const char* e : {"sin(x", "x+", "q*2", "x)", "x=1"}) {
    try {
      tessellate(FunctionSurface{.z = e});
      FAIL() << e;
    } catch (const SceneError& error) {
      EXPECT_NE(std::string(error.what()).find("position"), std::string::npos) << error.what();
      EXPECT_EQ(error.field(), "primitive/z");
    }
  }
}

TEST(FunctionExpression, ValidExpressionsHaveNoError) {
  for (const char* e : {"sin(x)*cos(y)", "x*x + y", "_pi*x - _e", "sqrt(x^2 + y^2)",
                        "x > 0 ? x : -y", "x == y", "x <= y", "x != y", "min(x, y)", "1"})
    EXPECT_FALSE(function_expression_error(e).has_value()) << e;
}

TEST(FunctionExpression, ErrorsCarryAPosition) {
  for (const char* e : {"sin(x", "x+", "q*2", "x)", "", "x = 3", "(y=1)+x", "3 4"}) {
    auto error = function_expression_error(e);
    ASSERT_TRUE(error.has_value()) << e;
    EXPECT_NE(error->find("position"), std::string::npos) << *error;
  }
  // muParser counts positions from 0: the stray parenthesis of "x)" is character 1.
  EXPECT_NE(function_expression_error("x)")->find("position 1"), std::string::npos);
  EXPECT_NE(function_expression_error("x = 3")->find("position 2"), std::string::npos);
  EXPECT_NE(function_expression_error("q*2")->find("\"q\""), std::string::npos);
  EXPECT_TRUE(function_expression_error("x, y").has_value());  // two results
}

TEST(PrimitiveCounts, MatchFirstPrinciples) {
  EXPECT_EQ(primitive_triangle_count(Sphere{.segments = 10, .rings = 5}), 10u * 2 + 10u * 3 * 2);
  EXPECT_EQ(primitive_triangle_count(Torus{.segments = 10, .rings = 5}), 100u);
  EXPECT_EQ(primitive_triangle_count(Cylinder{.segments = 10, .caps = false}), 20u);
  EXPECT_EQ(primitive_triangle_count(Cone{.segments = 10, .caps = true}), 20u);
  EXPECT_EQ(primitive_triangle_count(Box{}), 12u);
  EXPECT_EQ(primitive_triangle_count(Plane{.resolution = {3, 4}}), 24u);
  EXPECT_EQ(primitive_triangle_count(FunctionSurface{}), 2u * 128 * 128);
}

TEST(PrimitiveCounts, HugeCountsAreExactAndRefusedByTessellate) {
  const int big = std::numeric_limits<int>::max();
  const unsigned __int128 S = unsigned(big);
  const auto expect = [](unsigned __int128 exact, size_t got) {
    const unsigned __int128 max = std::numeric_limits<size_t>::max();
    EXPECT_EQ(got, size_t(exact > max ? max : exact));
  };
  expect(2 * S * (S - 1), primitive_triangle_count(Sphere{.segments = big, .rings = big}));
  expect(2 * S * S, primitive_triangle_count(Torus{.segments = big, .rings = big}));
  expect(4 * S, primitive_triangle_count(Cylinder{.segments = big}));
  expect(2 * S * S, primitive_triangle_count(FunctionSurface{.resolution = {big, big}}));
  // Too many vertices for 32-bit indices: refused before anything is allocated.
  EXPECT_THROW(tessellate(Sphere{.segments = 100000, .rings = 100000}), SceneError);
  EXPECT_THROW(tessellate(FunctionSurface{.resolution = {big, big}}), SceneError);
  EXPECT_THROW(tessellate(Plane{.resolution = {big, 3}}), SceneError);
}

TEST(PrimitiveCounts, InvalidCountsMakeNothing) {
  const Primitive invalid[] = {Sphere{.segments = 2},
                               Sphere{.rings = 1},
                               Torus{.rings = 2},
                               Cylinder{.segments = 0},
                               Cone{.segments = -5},
                               Plane{.resolution = {0, 1}},
                               FunctionSurface{.resolution = {4, -1}}};
  for (const Primitive& p : invalid) {
    EXPECT_EQ(primitive_triangle_count(p), 0u);
    EXPECT_THROW(tessellate(p), SceneError);
  }
  try {
    tessellate(Torus{.rings = 2});
    FAIL() << "expected SceneError";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field(), "primitive/rings");
  }
}

TEST(PrimitiveValidation, NonPositiveOrNonFiniteSizesThrow) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Primitive invalid[] = {Sphere{.radius = 0},
                               Sphere{.radius = nan},
                               Torus{.minor_radius = -1},
                               Cylinder{.height = 0},
                               Cone{.radius = std::numeric_limits<float>::infinity()},
                               Plane{.size = {1, 0}},
                               Box{.size = {1, -1, 1}},
                               FunctionSurface{.x_range = {1, 1}},
                               FunctionSurface{.y_range = {0, nan}}};
  for (const Primitive& p : invalid) EXPECT_THROW(tessellate(p), SceneError);
}

}  // namespace
}  // namespace lightcast
