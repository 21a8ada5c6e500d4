// build_normals and shade_geometry. Every expected value is worked out by hand in the comments.
#include "core/normals.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "core/error.h"
#include "core/primitives.h"
#include "core/shade_geometry.h"

namespace lightcast {
namespace {

constexpr float kTol = 1e-6f;

glm::vec3 normal_at(const ShadedMesh& m, size_t v) {
  return {m.normals[3 * v], m.normals[3 * v + 1], m.normals[3 * v + 2]};
}
glm::vec3 position_at(const ShadedMesh& m, size_t v) {
  return {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]};
}

std::string str(glm::vec3 v) {
  return "(" + std::to_string(v.x) + ", " + std::to_string(v.y) + ", " + std::to_string(v.z) + ")";
}

// Component-wise within kTol (false for NaN); usable with << like any gtest assertion.
testing::AssertionResult near(glm::vec3 actual, glm::vec3 expected) {
  if (glm::all(glm::lessThanEqual(glm::abs(actual - expected), glm::vec3(kTol)))) {
    return testing::AssertionSuccess();
  }
  return testing::AssertionFailure() << str(actual) << " is not " << str(expected);
}
#define EXPECT_VEC3_NEAR(actual, expected) EXPECT_TRUE(near(actual, expected))

void expect_all_finite(const ShadedMesh& m) {
  for (float x : m.normals) ASSERT_TRUE(std::isfinite(x));
  for (float x : m.positions) ASSERT_TRUE(std::isfinite(x));
}

NormalsOptions smooth(NormalWeighting w = NormalWeighting::uniform) {
  NormalsOptions o;
  o.mode = NormalsMode::smooth;
  o.weighting = w;
  return o;
}
NormalsOptions crease(float degrees) {
  NormalsOptions o = smooth();
  o.crease_angle = degrees;
  return o;
}

// The unit cube [0,1]^3, vertex index x + 2y + 4z, each face a quad (a,b,c,d), counter-clockwise
// seen from outside, cut into triangles (a,b,c) and (a,c,d): the diagonal runs from a to c.
//   quad          face   diagonal        quad          face   diagonal
//   0,2,3,1       -z     0-3             4,5,7,6       +z     4-7
//   0,1,5,4       -y     0-5             2,6,7,3       +y     2-7
//   0,4,6,2       -x     0-6             1,3,7,5       +x     1-7
// Triangle t lies on face kCubeFace[t / 2].
const uint32_t kCubeQuads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                   {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
const glm::vec3 kCubeFace[6] = {{0, 0, -1}, {0, 0, 1},  {0, -1, 0},
                                {0, 1, 0},  {-1, 0, 0}, {1, 0, 0}};

Mesh cube() {
  Mesh m;
  for (int v = 0; v < 8; ++v) {
    m.positions.insert(m.positions.end(), {float(v & 1), float((v >> 1) & 1), float(v >> 2)});
  }
  for (const auto& q : kCubeQuads)
    m.indices.insert(m.indices.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
  return m;
}

// Smooth uniform normals of the cube. A vertex lies in 2 triangles of a face when that face's
// diagonal ends at it, else in 1; the mean of unit normals is along the per-face counts:
//   v0 (0,0,0): -x 2, -y 2, -z 2 -> (-1,-1,-1)/sqrt3     v7 (1,1,1): +x 2, +y 2, +z 2 ->
//   (1,1,1)/sqrt3 v1 (1,0,0): +x 2, -y 1, -z 1 -> (2,-1,-1)/sqrt6      v2 (0,1,0): -x 1, +y 2, -z 1
//   -> (-1,2,-1)/sqrt6 v3 (1,1,0): +x 1, +y 1, -z 2 -> (1,1,-2)/sqrt6       v4 (0,0,1): -x 1, -y 1,
//   +z 2 -> (-1,-1,2)/sqrt6 v5 (1,0,1): +x 1, -y 2, +z 1 -> (1,-2,1)/sqrt6       v6 (0,1,1): -x 2,
//   +y 1, +z 1 -> (-2,1,1)/sqrt6
const float kS3 = std::sqrt(3.0f), kS6 = std::sqrt(6.0f);
const glm::vec3 kCubeUniform[8] = {glm::vec3(-1, -1, -1) / kS3, glm::vec3(2, -1, -1) / kS6,
                                   glm::vec3(-1, 2, -1) / kS6,  glm::vec3(1, 1, -2) / kS6,
                                   glm::vec3(-1, -1, 2) / kS6,  glm::vec3(1, -2, 1) / kS6,
                                   glm::vec3(-2, 1, 1) / kS6,   glm::vec3(1, 1, 1) / kS3};

TEST(Normals, CubeSmoothUniformFollowsTriangleCounts) {
  const Mesh m = cube();
  const ShadedMesh s = build_normals(m, smooth());
  EXPECT_FALSE(s.vertex_set_changed);
  ASSERT_EQ(s.vertex_count(), 8u);
  EXPECT_EQ(s.indices, m.indices);
  EXPECT_EQ(s.positions, m.positions);
  EXPECT_EQ(s.source_vertex, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_TRUE(s.colors.empty());
  for (int v = 0; v < 8; ++v) EXPECT_VEC3_NEAR(normal_at(s, v), kCubeUniform[v]) << "vertex " << v;
}

TEST(Normals, CubeSmoothAreaEqualsUniformBecauseAllTrianglesHaveEqualArea) {
  // Every triangle has legs 1 and 1: |cross| = 1 for all, so area weights are all equal and the
  // result is the uniform one, not (1,1,1)/sqrt3: a face counts once per triangle at the vertex.
  const ShadedMesh s = build_normals(cube(), smooth(NormalWeighting::area));
  for (int v = 0; v < 8; ++v) EXPECT_VEC3_NEAR(normal_at(s, v), kCubeUniform[v]) << "vertex " << v;
}

TEST(Normals, CubeSmoothAngleGivesTheDiagonals) {
  // At a vertex, a face contributes 90 degrees in total: 45 + 45 in two triangles where the
  // diagonal ends, or the right angle of one triangle. So n = normalize(2p - 1).
  const ShadedMesh s = build_normals(cube(), smooth(NormalWeighting::angle));
  for (int v = 0; v < 8; ++v) {
    const glm::vec3 d(v & 1 ? 1 : -1, v & 2 ? 1 : -1, v & 4 ? 1 : -1);
    EXPECT_VEC3_NEAR(normal_at(s, v), d / kS3) << "vertex " << v;
  }
}

TEST(Normals, CubeFacetedHas36VerticesWithAxisNormals) {
  const Mesh m = cube();
  NormalsOptions o;
  o.mode = NormalsMode::faceted;
  const ShadedMesh s = build_normals(m, o);
  EXPECT_TRUE(s.vertex_set_changed);
  ASSERT_EQ(s.vertex_count(), 36u);
  ASSERT_EQ(s.triangle_count(), 12u);
  for (uint32_t c = 0; c < 36; ++c) {
    EXPECT_EQ(s.indices[c], c);
    EXPECT_EQ(s.source_vertex[c], m.indices[c]);
    const uint32_t v = m.indices[c];
    EXPECT_EQ(position_at(s, c), glm::vec3(v & 1, (v >> 1) & 1, v >> 2));
    EXPECT_VEC3_NEAR(normal_at(s, c), kCubeFace[c / 6]);
  }
}

// Checks that every corner's output vertex comes from the corner's input vertex with
// `expected(triangle, input vertex)` as normal; returns the number of distinct output vertices.
template <typename Expected>
void expect_corners(const Mesh& m, const ShadedMesh& s, Expected expected) {
  ASSERT_EQ(s.indices.size(), m.indices.size());
  ASSERT_EQ(s.source_vertex.size(), s.vertex_count());
  for (size_t c = 0; c < m.indices.size(); ++c) {
    const uint32_t out = s.indices[c];
    ASSERT_LT(out, s.vertex_count());
    EXPECT_EQ(s.source_vertex[out], m.indices[c]) << "corner " << c;
    const uint32_t v = m.indices[c];
    EXPECT_EQ(position_at(s, out), glm::vec3(v & 1, (v >> 1) & 1, v >> 2));
    EXPECT_VEC3_NEAR(normal_at(s, out), expected(c / 3, v)) << "corner " << c << " vertex " << v;
  }
}

TEST(Normals, CubeCrease30SplitsEveryEdge) {
  // Adjacent faces meet at 90 > 30 degrees; the two triangles of one face are coplanar. So each
  // of the 8 vertices gets one vertex per face around it: 24, each with its face's axis.
  const Mesh m = cube();
  const ShadedMesh s = build_normals(m, crease(30));
  EXPECT_TRUE(s.vertex_set_changed);
  EXPECT_EQ(s.vertex_count(), 24u);
  expect_corners(m, s, [](size_t t, uint32_t) { return kCubeFace[t / 2]; });
  std::set<std::tuple<uint32_t, float, float, float>> pairs;
  for (size_t v = 0; v < s.vertex_count(); ++v) {
    const glm::vec3 n = normal_at(s, v);
    pairs.insert({s.source_vertex[v], n.x, n.y, n.z});
  }
  EXPECT_EQ(pairs.size(), 24u);
}

TEST(Normals, CubeCreaseAtOrAbove90IsFullySmooth) {
  // 100 > 90: every face around a vertex shares with every other one. 90 itself: faces at
  // exactly the crease angle share ("more than the angle" splits). Output vertices are made in
  // input vertex order, so vertex v stays vertex v.
  const Mesh m = cube();
  for (float angle : {100.0f, 90.0f, 180.0f}) {
    const ShadedMesh s = build_normals(m, crease(angle));
    EXPECT_TRUE(s.vertex_set_changed);
    ASSERT_EQ(s.vertex_count(), 8u) << angle;
    EXPECT_EQ(s.indices, m.indices);
    EXPECT_EQ(s.source_vertex, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5, 6, 7}));
    for (int v = 0; v < 8; ++v) EXPECT_VEC3_NEAR(normal_at(s, v), kCubeUniform[v]);
  }
  EXPECT_EQ(build_normals(m, crease(89.9f)).vertex_count(), 24u);
}

TEST(Normals, CreaseKeepsCoplanarTrianglesTogether) {
  // crease_angle 0 still shares between the coplanar triangles of one cube face.
  EXPECT_EQ(build_normals(cube(), crease(0)).vertex_count(), 24u);
}

std::vector<uint32_t> quad_masks(const uint32_t (&per_quad)[6]) {
  std::vector<uint32_t> masks;
  for (uint32_t q : per_quad) masks.insert(masks.end(), {q, q});
  return masks;
}

// Side corners at the top vertices, when the top (+z) is in another group: the sides only.
// Counts from the table above kCubeUniform without the +z face:
//   v4: -x 1, -y 1 -> (-1,-1,0)/sqrt2      v5: +x 1, -y 2 -> (1,-2,0)/sqrt5
//   v6: -x 2, +y 1 -> (-2,1,0)/sqrt5       v7: +x 2, +y 2 -> (1,1,0)/sqrt2
glm::vec3 top_side_normal(uint32_t v) {
  const float s2 = std::sqrt(2.0f), s5 = std::sqrt(5.0f);
  switch (v) {
    case 4:
      return glm::vec3(-1, -1, 0) / s2;
    case 5:
      return glm::vec3(1, -2, 0) / s5;
    case 6:
      return glm::vec3(-2, 1, 0) / s5;
    default:
      return glm::vec3(1, 1, 0) / s2;
  }
}

TEST(Normals, SmoothingGroupsSplitTheTopFromTheSides) {
  // Quads: -z, +z, -y, +y, -x, +x. Top (+z) in group 2, everything else in group 1. Bottom
  // vertices: all their faces in group 1, one vertex each with the smooth normal. Top vertices:
  // +z corners get (0,0,1), side corners the sides' mean: 4 + 2 * 4 = 12 vertices.
  const Mesh m = cube();
  NormalsOptions o = smooth();
  o.smoothing_groups = quad_masks({1, 2, 1, 1, 1, 1});
  const ShadedMesh s = build_normals(m, o);
  EXPECT_TRUE(s.vertex_set_changed);
  EXPECT_EQ(s.vertex_count(), 12u);
  expect_corners(m, s, [](size_t t, uint32_t v) {
    if (v < 4) return kCubeUniform[v];
    return t / 2 == 1 ? glm::vec3(0, 0, 1) : top_side_normal(v);
  });
  // A crease of 100 degrees shares everything, but a face must pass both tests: same result.
  o.crease_angle = 100.0f;
  const ShadedMesh both = build_normals(m, o);
  EXPECT_EQ(both.vertex_count(), 12u);
  EXPECT_EQ(both.normals, s.normals);
}

TEST(Normals, SmoothingGroupsAndCreaseMustBothAllowSharing) {
  // One group for everything would be fully smooth; crease 30 still splits every edge.
  const Mesh m = cube();
  NormalsOptions o = crease(30);
  o.smoothing_groups = quad_masks({1, 1, 1, 1, 1, 1});
  const ShadedMesh s = build_normals(m, o);
  EXPECT_EQ(s.vertex_count(), 24u);
  expect_corners(m, s, [](size_t t, uint32_t) { return kCubeFace[t / 2]; });
}

TEST(Normals, SmoothingGroupZeroIsFaceted) {
  // Mask 0: the face's own normal only. The two triangles of a face get the same normal at a
  // shared vertex, so they share it: 24 vertices, as with a sharp crease.
  const Mesh m = cube();
  NormalsOptions o = smooth();
  o.smoothing_groups = std::vector<uint32_t>(12, 0);
  const ShadedMesh s = build_normals(m, o);
  EXPECT_EQ(s.vertex_count(), 24u);
  expect_corners(m, s, [](size_t t, uint32_t) { return kCubeFace[t / 2]; });
}

TEST(Normals, SmoothingGroupsArePerCornerNotTransitive) {
  // +x mask 1, +y mask 3, +z mask 2, others 0. At v7 (2 triangles of each of +x, +y, +z):
  //   +x corner: shares with +x (1&1) and +y (1&3), not +z (1&2 = 0): (2,2,0) -> (1,1,0)/sqrt2
  //   +y corner: shares with all three:                                (2,2,2) -> (1,1,1)/sqrt3
  //   +z corner: shares with +y (2&3) and +z:                          (0,2,2) -> (0,1,1)/sqrt2
  const Mesh m = cube();
  NormalsOptions o = smooth();
  o.smoothing_groups = quad_masks({0, 2, 0, 3, 0, 1});
  const ShadedMesh s = build_normals(m, o);
  const float s2 = std::sqrt(2.0f);
  size_t v7_vertices = 0;
  for (size_t v = 0; v < s.vertex_count(); ++v) v7_vertices += s.source_vertex[v] == 7;
  EXPECT_EQ(v7_vertices, 3u);
  for (size_t c = 0; c < m.indices.size(); ++c) {
    if (m.indices[c] != 7) continue;
    const size_t quad = c / 6;
    const glm::vec3 expected = quad == 5   ? glm::vec3(1, 1, 0) / s2
                               : quad == 3 ? glm::vec3(1, 1, 1) / kS3
                                           : glm::vec3(0, 1, 1) / s2;
    EXPECT_VEC3_NEAR(normal_at(s, s.indices[c]), expected) << "quad " << quad;
  }
}

// v0 (0,0,0), v1 (1,0,0), v2 (0,1,0), v3 (2,0,0), v4 (5,5,5) used by no triangle.
// Triangles: (0,1,2) facing +z; (0,1,3) collinear (zero area); (2,2,1) a repeated index.
Mesh degenerate_mesh() {
  Mesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0, 5, 5, 5};
  m.indices = {0, 1, 2, 0, 1, 3, 2, 2, 1};
  return m;
}

TEST(Normals, ZeroAreaTrianglesAndUnusedVerticesGiveZeroNotNaN) {
  const Mesh m = degenerate_mesh();
  for (NormalWeighting w :
       {NormalWeighting::uniform, NormalWeighting::area, NormalWeighting::angle}) {
    const ShadedMesh s = build_normals(m, smooth(w));
    expect_all_finite(s);
    ASSERT_EQ(s.vertex_count(), 5u);
    // Only the +z triangle counts at v0, v1, v2; v3 has only the zero-area one; v4 nothing.
    for (int v = 0; v < 3; ++v) EXPECT_VEC3_NEAR(normal_at(s, v), glm::vec3(0, 0, 1));
    EXPECT_EQ(normal_at(s, 3), glm::vec3(0));
    EXPECT_EQ(normal_at(s, 4), glm::vec3(0));
  }
}

TEST(Normals, ZeroAreaTrianglesInSplitModes) {
  const Mesh m = degenerate_mesh();
  // Crease: a zero-area face never creases, so v0, v1, v2 stay one vertex each with (0,0,1);
  // v3 has nothing with area: zero. The unused v4 is not in the split mesh.
  const ShadedMesh s = build_normals(m, crease(30));
  expect_all_finite(s);
  ASSERT_EQ(s.vertex_count(), 4u);
  EXPECT_EQ(s.source_vertex, (std::vector<uint32_t>{0, 1, 2, 3}));
  for (int v = 0; v < 3; ++v) EXPECT_VEC3_NEAR(normal_at(s, v), glm::vec3(0, 0, 1));
  EXPECT_EQ(normal_at(s, 3), glm::vec3(0));

  // Faceted: the zero-area faces get zero normals.
  NormalsOptions faceted;
  faceted.mode = NormalsMode::faceted;
  const ShadedMesh f = build_normals(m, faceted);
  expect_all_finite(f);
  ASSERT_EQ(f.vertex_count(), 9u);
  for (int c = 0; c < 3; ++c) EXPECT_VEC3_NEAR(normal_at(f, c), glm::vec3(0, 0, 1));
  for (int c = 3; c < 9; ++c) EXPECT_EQ(normal_at(f, c), glm::vec3(0));

  // Group 0 everywhere: the zero-area faces' corners need vertices of their own, with zero.
  NormalsOptions groups = smooth(NormalWeighting::angle);
  groups.smoothing_groups = std::vector<uint32_t>{0, 0, 0};
  const ShadedMesh g = build_normals(m, groups);
  expect_all_finite(g);
  // v0: +z and zero; v1: +z and zero (both zero-area faces give the same zero); v2: +z and
  // zero; v3: zero. 7 vertices.
  EXPECT_EQ(g.vertex_count(), 7u);
}

TEST(Normals, OppositeFacesCancelToZero) {
  // The same triangle twice, once each way round, starting at different corners so that the
  // two cross products round differently: the sum is (near) zero at every vertex and has no
  // direction; the normal must be zero, not amplified rounding noise.
  Mesh m;
  m.positions = {0.1f, 0.2f, 0.3f, 1.7f, -0.3f, 0.9f, 0.4f, 1.1f, -0.6f};
  m.indices = {0, 1, 2, 1, 0, 2};
  for (NormalWeighting w :
       {NormalWeighting::uniform, NormalWeighting::area, NormalWeighting::angle}) {
    const ShadedMesh s = build_normals(m, smooth(w));
    for (int v = 0; v < 3; ++v) EXPECT_EQ(normal_at(s, v), glm::vec3(0)) << v;
  }
}

TEST(Normals, WeightingsDifferOnAnUnevenFan) {
  // Two triangles around v0 = origin:
  //   A = (v0, (1,0,0), (1,1,0)): cross = (0,0,1), |cross| = 1, angle at v0 = 45 degrees
  //   B = (v0, (0,2,0), (0,0,2)): cross = (4,0,0), |cross| = 4, angle at v0 = 90 degrees
  // uniform: (0,0,1) + (1,0,0)                 -> (1,0,1)/sqrt2
  // area:    (0,0,1) + (4,0,0)                 -> (4,0,1)/sqrt17
  // angle:   pi/4 (0,0,1) + pi/2 (1,0,0)       -> (2,0,1)/sqrt5
  Mesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 2, 0, 0, 0, 2};
  m.indices = {0, 1, 2, 0, 3, 4};
  const ShadedMesh u = build_normals(m, smooth(NormalWeighting::uniform));
  const ShadedMesh a = build_normals(m, smooth(NormalWeighting::area));
  const ShadedMesh g = build_normals(m, smooth(NormalWeighting::angle));
  EXPECT_VEC3_NEAR(normal_at(u, 0), glm::vec3(1, 0, 1) / std::sqrt(2.0f));
  EXPECT_VEC3_NEAR(normal_at(a, 0), glm::vec3(4, 0, 1) / std::sqrt(17.0f));
  EXPECT_VEC3_NEAR(normal_at(g, 0), glm::vec3(2, 0, 1) / std::sqrt(5.0f));
  // The other vertices are in one triangle only: its normal.
  for (const ShadedMesh* s : {&u, &a, &g}) {
    EXPECT_VEC3_NEAR(normal_at(*s, 1), glm::vec3(0, 0, 1));
    EXPECT_VEC3_NEAR(normal_at(*s, 4), glm::vec3(1, 0, 0));
  }
  // Crease 30 separates A and B (90 degrees apart): v0 splits, each corner its face normal.
  NormalsOptions o = crease(30);
  o.weighting = NormalWeighting::area;
  const ShadedMesh c = build_normals(m, o);
  ASSERT_EQ(c.vertex_count(), 6u);
  EXPECT_VEC3_NEAR(normal_at(c, c.indices[0]), glm::vec3(0, 0, 1));
  EXPECT_VEC3_NEAR(normal_at(c, c.indices[3]), glm::vec3(1, 0, 0));
}

