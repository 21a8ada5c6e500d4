// What Embree sees of an object: triangles paired into quads (and mapped back exactly to the
// mesh's triangles and vertex weights), and the triangles the view frustum leaves out.
#include "core/render_objects.h"

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "core/embree_device.h"

namespace lightcast {
namespace {

// An object whose shaded mesh is given directly, in eye space (eye positions = positions).
struct TestObject {
  Object object;
  ObjectVertexColors lit;
  RenderObject ro;

  TestObject(std::vector<float> positions, std::vector<uint32_t> indices) {
    auto mesh = std::make_shared<ShadedMesh>();
    mesh->positions = positions;
    mesh->indices = std::move(indices);
    lit.mesh = std::move(mesh);
    lit.eye_positions.assign(positions.begin(), positions.end());
    lit.eye_positions.push_back(0.0f);  // Embree's 16-byte read at the last vertex
    ro.object = &object;
    ro.lit = &lit;
  }
  glm::vec3 vertex(uint32_t i) const {
    return glm::vec3(lit.mesh->positions[3 * i], lit.mesh->positions[3 * i + 1],
                     lit.mesh->positions[3 * i + 2]);
  }
};

// Rotations of a triangle's vertex list: (a, b, c) -> (b, c, a) -> (c, a, b).
std::vector<uint32_t> rotated(uint32_t a, uint32_t b, uint32_t c, int r) {
  const uint32_t v[3] = {a, b, c};
  return {v[r % 3], v[(r + 1) % 3], v[(r + 2) % 3]};
}

// A row of 3 unit squares in the plane z = -2, two CCW triangles each, every square's triangles
// listed with different rotations of their vertex lists (so every pairing rotation occurs), then
// one lone triangle above them.
TestObject square_row() {
  std::vector<float> p;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 4; ++i) p.insert(p.end(), {float(i), float(j), -2.0f});
  p.insert(p.end(), {0.0f, 2.0f, -2.0f});  // vertex 8: the lone triangle's apex
  std::vector<uint32_t> idx;
  for (uint32_t i = 0; i < 3; ++i) {
    const uint32_t a = i, b = i + 1, c = i + 4, d = i + 5;  // a b along the bottom, c d above
    const auto t1 = rotated(a, b, d, static_cast<int>(i));
    const auto t2 = rotated(a, d, c, static_cast<int>(i + 1));
    idx.insert(idx.end(), t1.begin(), t1.end());
    idx.insert(idx.end(), t2.begin(), t2.end());
  }
  idx.insert(idx.end(), {4, 5, 8});
  return TestObject(p, idx);
}

TEST(RenderObjects, NeighbouringTrianglesBecomeQuads) {
  TestObject t = square_row();
  prepare_render_object(t.ro, glm::mat4(1.0f), RenderNeeds{}, false);
  ASSERT_TRUE(t.ro.quads);
  ASSERT_EQ(t.ro.quad_list.size(), 4u);  // three squares, one lone triangle
  for (uint32_t q = 0; q < 3; ++q) {
    EXPECT_EQ(t.ro.quad_list[q].pair.first, 2 * q);
    EXPECT_EQ(t.ro.quad_list[q].pair.second, 2 * q + 1);
  }
  EXPECT_EQ(t.ro.quad_list[3].pair.first, 6u);
  EXPECT_EQ(t.ro.quad_list[3].pair.second, kNoTriangle);
}

// A ray straight down -z through a point of each triangle: Embree's hit, mapped back, names that
// triangle and weights that reproduce the point.
TEST(RenderObjects, QuadHitsMapBackToTheTriangleAndItsWeights) {
  TestObject t = square_row();
  prepare_render_object(t.ro, glm::mat4(1.0f), RenderNeeds{}, false);
  ASSERT_TRUE(t.ro.quads);
  const std::vector<RenderObject> objects = {t.ro};
  const EmbreeScene owned = build_embree_scene(embree_device(), objects);
  RTCScene scene = owned.get();
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  const glm::vec3 weights[] = {{0.2f, 0.3f, 0.5f}, {0.6f, 0.3f, 0.1f}, {0.15f, 0.7f, 0.15f}};
  for (uint32_t tri = 0; tri < t.lit.mesh->triangle_count(); ++tri)
    for (const glm::vec3& w : weights) {
      const uint32_t* v = &t.lit.mesh->indices[3 * tri];
      const glm::vec3 p = w.x * t.vertex(v[0]) + w.y * t.vertex(v[1]) + w.z * t.vertex(v[2]);
      RTCRayHit rh{};
      rh.ray = {p.x, p.y, 0.0f, 0.0f, 0.0f, 0.0f, -1.0f, 0.0f, 10.0f, 0xFFFFFFFFu, 0, 0};
      rh.hit.geomID = rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &context, &rh);
      ASSERT_EQ(rh.hit.geomID, 0u) << "triangle " << tri;
      const MeshHit hit = t.ro.hit(rh.hit.primID, rh.hit.u, rh.hit.v);
      EXPECT_EQ(hit.triangle, tri);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(hit.v[k], v[k]) << "triangle " << tri;
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(hit.weights[k], w[k], 2e-6f) << "triangle " << tri;
    }
}

