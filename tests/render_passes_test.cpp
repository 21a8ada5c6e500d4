// The image passes of core/render_passes.h on scenes whose answers follow from the spec by hand:
// a square facing the camera (glFrustum's depth, the eye distance, the face normal, which side
// two-sided lighting flips), the sample the passes take with several samples, and that asking for
// passes leaves the colour image bit for bit as it was.
#include "core/render_passes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>

#include "core/render.h"
#include "core/sample_pattern.h"

namespace lightcast {
namespace {

// A 2 x 2 square in the plane z = z0 facing +z (counter-clockwise seen from +z), in front of the
// default camera at (0, 0, 5) looking down -z; 33 x 33 pixels so that the centre pixel's ray is the
// axis.
Scene square_scene(float z0 = 0.0f) {
  Scene s;
  s.image.width = s.image.height = 33;
  Mesh m;
  m.positions = {-1, -1, z0, 1, -1, z0, 1, 1, z0, -1, 1, z0};
  m.indices = {0, 1, 2, 0, 2, 3};
  Object o;
  o.name = "square";
  o.geometry = m;
  s.objects.push_back(o);
  Light l;
  s.lights.push_back(l);
  return s;
}

PassImages passes_of(const Scene& s, Image* color = nullptr) {
  PassImages p;
  p.wanted.depth = p.wanted.distance = p.wanted.normal = p.wanted.object_id = true;
  Image image = render(s, nullptr, {}, nullptr, &p);
  if (color) *color = std::move(image);
  return p;
}

size_t centre(const PassImages& p) {
  return size_t(p.height / 2) * p.width + p.width / 2;
}

glm::vec3 normal_at(const PassImages& p, size_t i) {
  return glm::vec3(p.normal[3 * i], p.normal[3 * i + 1], p.normal[3 * i + 2]);
}

TEST(RenderPasses, DepthIsGlFrustumsWindowZ) {
  const Scene s = square_scene();
  const PassImages p = passes_of(s);
  // glFrustum (GL 2.1 section 2.11.2): z_clip = -(f+n)/(f-n) z_e - 2fn/(f-n), w_clip = -z_e; the
  // square lies at z_e = -5 under the default camera (n = 0.1, f = 1000).
  const double n = 0.1, f = 1000.0, ze = -5.0;
  const double z_ndc = (-(f + n) / (f - n) * ze - 2.0 * f * n / (f - n)) / -ze;
  const double expected = 0.5 * z_ndc + 0.5;
  EXPECT_NEAR(p.depth[centre(p)], expected, 1e-7);
  EXPECT_NEAR(p.distance[centre(p)], 5.0, 1e-5);
  EXPECT_EQ(p.object_id[centre(p)], 1u);
  EXPECT_EQ(normal_at(p, centre(p)), glm::vec3(0, 0, 1));
  // The corner pixel sees nothing: cleared depth 1, infinite distance, no normal, id 0.
  EXPECT_EQ(p.depth[0], 1.0f);
  EXPECT_EQ(p.distance[0], std::numeric_limits<float>::infinity());
  EXPECT_EQ(normal_at(p, 0), glm::vec3(0.0f));
  EXPECT_EQ(p.object_id[0], 0u);
}

TEST(RenderPasses, DistanceIsFromTheEyeOrTheEyePlane) {
  Scene s = square_scene();
  s.camera.fov_y = 30.0f;
  PassImages p = passes_of(s);
  // Pixel (x, y) off the axis: the ray to the plane z_e = -5 is longer than 5 by 1 / cos.
  const int x = 22, y = 16;
  const double tan_half = std::tan(glm::radians(15.0));
  const double ndc_x = 2.0 * (x + 0.5) / 33 - 1.0;
  const double ex = ndc_x * tan_half * 5.0;  // eye-space x at z = -5 (aspect 1)
  EXPECT_NEAR(p.distance[size_t(y) * 33 + x], std::sqrt(25.0 + ex * ex), 1e-5);
  // Orthographic: -z_e everywhere on the square.
  s.camera.projection = ProjectionKind::orthographic;
  s.camera.height = 4.0f;
  p = passes_of(s);
  EXPECT_NEAR(p.distance[size_t(y) * 33 + x], 5.0, 1e-5);
  EXPECT_NEAR(p.distance[centre(p)], 5.0, 1e-5);
}

TEST(RenderPasses, FlatNormalIsTheFaceNormalTwoSidedFlipsBackFaces) {
  Scene s = square_scene();
  s.shading = Shading::flat;
  // Given vertex normals tilted away: flat shading shows the face's, not theirs.
  auto& m = std::get<Mesh>(s.objects[0].geometry);
  for (int v = 0; v < 4; ++v) m.normals.insert(m.normals.end(), {0.6f, 0.0f, 0.8f});
  s.objects[0].normals.mode = NormalsMode::given;
  PassImages p = passes_of(s);
  EXPECT_NEAR(glm::distance(normal_at(p, centre(p)), glm::vec3(0, 0, 1)), 0.0f, 1e-6f);
  // Gouraud shows the (interpolated) vertex normals instead.
  s.shading = Shading::gouraud;
  p = passes_of(s);
  EXPECT_NEAR(glm::distance(normal_at(p, centre(p)), glm::vec3(0.6f, 0, 0.8f)), 0.0f, 1e-6f);
  // Clockwise front faces: the square seen from +z is a back face. One-sided lighting shows the
  // normal as it is; two-sided lighting lights it with -n and shows that.
  s.shading = Shading::flat;
  s.objects[0].front_face = FrontFace::cw;
  p = passes_of(s);
  EXPECT_NEAR(glm::distance(normal_at(p, centre(p)), glm::vec3(0, 0, -1)), 0.0f, 1e-6f);
  s.lighting.two_side = true;
  p = passes_of(s);
  EXPECT_NEAR(glm::distance(normal_at(p, centre(p)), glm::vec3(0, 0, 1)), 0.0f, 1e-6f);
  s.shading = Shading::phong;
  p = passes_of(s);
  EXPECT_NEAR(glm::distance(normal_at(p, centre(p)), glm::vec3(-0.6f, 0, -0.8f)), 0.0f, 1e-6f);
}

TEST(RenderPasses, ObjectIdIsTheIndexPlusOne) {
  Scene s = square_scene();
  Object behind = s.objects[0];
  behind.name = "behind";
  behind.model = glm::scale(glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, -1)), glm::vec3(3.0f));
  s.objects.push_back(behind);
  const PassImages p = passes_of(s);
  EXPECT_EQ(p.object_id[centre(p)], 1u);  // the front square covers the centre
  EXPECT_EQ(p.object_id[0], 2u);          // the larger square behind fills the corner
}

