// The renderer against the lighting equation and against itself (regions, threads).
#include "core/render.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "core/camera.h"
#include "core/lighting.h"

namespace lightcast {
namespace {

// A quad of two CCW triangles in the plane z = 0 (facing +z), corners (+-s, +-s).
Mesh quad(float s, glm::vec3 normal = {0, 0, 1}) {
  Mesh m;
  m.positions = {-s, -s, 0, s, -s, 0, s, s, 0, -s, s, 0};
  m.indices = {0, 1, 2, 0, 2, 3};
  for (int i = 0; i < 4; ++i) m.normals.insert(m.normals.end(), {normal.x, normal.y, normal.z});
  return m;
}

Scene base_scene(int w, int h) {
  Scene s;
  s.image.width = w;
  s.image.height = h;
  s.image.background = Color(0.1f, 0.2f, 0.3f, 0.5f);
  s.camera.position = {0, 0, 5};
  return s;
}

Object object_with(Geometry g) {
  Object o;
  o.geometry = std::move(g);
  return o;
}

TEST(Render, BackgroundWhereNothingIsHit) {
  Scene s = base_scene(8, 6);
  const Image img = render(s);
  ASSERT_EQ(img.width, 8);
  ASSERT_EQ(img.height, 6);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 8; ++x) {
      const float* p = img.pixel(x, y);
      EXPECT_EQ(p[0], 0.1f);
      EXPECT_EQ(p[1], 0.2f);
      EXPECT_EQ(p[2], 0.3f);
      EXPECT_EQ(p[3], 0.5f);
    }
}

TEST(Render, SphereCentrePixelIsTheEquationAtThatPoint) {
  // Camera on +z looking at a sphere whose pole (0,0,1) is a vertex with normal (0,0,1): the ray
  // through the centre of pixel (32, 32) of a 65x65 image is the view axis and hits it.
  Scene s = base_scene(65, 65);
  s.shading = Shading::phong;
  s.lighting.local_viewer = true;
  Light l;
  l.position = {2, 3, 4, 1};
  l.attenuation = {1, 0.05f, 0.01f};
  s.lights = {l};
  Object o = object_with(Primitive{Sphere{}});
  o.material.specular = Color(0.8f, 0.8f, 0.8f, 1);
  o.material.shininess = 30;
  s.objects = {o};
  const Image img = render(s);
  const LightingContext ctx = prepare_lighting(s.lighting, s.lights, view_matrix(s.camera));
  const Color expected = light_vertex(ctx, o.material, {0, 0, -4}, {0, 0, 1});
  const float* p = img.pixel(32, 32);
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(p[c], expected[c], 1e-4f) << c;
  // The corners are background.
  EXPECT_EQ(img.pixel(0, 0)[0], 0.1f);
}

TEST(Render, NoCracksAlongSharedEdges) {
  // The pole of a 64-segment sphere at the image centre: its 45-degree meridian edges pass through
  // the exact centres of the diagonal pixels, where a non-watertight intersector misses both
  // triangles. Silhouette radius: tan(asin(1.2/5)) / tan(20 deg) * 256 = 174 pixels.
  Scene s = base_scene(512, 512);
  s.camera.fov_y = 40;
  s.lights = {Light{}};
  s.objects = {object_with(Primitive{Sphere{1.2f, 64, 32}})};
  const Image img = render(s);
  int holes = 0;
  for (int y = 0; y < 512; ++y)
    for (int x = 0; x < 512; ++x)
      if ((x - 255.5f) * (x - 255.5f) + (y - 255.5f) * (y - 255.5f) < 165.0f * 165.0f &&
          img.pixel(x, y)[3] == 0.5f)  // the background's alpha
        ++holes;
  EXPECT_EQ(holes, 0);
}

TEST(Render, PhongHasTheHighlightInsideALargeTriangleGouraudAndFlatDoNot) {
  // A 4x4 quad facing the camera, a light just above its centre, a tight highlight: the corner
  // vertices see almost no specular, the middle of the quad the full highlight.
  Scene s = base_scene(33, 33);
  s.camera.position = {0, 0, 3};
  Light l;
  l.position = {0, 0, 0.5f, 1};
  l.diffuse = Color(0, 0, 0, 1);
  s.lights = {l};
  Object o = object_with(quad(2));
  o.material = Material{};
  o.material.ambient = o.material.diffuse = Color(0, 0, 0, 1);
  o.material.specular = Color(1, 1, 1, 1);
  o.material.shininess = 50;
  s.objects = {o};
  float centre[3];
  for (Shading sh : {Shading::flat, Shading::gouraud, Shading::phong}) {
    s.shading = sh;
    centre[static_cast<int>(sh)] = render(s).pixel(16, 16)[0];
  }
  // Phong: the centre sees n = L = h: specular 1. The corners: n.h = cos(half the angle to the
  // light) with L at atan(2.83/0.5) = 80 deg: cos(40 deg)^50 ~ 1.6e-6.
  EXPECT_NEAR(centre[static_cast<int>(Shading::phong)], 1.0f, 1e-3f);
  EXPECT_LT(centre[static_cast<int>(Shading::gouraud)], 0.01f);
  EXPECT_LT(centre[static_cast<int>(Shading::flat)], 0.01f);
}

TEST(Render, FlatAverageAndProvokingVertex) {
  // One triangle with vertex colours tracked as emission, no lights and no ambient: the lit
  // vertex colours are exactly the mesh colours.
  Scene s = base_scene(31, 31);
  s.lighting.ambient = Color(0, 0, 0, 1);
  s.shading = Shading::flat;
  Mesh m;
  m.positions = {-2, -2, 0, 2, -2, 0, 0, 2, 0};
  m.colors = {0.9f, 0, 0, 1, 0, 0.6f, 0, 1, 0, 0, 0.3f, 1};
  Object o = object_with(m);
  o.material.diffuse = o.material.ambient = Color(0, 0, 0, 1);
  o.color_material = ColorMaterial::emission;
  s.objects = {o};
  const Image first = render(s);
  const float* avg = first.pixel(15, 15);
  EXPECT_NEAR(avg[0], 0.3f, 1e-6f);
  EXPECT_NEAR(avg[1], 0.2f, 1e-6f);
  EXPECT_NEAR(avg[2], 0.1f, 1e-6f);
  s.objects[0].flat_color = FlatColor::provoking;
  const Image img = render(s);
  EXPECT_NEAR(img.pixel(15, 15)[0], 0.0f, 1e-6f);
  EXPECT_NEAR(img.pixel(15, 15)[2], 0.3f, 1e-6f);  // the last vertex's colour
}

TEST(Render, RegionIsTheSameWindowOfTheFullFrame) {
  Scene s = base_scene(97, 61);
  s.shading = Shading::phong;
  s.image.samples = 4;
  Light l;
  l.position = {1, 2, 3, 1};
  s.lights = {l};
  Object o = object_with(Primitive{Torus{}});
  o.model = glm::rotate(glm::mat4(1.0f), 0.7f, glm::vec3(1, 0.3f, 0));
  o.material.specular = Color(1, 1, 1, 1);
  o.material.shininess = 12;
  s.objects = {o};
  const Image full = render(s);
  s.image.region = Region{13, 7, 71, 50};
  const Image part = render(s);
  ASSERT_EQ(part.width, 58);
  ASSERT_EQ(part.height, 43);
  for (int y = 0; y < part.height; ++y)
    for (int x = 0; x < part.width; ++x)
      for (int c = 0; c < 4; ++c)
        ASSERT_EQ(part.pixel(x, y)[c], full.pixel(x + 13, y + 7)[c]) << x << "," << y;
}

TEST(Render, SameImageForAnyThreadCount) {
  Scene s = base_scene(120, 90);
  s.image.samples = 3;
  Light a, b;
  a.position = {-2, 1, 2, 1};
  b.position = {0, 0, 1, 0};
  b.spot_cutoff = 180;
  s.lights = {a, b};
  for (Shading sh : {Shading::gouraud, Shading::phong}) {
    Object o = object_with(Primitive{Sphere{1.5f, 24, 12}});
    o.shading = sh;
    o.model = glm::translate(glm::mat4(1.0f), glm::vec3(sh == Shading::phong ? 1.2f : -1.2f, 0, 0));
    s.objects.push_back(o);
  }
  std::vector<Image> images;
  for (int threads : {1, 2, 4}) {
    tbb::task_arena arena(threads);
    arena.execute([&] { images.push_back(render(s)); });
  }
  EXPECT_EQ(images[0].rgba, images[1].rgba);
  EXPECT_EQ(images[0].rgba, images[2].rgba);
}

// A triangle facing +z, seen from +z (front) or from -z (back).
Scene winding_scene(bool from_behind, bool two_side, Cull cull) {
  Scene s = base_scene(21, 21);
  s.camera.position = {0, 0, from_behind ? -5.0f : 5.0f};
  s.lighting.two_side = two_side;
  s.lighting.ambient = Color(0, 0, 0, 1);
  s.lights = {};
  Mesh m;
  m.positions = {-3, -3, 0, 3, -3, 0, 0, 3, 0};
  Object o = object_with(m);
  o.material = Material{};
  o.material.ambient = o.material.diffuse = Color(0, 0, 0, 1);
  o.material.emission = Color(1, 0, 0, 1);
  o.back_material = o.material;
  o.back_material.emission = Color(0, 0, 1, 1);
  o.cull = cull;
  s.objects = {o};
  return s;
}

TEST(Render, BackMaterialOnlyWithTwoSidedLighting) {
  const float* p;
  Image front = render(winding_scene(false, true, Cull::none));
  p = front.pixel(10, 10);
  EXPECT_EQ(p[0], 1.0f);
  EXPECT_EQ(p[2], 0.0f);
  Image back_two = render(winding_scene(true, true, Cull::none));
  p = back_two.pixel(10, 10);
  EXPECT_EQ(p[0], 0.0f);
  EXPECT_EQ(p[2], 1.0f);
  Image back_one = render(winding_scene(true, false, Cull::none));
  p = back_one.pixel(10, 10);  // GL lights back faces with the front material without two_side
  EXPECT_EQ(p[0], 1.0f);
  EXPECT_EQ(p[2], 0.0f);
}

TEST(Render, CullingAndFrontFace) {
  Image img = render(winding_scene(true, false, Cull::back));
  EXPECT_EQ(img.pixel(10, 10)[0], 0.1f);  // culled: background
  img = render(winding_scene(false, false, Cull::back));
  EXPECT_EQ(img.pixel(10, 10)[0], 1.0f);
  img = render(winding_scene(false, false, Cull::front));
  EXPECT_EQ(img.pixel(10, 10)[0], 0.1f);
  Scene s = winding_scene(false, true, Cull::none);
  s.objects[0].front_face = FrontFace::cw;  // the CCW side is now the back
  img = render(s);
  EXPECT_EQ(img.pixel(10, 10)[2], 1.0f);
}

TEST(Render, ScreenInterpolationDiffersOnASlantedQuadOnly) {
  // Gouraud colours via emission: left vertices black, right vertices white.
  Scene s = base_scene(41, 41);
  s.lighting.ambient = Color(0, 0, 0, 1);
  s.camera.position = {0, 0, 3};
  s.camera.fov_y = 60;
  Mesh m = quad(1);
  m.normals.clear();
  m.colors = {0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 1};
  Object o = object_with(m);
  o.material.ambient = o.material.diffuse = Color(0, 0, 0, 1);
  o.color_material = ColorMaterial::emission;
  s.objects = {o};
  const auto row = [&](Interpolation in) {
    s.interpolation = in;
    return render(s);
  };
  Image persp = row(Interpolation::perspective), screen = row(Interpolation::screen);
  float max_diff = 0;
  for (int x = 0; x < 41; ++x)
    max_diff = std::max(max_diff, std::abs(persp.pixel(x, 20)[0] - screen.pixel(x, 20)[0]));
  EXPECT_LT(max_diff, 1e-4f);  // facing the camera: affine and perspective agree
  // Slanted 60 degrees about y: the right half recedes.
  s.objects[0].model = glm::rotate(glm::mat4(1.0f), glm::radians(60.0f), glm::vec3(0, 1, 0));
  persp = row(Interpolation::perspective);
  screen = row(Interpolation::screen);
  max_diff = 0;
  for (int x = 0; x < 41; ++x)
    max_diff = std::max(max_diff, std::abs(persp.pixel(x, 20)[0] - screen.pixel(x, 20)[0]));
  EXPECT_GT(max_diff, 0.05f);
}

TEST(Render, FarPlaneClips) {
  Scene s = winding_scene(false, false, Cull::none);
  s.camera.far = 4.0f;  // the triangle is at distance 5
  EXPECT_EQ(render(s).pixel(10, 10)[0], 0.1f);
  s.camera.far = 6.0f;
  EXPECT_EQ(render(s).pixel(10, 10)[0], 1.0f);
}

// Far planes at or beyond float infinity: far / near of 1e9 and more rounds the far point's w
// to 0 (its unprojection is infinite), and GL's infinite perspective matrix puts the far plane
// there on purpose. Embree refuses such rays (Debian's build aborts the process), so the renderer
// writes them without dividing by that w. The image is the one of an ordinary far plane.
TEST(Render, FarPlaneAtInfinityStillSeesTheScene) {
  Scene s = base_scene(65, 65);
  s.shading = Shading::phong;
  Light l;
  l.position = {2, 3, 4, 1};
  s.lights = {l};
  Object o = object_with(Primitive{Sphere{}});
  o.material.specular = Color(0.8f, 0.8f, 0.8f, 1);
  o.material.shininess = 30;
  s.objects = {o};
  const Image reference = render(s);  // near 0.1, far 1000
  const auto same = [&](const Image& img, const char* what) {
    for (int y = 0; y < 65; y += 4)
      for (int x = 0; x < 65; x += 4)
        for (int c = 0; c < 4; ++c)
          ASSERT_NEAR(img.pixel(x, y)[c], reference.pixel(x, y)[c], 2e-3f)
              << what << " pixel " << x << "," << y;
  };
  for (float far : {1e6f, 1e9f, 1e30f}) {
    Scene t = s;
    t.camera.near = 1e-3f;
    t.camera.far = far;
    same(render(t), "far plane");
  }
  // glm::infinitePerspective is GL's: P[2][2] = -1, P[3][2] = -2 near.
  Scene t = s;
  t.camera.projection = ProjectionKind::matrix;
  t.camera.projection_matrix = glm::infinitePerspective(glm::radians(s.camera.fov_y), 1.0f, 0.1f);
  same(render(t), "infinite perspective");
}

TEST(Render, SupersamplingCoverageAlpha) {
  // An opaque quad whose edge x = -0.5 runs through the middle of pixel 0: with 4 samples in a
  // 2x2 grid, that pixel is half covered.
  Scene s = base_scene(2, 1);
  s.camera.projection = ProjectionKind::orthographic;
  s.camera.height = 1.0f;  // 2x1 image: x from -1 to 1, pixel 0 = [-1, 0]
  s.image.background = Color(0, 0, 0, 0);
  s.image.samples = 4;
  s.lighting.ambient = Color(0, 0, 0, 1);
  Mesh m;
  // Two triangles covering x > -0.5 over the whole frame height.
  m.positions = {-0.5f, -5, 0, 10, -5, 0, 10, 5, 0, -0.5f, -5, 0, 10, 5, 0, -0.5f, 5, 0};
  Object o = object_with(m);
  o.material.ambient = o.material.diffuse = Color(0, 0, 0, 1);
  o.material.emission = Color(1, 1, 1, 1);
  s.objects = {o};
  const Image img = render(s);
  // Pixel 0 spans x in [-1, 0]; samples at x = -0.75 and -0.25: half inside.
  EXPECT_FLOAT_EQ(img.pixel(0, 0)[3], 0.5f);
  EXPECT_FLOAT_EQ(img.pixel(0, 0)[0], 1.0f);  // unassociated: the covered colour
  EXPECT_FLOAT_EQ(img.pixel(1, 0)[3], 1.0f);
}

}  // namespace
}  // namespace lightcast