TEST(Normals, AreaWeightingDoesNotDependOnTheMeshsScale) {
  // The fan above scaled by 1e30 (|cross| up to 4e60, beyond float) and by 1e-25 (|cross| down
  // to 1e-50, below float): normals are scale-invariant, so still (4,0,1)/sqrt17 at v0.
  for (float scale : {1e30f, 1e-25f}) {
    Mesh m;
    for (float x : {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 2, 0, 0, 0, 2}) m.positions.push_back(x * scale);
    m.indices = {0, 1, 2, 0, 3, 4};
    NormalsOptions o = smooth(NormalWeighting::area);
    EXPECT_VEC3_NEAR(normal_at(build_normals(m, o), 0), glm::vec3(4, 0, 1) / std::sqrt(17.0f))
        << scale;
    o.smoothing_groups = std::vector<uint32_t>{1, 1};  // the per-corner path
    const ShadedMesh s = build_normals(m, o);
    EXPECT_VEC3_NEAR(normal_at(s, s.indices[0]), glm::vec3(4, 0, 1) / std::sqrt(17.0f)) << scale;
  }
}

TEST(Normals, TriangleListLeavesTrailingVerticesUnused) {
  // 4 positions, no indices: one triangle (0,1,2) facing +z; vertex 3 is in none.
  Mesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 7, 7, 7};
  const ShadedMesh s = build_normals(m, smooth());
  EXPECT_FALSE(s.vertex_set_changed);
  EXPECT_EQ(s.indices, (std::vector<uint32_t>{0, 1, 2}));
  ASSERT_EQ(s.vertex_count(), 4u);
  EXPECT_VEC3_NEAR(normal_at(s, 0), glm::vec3(0, 0, 1));
  EXPECT_EQ(normal_at(s, 3), glm::vec3(0));
}