TEST(RenderObjects, TrianglesThatDoNotPairStayTriangles) {
  // Three separate triangles: nothing pairs, so Embree gets triangles.
  TestObject t(
      {0, 0, -2, 1, 0, -2, 0, 1, -2, 3, 0, -2, 4, 0, -2, 3, 1, -2, 6, 0, -2, 7, 0, -2, 6, 1, -2},
      {0, 1, 2, 3, 4, 5, 6, 7, 8});
  prepare_render_object(t.ro, glm::mat4(1.0f), RenderNeeds{}, false);
  EXPECT_FALSE(t.ro.quads);
  EXPECT_FALSE(t.ro.subset);
  const MeshHit hit = t.ro.hit(1, 0.25f, 0.5f);
  EXPECT_EQ(hit.triangle, 1u);
  EXPECT_EQ(std::vector<uint32_t>(hit.v, hit.v + 3), (std::vector<uint32_t>{3, 4, 5}));
}

TEST(RenderObjects, FrustumCullingKeepsWhatRaysCanHit) {
  // gluPerspective(90 degrees, square): the frustum at depth z is |x|, |y| <= -z.
  const glm::mat4 projection = glm::perspective(glm::radians(90.0f), 1.0f, 1.0f, 100.0f);
  ASSERT_TRUE(frustum_cull_valid(projection));
  EXPECT_FALSE(frustum_cull_valid(-projection));  // w < 0 along the rays: no plane test holds
  TestObject t(
      {// 0: inside
       -0.5f, -0.5f, -5, 0.5f, -0.5f, -5, 0, 0.5f, -5,
       // 1: left of the frustum (x < z at z = -5)
       -9, 0, -5, -7, 0, -5, -8, 1, -5,
       // 2: crossing the left plane, its vertices all outside but on different sides
       -9, -1, -5, 9, -1, -5, 0, 20, -5,
       // 3: behind the eye
       -1, -1, 3, 1, -1, 3, 0, 1, 3,
       // 4: beyond the far plane
       -1, -1, -200, 1, -1, -200, 0, 1, -200,
       // 5: nearer than the near plane
       -0.1f, -0.1f, -0.5f, 0.1f, -0.1f, -0.5f, 0, 0.1f, -0.5f},
      {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17});
  prepare_render_object(t.ro, projection, RenderNeeds{}, true);
  ASSERT_TRUE(t.ro.subset);
  EXPECT_FALSE(t.ro.quads);
  EXPECT_EQ(t.ro.prim_to_triangle, (std::vector<uint32_t>{0, 2}));
  EXPECT_EQ(t.ro.kept_indices, (std::vector<uint32_t>{0, 1, 2, 6, 7, 8}));
  const MeshHit hit = t.ro.hit(1, 0.25f, 0.5f);
  EXPECT_EQ(hit.triangle, 2u);
  EXPECT_EQ(std::vector<uint32_t>(hit.v, hit.v + 3), (std::vector<uint32_t>{6, 7, 8}));
}