TEST(RenderPasses, SeveralSamplesTakeTheOneNearestTheCentre) {
  // Hand-computed from sample_pattern.h: 1 sample is the centre; 4 are the quarter points (all
  // as near: the first); 5 are 3 on the top row and 2 below (the top row's middle, index 1);
  // 9 include the centre (index 4).
  EXPECT_EQ(pass_sample(sample_offsets(1)), 0);
  EXPECT_EQ(pass_sample(sample_offsets(4)), 0);
  EXPECT_EQ(pass_sample(sample_offsets(5)), 1);
  EXPECT_EQ(pass_sample(sample_offsets(9)), 4);
  // A pixel on the square's left edge: its colour is blended, its passes are one sample's.
  Scene s = square_scene();
  s.image.samples = 4;
  s.image.background = Color(0.0f, 0.0f, 0.0f, 0.0f);  // alpha shows the coverage
  s.camera.projection = ProjectionKind::orthographic;
  s.camera.height = 33.0f / 8.0f;  // 8 pixels a unit: x = -1 is the left edge of pixel 8.5 - 8
  Image color;
  const PassImages p = passes_of(s, &color);
  // Pixel 8 spans x in [-1.0625, -0.9375]: samples at 1/4 (outside) and 3/4 (inside).
  const size_t i = size_t(16) * 33 + 8;
  EXPECT_GT(color.rgba[4 * i + 3], 0.4f);
  EXPECT_LT(color.rgba[4 * i + 3], 0.6f);
  // Sample 0 (x offset 1/4) misses: the pixel is background in every pass.
  EXPECT_EQ(p.object_id[i], 0u);
  EXPECT_EQ(p.depth[i], 1.0f);
  EXPECT_EQ(normal_at(p, i), glm::vec3(0.0f));
}

TEST(RenderPasses, ColourIsUnchangedByPasses) {
  for (Shading shading : {Shading::flat, Shading::gouraud, Shading::phong})
    for (int samples : {1, 4}) {
      Scene s = square_scene();
      s.shading = shading;
      s.image.samples = samples;
      s.lighting.two_side = samples == 4;
      const Image plain = render(s);
      Image with;
      passes_of(s, &with);
      ASSERT_EQ(plain.rgba.size(), with.rgba.size());
      EXPECT_EQ(std::memcmp(plain.rgba.data(), with.rgba.data(), plain.rgba.size() * 4), 0);
    }
}

TEST(RenderPasses, RegionPassesAreTheFramesCrop) {
  Scene s = square_scene();
  const PassImages full = passes_of(s);
  s.image.region = Region{5, 7, 30, 20};
  const PassImages crop = passes_of(s);
  ASSERT_EQ(crop.width, 25);
  ASSERT_EQ(crop.height, 13);
  for (int y = 0; y < 13; ++y)
    for (int x = 0; x < 25; ++x) {
      const size_t a = size_t(y) * 25 + x, b = size_t(y + 7) * 33 + x + 5;
      EXPECT_EQ(crop.depth[a], full.depth[b]);
      EXPECT_EQ(crop.object_id[a], full.object_id[b]);
    }
}

// A frame shaded from a kept trace (the relighting cache) has the passes of the traced one.
TEST(RenderPasses, CachedVisibilityGivesTheSamePasses) {
  Scene s = square_scene();
  s.lighting.two_side = true;
  s.objects[0].front_face = FrontFace::cw;
  VisibilityReuse keep;
  keep.keep = true;
  PassImages traced;
  traced.wanted.depth = traced.wanted.normal = traced.wanted.object_id = true;
  render(s, nullptr, {}, &keep, &traced);
  ASSERT_TRUE(keep.made);
  VisibilityReuse cached;
  cached.cached = keep.made;
  PassImages shaded;
  shaded.wanted = traced.wanted;
  RenderStats stats;
  render(s, &stats, {}, &cached, &shaded);
  EXPECT_EQ(stats.rays, 0u);  // nothing traced
  EXPECT_EQ(traced.depth, shaded.depth);
  EXPECT_EQ(traced.normal, shaded.normal);
  EXPECT_EQ(traced.object_id, shaded.object_id);
  // The generated normal is (0, 0, 1) (counter-clockwise winding); with clockwise front faces
  // the square is a back face, lit (and shown) with -n.
  EXPECT_EQ(normal_at(shaded, centre(shaded)), glm::vec3(0, 0, -1));
}

}  // namespace
}  // namespace lightcast