TEST(Normals, FlatQuadIsFlatUnderEveryWeighting) {
  // A 3 x 1 quad in z = 0 cut along a diagonal: both triangles face +z, so the weights (equal
  // areas here, unequal angles: 18.4 and 71.6 degrees at v0) cannot change the mean.
  Mesh m;
  m.positions = {0, 0, 0, 3, 0, 0, 3, 1, 0, 0, 1, 0};
  m.indices = {0, 1, 2, 0, 2, 3};
  for (NormalWeighting w :
       {NormalWeighting::uniform, NormalWeighting::area, NormalWeighting::angle}) {
    const ShadedMesh s = build_normals(m, smooth(w));
    for (int v = 0; v < 4; ++v) EXPECT_VEC3_NEAR(normal_at(s, v), glm::vec3(0, 0, 1));
  }
}

TEST(Normals, GivenNormalsAreNormalizedOnTheSameVertices) {
  Mesh m;  // a triangle list: no indices
  m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  m.normals = {0, 0, 2, 0, 0, 0, 3, 4, 0};
  for (NormalsMode mode : {NormalsMode::given, NormalsMode::automatic}) {
    NormalsOptions o;
    o.mode = mode;
    o.crease_angle = 10.0f;  // ignored with given normals
    const ShadedMesh s = build_normals(m, o);
    EXPECT_FALSE(s.vertex_set_changed);
    EXPECT_EQ(s.indices, (std::vector<uint32_t>{0, 1, 2}));
    EXPECT_EQ(s.source_vertex, (std::vector<uint32_t>{0, 1, 2}));
    EXPECT_EQ(s.positions, m.positions);
    EXPECT_VEC3_NEAR(normal_at(s, 0), glm::vec3(0, 0, 1));
    EXPECT_EQ(normal_at(s, 1), glm::vec3(0));
    EXPECT_VEC3_NEAR(normal_at(s, 2), glm::vec3(0.6f, 0.8f, 0));
  }
}