// Found by fuzz/request_fuzz (fuzz/regressions/request/): Embree 3.13's two-level builder failed
// an assertion and aborted the process on objects that were only triangles without extent: their
// corners at one point, or apart by denormals only, which Embree's bounds flush to zero.
TEST(RenderObjects, HasExtentReadsDenormalsAsZero) {
  const float o[3] = {0, 0, 0}, p[3] = {1, 0, 0}, q[3] = {0, 1, 0};
  EXPECT_TRUE(has_extent(o, p, q));
  EXPECT_FALSE(has_extent(p, p, p));
  const float tiny = FLT_MIN / 2;  // denormal
  const float dx[3] = {tiny, 0, 0}, dy[3] = {0, -tiny, 0};
  EXPECT_FALSE(has_extent(o, dx, dy));
  // -tiny and +tiny are 2 * tiny = FLT_MIN apart, but both read as zero.
  const float mx[3] = {-tiny, 0, 0}, px[3] = {tiny, 0, 0};
  EXPECT_FALSE(has_extent(mx, px, o));
  // Two normal floats closer than FLT_MIN: their difference is denormal, flushed by Embree.
  const float n1[3] = {2 * FLT_MIN, 0, 0}, n2[3] = {2.5f * FLT_MIN, 0, 0};
  EXPECT_FALSE(has_extent(n1, n2, n1));
  const float n3[3] = {3 * FLT_MIN, 0, 0};
  EXPECT_TRUE(has_extent(n1, n3, n1));
  const float far1[3] = {1e30f, 5, 5}, far2[3] = {1e30f, 5, 5.5f};
  EXPECT_TRUE(has_extent(far1, far2, far1));
  const float nan[3] = {NAN, 0, 0};
  EXPECT_FALSE(has_extent(nan, nan, nan));
}

TEST(RenderObjects, TrianglesWithoutExtentAreLeftOut) {
  TestObject t({0, 0, -2, 0, 0, -2, 0, 0, -2, 1, 0, -2, 0, 1, -2}, {0, 1, 2, 0, 3, 4});
  prepare_render_object(t.ro, glm::mat4(1.0f), RenderNeeds{}, false);
  ASSERT_TRUE(t.ro.subset);
  EXPECT_EQ(t.ro.prim_to_triangle, (std::vector<uint32_t>{1}));
  EXPECT_EQ(t.ro.kept_indices, (std::vector<uint32_t>{0, 3, 4}));

  // The fuzzer's case: two objects, each a triangle at the origin spanning 5.8e-39 (denormal).
  const float d = 5.831554e-39f;
  TestObject a({1, 1, -2, 1, 1, -2, 1, 1, -2}, {0, 1, 2}),
      b({0, 0, 0, d, 0, 0, 0, d, 0, d, d, 0}, {0, 1, 2, 2, 1, 3});
  std::vector<RenderObject> objects;
  for (TestObject* o : {&a, &b}) {
    prepare_render_object(o->ro, glm::mat4(1.0f), RenderNeeds{}, false);
    EXPECT_TRUE(o->ro.subset);
    EXPECT_TRUE(o->ro.kept_indices.empty());
    EXPECT_TRUE(o->ro.quad_list.empty());
    objects.push_back(o->ro);
  }
  objects.push_back(objects.back());
  const EmbreeScene owned = build_embree_scene(embree_device(), objects);
  RTCScene scene = owned.get();
  ASSERT_NE(scene, nullptr);
}

}  // namespace
}  // namespace lightcast