TEST(Normals, AutomaticWithoutNormalsIsSmooth) {
  NormalsOptions o;  // automatic, uniform
  const ShadedMesh s = build_normals(cube(), o);
  EXPECT_FALSE(s.vertex_set_changed);
  for (int v = 0; v < 8; ++v) EXPECT_VEC3_NEAR(normal_at(s, v), kCubeUniform[v]);
}

TEST(Normals, TriangleListIsNotWelded) {
  // Two triangles as a list (no indices) sharing the edge (1,0,0)-(0,1,0) by position only.
  // Connectivity is the user's: no welding, so smooth gives each vertex its own face's normal.
  Mesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0,   // facing +z
                 1, 0, 0, 0, 1, 0, 0, 0, 1};  // (-1,1,0) x (-1,0,1) = (1,1,1)
  const ShadedMesh s = build_normals(m, smooth());
  EXPECT_FALSE(s.vertex_set_changed);
  EXPECT_EQ(s.indices, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
  for (int v = 0; v < 3; ++v) EXPECT_VEC3_NEAR(normal_at(s, v), glm::vec3(0, 0, 1));
  for (int v = 3; v < 6; ++v) EXPECT_VEC3_NEAR(normal_at(s, v), glm::vec3(1, 1, 1) / kS3);
}

// RGBA of input vertex v in the colour tests.
glm::vec4 color_of(uint32_t v) {
  return {v / 8.0f, 1.0f - v / 8.0f, 0.25f, 0.5f + v / 16.0f};
}

TEST(Normals, ColorsFollowTheSourceVertex) {
  Mesh m = cube();
  for (uint32_t v = 0; v < 8; ++v) {
    const glm::vec4 c = color_of(v);
    m.colors.insert(m.colors.end(), {c.r, c.g, c.b, c.a});
  }
  NormalsOptions faceted;
  faceted.mode = NormalsMode::faceted;
  NormalsOptions groups = smooth();
  groups.smoothing_groups = quad_masks({1, 2, 1, 1, 1, 1});
  for (const NormalsOptions& o : {smooth(), crease(30), faceted, groups}) {
    const ShadedMesh s = build_normals(m, o);
    ASSERT_EQ(s.colors.size(), 4 * s.vertex_count());
    for (size_t i = 0; i < s.vertex_count(); ++i) {
      // The source is checked against the corners in the tests above; here, the colour.
      const glm::vec4 expected = color_of(s.source_vertex[i]);
      EXPECT_EQ(
          glm::vec4(s.colors[4 * i], s.colors[4 * i + 1], s.colors[4 * i + 2], s.colors[4 * i + 3]),
          expected);
    }
  }
  // Faceted corner 0 is input vertex 0 (quad -z starts at 0), corner 1 is vertex 2.
  const ShadedMesh f = build_normals(m, faceted);
  EXPECT_EQ(f.colors[4 * 1 + 0], 2 / 8.0f);
}

void expect_scene_error(const Mesh& m, const NormalsOptions& o, const std::string& field) {
  try {
    build_normals(m, o);
    ADD_FAILURE() << "no SceneError for " << field;
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

TEST(Normals, InconsistentInputIsASceneErrorNotACrash) {
  Mesh bad_index = cube();
  bad_index.indices[7] = 8;
  expect_scene_error(bad_index, smooth(), "mesh/indices/7");

  NormalsOptions given;
  given.mode = NormalsMode::given;
  expect_scene_error(cube(), given, "mesh/normals");  // no normals to give

  Mesh short_normals = cube();
  short_normals.normals = {0, 0, 1};
  expect_scene_error(short_normals, NormalsOptions{}, "mesh/normals");

  Mesh short_colors = cube();
  short_colors.colors = {1, 1, 1, 1};
  expect_scene_error(short_colors, smooth(), "mesh/colors");

  NormalsOptions groups = smooth();
  groups.smoothing_groups = std::vector<uint32_t>(11, 1);
  expect_scene_error(cube(), groups, "normals/smoothing_groups");

  NormalsOptions analytic;
  analytic.mode = NormalsMode::analytic;
  expect_scene_error(cube(), analytic, "normals/mode");
}

TEST(Normals, EmptyMesh) {
  for (NormalsMode mode : {NormalsMode::smooth, NormalsMode::faceted}) {
    NormalsOptions o = crease(30);
    o.mode = mode;
    const ShadedMesh s = build_normals(Mesh{}, o);
    EXPECT_EQ(s.vertex_count(), 0u);
    EXPECT_EQ(s.triangle_count(), 0u);
  }
}

// shade_geometry

TEST(ShadeGeometry, MeshGoesThroughBuildNormals) {
  Object object;
  object.geometry = cube();
  object.normals = crease(30);
  const ShadedMesh s = shade_geometry(object);
  EXPECT_EQ(s.vertex_count(), 24u);
  EXPECT_EQ(s.source_vertex.size(), 24u);
}

// Files are loaded by the request path (api/load_files.h) before shading; a FileGeometry that
// skipped that stage is an error naming where its data was, not a crash. The loaded files' own
// path is in tests/model_files_test.cpp.
TEST(ShadeGeometry, FileGeometryNotLoadedIsAnError) {
  Object object;
  FileGeometry file;
  file.format = FileFormat::stl;
  file.data = "solid x\nendsolid x\n";
  object.geometry = file;
  try {
    shade_geometry(object);
    ADD_FAILURE() << "no SceneError";
  } catch (const SceneError& e) {
    EXPECT_STREQ(e.what(), "the stl file was not loaded before shading");
    EXPECT_EQ(e.field(), "file/data");
  }
}

TEST(ShadeGeometry, LoadedFileMapsSourceVertexToTheFile) {
  // Two triangles over file vertices 7, 3, 5, 9 (the loader's map), smooth: the shaded vertices
  // are the mesh's, and source_vertex names the file's.
  LoadedFileMesh loaded;
  loaded.mesh.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  loaded.mesh.indices = {0, 1, 2, 1, 3, 2};
  loaded.file_vertex = {7, 3, 5, 9};
  FileGeometry file;
  file.loaded = loaded;
  Object object;
  object.geometry = file;
  const ShadedMesh s = shade_geometry(object);
  EXPECT_EQ(s.source_vertex, (std::vector<uint32_t>{7, 3, 5, 9}));
  EXPECT_TRUE(s.vertex_set_changed);
  object.normals.mode = NormalsMode::faceted;
  const ShadedMesh f = shade_geometry(object);
  EXPECT_EQ(f.source_vertex, (std::vector<uint32_t>{7, 3, 5, 3, 9, 5}));
}

Object box_object(NormalsMode mode) {
  Object object;
  object.geometry = Primitive{Box{glm::vec3(2.0f, 4.0f, 6.0f)}};
  object.normals.mode = mode;
  return object;
}

bool is_axis(glm::vec3 n) {
  const glm::vec3 a = glm::abs(n);
  return std::abs(a.x + a.y + a.z - 1.0f) < kTol && std::abs(glm::dot(n, n) - 1.0f) < kTol;
}

TEST(ShadeGeometry, PrimitiveKeepsItsAnalyticNormals) {
  const Mesh tess = tessellate(Box{glm::vec3(2.0f, 4.0f, 6.0f)});
  // "given" on a primitive: its own normals, which are the analytic ones.
  for (NormalsMode mode : {NormalsMode::automatic, NormalsMode::analytic, NormalsMode::given}) {
    const ShadedMesh s = shade_geometry(box_object(mode));
    EXPECT_TRUE(s.vertex_set_changed);
    EXPECT_EQ(s.positions, tess.positions);
    EXPECT_EQ(s.normals, tess.normals);  // as they are
    EXPECT_EQ(s.source_vertex, std::vector<uint32_t>(s.vertex_count(), kNoSourceVertex));
  }
}

TEST(ShadeGeometry, PrimitiveSmoothAndFacetedAreComputed) {
  // A box's faces are flat: computed normals are axis vectors whatever the tessellation, and
  // every vertex lies on the face its normal says (|coordinate| = half the size on that axis).
  const glm::vec3 half(1.0f, 2.0f, 3.0f);
  for (NormalsMode mode : {NormalsMode::smooth, NormalsMode::faceted}) {
    const ShadedMesh s = shade_geometry(box_object(mode));
    EXPECT_TRUE(s.vertex_set_changed);
    ASSERT_GT(s.vertex_count(), 0u);
    EXPECT_EQ(s.source_vertex, std::vector<uint32_t>(s.vertex_count(), kNoSourceVertex));
    for (size_t v = 0; v < s.vertex_count(); ++v) {
      const glm::vec3 n = normal_at(s, v);
      ASSERT_TRUE(is_axis(n)) << "vertex " << v;
      EXPECT_NEAR(glm::dot(position_at(s, v), n), glm::dot(half, glm::abs(n)), kTol);
    }
  }
}

// --- Busy vertices (issue 11): vertices of more than 64 corners are split by a bounded method
// (core/normals.cpp, CornerSplitter) that must give what the pairwise rule gives.

// A small deterministic generator (the tests must not depend on the library's engines).
struct Lcg {
  uint64_t state;
  uint32_t next() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return uint32_t(state >> 33);
  }
  float unit() { return float(next() % 1000000) / 1000000.0f; }  // [0, 1)
};

// A fan of n triangles around vertex 0 at the origin: rim vertex i on the unit circle at height
// height(i), each triangle (0, i, i + 1) (closed when `closed`).
Mesh fan(uint32_t n, const std::function<float(uint32_t)>& height, bool closed = true) {
  Mesh m;
  m.positions = {0, 0, 0};
  for (uint32_t i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    m.positions.insert(m.positions.end(), {float(std::cos(a)), float(std::sin(a)), height(i)});
  }
  for (uint32_t i = 0; i < n; ++i) {
    if (!closed && i + 1 == n) break;
    m.indices.insert(m.indices.end(), {0, 1 + i, 1 + (i + 1) % n});
  }
  return m;
}

// Random triangles over few vertices: every vertex is shared by ~`valence` corners whose faces
// point every way, with some zero-area and repeated-index triangles.
Mesh random_mesh(uint32_t vertices, uint32_t triangles, uint64_t seed) {
  Lcg r{seed};
  Mesh m;
  for (uint32_t v = 0; v < vertices; ++v)
    m.positions.insert(m.positions.end(), {r.unit() - 0.5f, r.unit() - 0.5f, r.unit() - 0.5f});
  for (uint32_t t = 0; t < triangles; ++t) {
    const uint32_t a = r.next() % vertices, b = r.next() % vertices;
    const uint32_t c = t % 17 == 0 ? b : r.next() % vertices;  // some zero-area ones
    m.indices.insert(m.indices.end(), {a, b, c});
  }
  return m;
}

// The bounded method (every vertex through it) against the pairwise rule (every vertex pair by
// pair): the same vertices, made in the same order, for the same corners; normals equal to
// float rounding.
void expect_same_split(const Mesh& m, const NormalsOptions& o, const std::string& what) {
  const ShadedMesh pairwise = detail::build_normals(m, o, SIZE_MAX);
  const ShadedMesh bounded = detail::build_normals(m, o, 0);
  ASSERT_EQ(bounded.vertex_count(), pairwise.vertex_count()) << what;
  EXPECT_EQ(bounded.indices, pairwise.indices) << what;
  EXPECT_EQ(bounded.source_vertex, pairwise.source_vertex) << what;
  EXPECT_EQ(bounded.positions, pairwise.positions) << what;
  size_t bitwise = 0;
  for (size_t v = 0; v < pairwise.vertex_count(); ++v) {
    ASSERT_TRUE(near(normal_at(bounded, v), normal_at(pairwise, v))) << what << " vertex " << v;
    bitwise += normal_at(bounded, v) == normal_at(pairwise, v);
  }
  // Rounding differs only in the last bit, and rarely.
  EXPECT_GE(bitwise, pairwise.vertex_count() * 9 / 10) << what;
}

TEST(Normals, BusyVerticesGiveWhatThePairwiseRuleGives) {
  std::vector<std::pair<std::string, Mesh>> meshes;
  meshes.emplace_back("cube", cube());
  meshes.emplace_back("degenerate", degenerate_mesh());
  meshes.emplace_back("sphere", tessellate(Sphere{1.0f, 40, 2}));
  meshes.emplace_back("cone fan", fan(150, [](uint32_t) { return 0.5f; }));
  meshes.emplace_back("flat fan", fan(
                                      150, [](uint32_t) { return 0.0f; }, false));
  // Two flat halves at an angle (a book), and a wavy rim: runs of faces that share.
  meshes.emplace_back("book", fan(200, [](uint32_t i) { return i < 100 ? 0.0f : 1.0f; }));
  meshes.emplace_back("wavy", fan(300, [](uint32_t i) { return float(std::sin(i * 0.3)); }));
  meshes.emplace_back("random", random_mesh(12, 400, 7));
  for (const auto& [name, m] : meshes) {
    Lcg r{42};
    std::vector<uint32_t> masks(m.triangle_count()), few(m.triangle_count());
    for (uint32_t& g : masks) g = r.next() % 8;  // bits 0-2, some 0
    for (size_t t = 0; t < few.size(); ++t) few[t] = t < few.size() / 2 ? 1u : 6u;
    for (NormalWeighting w :
         {NormalWeighting::uniform, NormalWeighting::area, NormalWeighting::angle}) {
      for (float angle : {0.0f, 10.0f, 30.0f, 60.0f, 90.0f, 135.0f, 180.0f}) {
        NormalsOptions o = crease(angle);
        o.weighting = w;
        expect_same_split(m, o, name + " crease " + std::to_string(angle));
        o.smoothing_groups = masks;
        expect_same_split(m, o, name + " crease + groups " + std::to_string(angle));
      }
      NormalsOptions o = smooth(w);
      o.smoothing_groups = masks;
      expect_same_split(m, o, name + " groups");
      o.smoothing_groups = few;
      expect_same_split(m, o, name + " two groups");
      o.smoothing_groups = std::vector<uint32_t>(m.triangle_count(), 0);
      expect_same_split(m, o, name + " groups 0");
    }
  }
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Faces (0, a_i, b_i) around vertex 0 at the origin, face i with unit normal normals[i]: a_i and
// b_i are unit vectors perpendicular to it, so every face is large and its normal exact to float
// rounding, however many there are (a fan of 10^6 thin triangles has noisy normals).
Mesh star(const std::vector<glm::dvec3>& normals) {
  Mesh m;
  m.positions = {0, 0, 0};
  for (const glm::dvec3& n : normals) {
    const glm::dvec3 a = glm::normalize(
        glm::cross(n, std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
    const glm::dvec3 b = glm::cross(n, a);  // a x b = n: counter-clockwise about n
    const auto first = uint32_t(m.positions.size() / 3);
    m.positions.insert(m.positions.end(),
                       {float(a.x), float(a.y), float(a.z), float(b.x), float(b.y), float(b.z)});
    m.indices.insert(m.indices.end(), {0, first, first + 1});
  }
  return m;
}

// Unit normals leaning 45 degrees from +z at azimuths 2 pi (i + 1/2) / n, as on the pole of a
// sphere of 2 rings. Two of them are within 30 degrees of each other when their azimuths differ
// by at most d = acos(2 cos 30 - 1) = 42.9 degrees, and the mean of those within d of azimuth phi
// is along (sin(d)/d cos(phi), sin(d)/d sin(phi), 1).
glm::dvec3 leaning(uint32_t i, uint32_t n) {
  const double phi = 2 * std::numbers::pi * (i + 0.5) / n;
  return glm::dvec3(std::cos(phi), std::sin(phi), 1.0) / std::sqrt(2.0);
}
glm::vec3 window_mean(uint32_t i, uint32_t n) {
  const double d = std::acos(2 * std::cos(std::numbers::pi / 6) - 1), k = std::sin(d) / d;
  const double phi = 2 * std::numbers::pi * (i + 0.5) / n;
  return glm::normalize(glm::dvec3(k * std::cos(phi), k * std::sin(phi), 1));
}

TEST(Normals, CreaseAtAVertexOfAMillionFacesIsNearLinear) {
  // Pairwise, each of the 10^6 corners compared with every other face: 10^12 steps.
  const uint32_t n = 1000000;
  std::vector<glm::dvec3> normals(n);
  for (uint32_t i = 0; i < n; ++i) normals[i] = leaning(i, n);
  const Mesh m = star(normals);
  const auto start = std::chrono::steady_clock::now();
  const ShadedMesh s = build_normals(m, crease(30));
  std::printf("crease 30 at a vertex of 10^6 faces: %.2f s\n", seconds_since(start));
  // Each corner at the centre its own vertex (its window of faces is its own), as are the
  // corners a_i, b_i of one face each.
  EXPECT_EQ(s.vertex_count(), size_t{3} * n);
  for (uint32_t i : {0u, 1u, 250000u, 777777u, 999999u}) {
    const glm::vec3 got = normal_at(s, s.indices[3 * i]);
    EXPECT_LT(glm::length(got - window_mean(i, n)), 1e-5f) << i << ": " << str(got);
  }
}

TEST(Normals, CreaseAtThePoleOfASphereOfAMillionSegmentsIsNearLinear) {
  // The case: a sphere of 2 rings, two pole fans of 10^6 faces on the equator. The
  // equator's float positions (6e-6 apart) make each face's normal a little noisy, and corners
  // next to each other can then include the same faces; each pole corner is near the window mean
  // of the normals above.
  const uint32_t n = 1000000;
  const Mesh m = tessellate(Sphere{1.0f, int(n), 2});
  const auto start = std::chrono::steady_clock::now();
  const ShadedMesh s = build_normals(m, crease(30));
  std::printf("crease 30 on a sphere of 10^6 segments, 2 rings: %.2f s\n", seconds_since(start));
  // Each equator vertex: one vertex for its 2 north faces, one for its 2 south ones.
  size_t equator = 0;
  for (uint32_t v : s.source_vertex) equator += v != 0 && v != n + 1;
  EXPECT_EQ(equator, size_t{2} * n);
  for (uint32_t i : {0u, 1u, 250000u, 777777u, 999999u}) {
    const glm::vec3 got = normal_at(s, s.indices[3 * i]);
    EXPECT_LT(glm::length(got - window_mean(i, n)), 1e-2f) << i << ": " << str(got);
  }
}

TEST(Normals, SmoothingGroupsAtAVertexOfAMillionFacesAreNearLinear) {
  // The faces of the star above in 8 sectors of 45 degrees; those of sector k have bits k and
  // k + 1 (mod 8): they share with the faces of sectors k - 1, k and k + 1. The centre gets one
  // vertex per sector (the corners of one sector include the same faces).
  const uint32_t n = 1000000;
  std::vector<glm::dvec3> normals(n);
  for (uint32_t i = 0; i < n; ++i) normals[i] = leaning(i, n);
  const Mesh m = star(normals);
  std::vector<uint32_t> masks(n);
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t k = uint32_t(uint64_t{i} * 8 / n);
    masks[i] = (1u << k) | (1u << ((k + 1) % 8));
  }
  NormalsOptions o = smooth();
  o.smoothing_groups = masks;
  auto start = std::chrono::steady_clock::now();
  ShadedMesh s = build_normals(m, o);
  std::printf("smoothing groups at a vertex of 10^6 faces: %.2f s\n", seconds_since(start));
  EXPECT_EQ(s.vertex_count(), size_t{2} * n + 8);
  // Sector 2 (azimuths 90-135 degrees) shares with sectors 1-3, 45-180 degrees: the mean is
  // along (sin(d)/d cos(112.5), sin(d)/d sin(112.5), 1) with d = 67.5 degrees.
  const double d = 3 * std::numbers::pi / 8, k = std::sin(d) / d, phi = 5 * std::numbers::pi / 8;
  const glm::vec3 sector2 = glm::normalize(glm::dvec3(k * std::cos(phi), k * std::sin(phi), 1));
  EXPECT_LT(glm::length(normal_at(s, s.indices[3 * (n / 4 + 10)]) - sector2), 1e-5f);
  // With a 30 degree crease as well, a corner includes the faces within 42.9 degrees of
  // azimuth that are also in its sector or the next ones: every centre corner its own vertex.
  o.crease_angle = 30.0f;
  start = std::chrono::steady_clock::now();
  s = build_normals(m, o);
  std::printf("smoothing groups and crease at a vertex of 10^6 faces: %.2f s\n",
              seconds_since(start));
  EXPECT_EQ(s.vertex_count(), size_t{3} * n);
  // In the middle of a sector, the crease is what limits: the window mean.
  const uint32_t middle = n / 8 * 2 + n / 16;
  EXPECT_LT(glm::length(normal_at(s, s.indices[3 * middle]) - window_mean(middle, n)), 1e-5f);
}

TEST(Normals, AVertexTooVariedToSplitInBoundedTimeIsRefused) {
  // 10^5 faces at one vertex with normals spread densely over a wide cap (no surface has that):
  // the edge of every corner's crease cone crosses thousands of them, and the per-corner rule
  // would take ~10^5^1.5 steps. Refused in a fraction of a second, with the field to blame.
  Lcg r{3};
  std::vector<glm::dvec3> normals(100000);
  for (glm::dvec3& v : normals) v = glm::normalize(glm::dvec3(r.unit() - 0.5, r.unit() - 0.5, 0.5));
  const Mesh m = star(normals);
  auto start = std::chrono::steady_clock::now();
  expect_scene_error(m, crease(30), "normals/crease_angle");
  std::printf("dense normals refused in %.2f s\n", seconds_since(start));
  // 10^5 different smoothing groups at one vertex: each corner would test every mask.
  NormalsOptions o = smooth();
  o.smoothing_groups = std::vector<uint32_t>(normals.size());
  for (uint32_t& g : *o.smoothing_groups) g = r.next() | 1u << 31;
  start = std::chrono::steady_clock::now();
  expect_scene_error(m, o, "normals/smoothing_groups");
  std::printf("10^5 masks refused in %.2f s\n", seconds_since(start));
  // A few thousand such faces are split (every vertex has room for ~4M steps), as pair by pair.
  normals.resize(4000);
  expect_same_split(star(normals), crease(30), "4000 dense normals");
}

}  // namespace
}  // namespace lightcast
