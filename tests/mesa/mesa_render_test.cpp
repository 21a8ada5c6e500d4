// lightcast's images against Mesa's: the same scene rendered by lightcast::render (Embree rays,
// per-vertex lighting, perspective-correct barycentrics) and by OSMesa's llvmpipe (the
// fixed-function pipeline, see mesa_image.h), both quantised to 8 bits and compared pixel by
// pixel away from silhouettes and triangle edges, where which triangle covers a pixel is not in
// doubt: there the two must agree to 2/255. (Measured: they agree to ~6e-6 before quantising, so
// a 1/255 difference is a value within that of a rounding tie, k + 0.5 out of 255.)
//
// The comparison and its interior mask: image_agreement.h; the scenes: image_scenes.h.
//
// Gouraud with separate specular interpolates GL's primary and secondary colours apart and sums
// them per sample, as GL's Color Sum stage does (GL 2.1 section 3.9):
// MesaRender.GouraudSeparateSpecularSumsPerFragment pins it (lightcast once interpolated the
// summed vertex colours, up to 26/255 darker). Colours of alpha 0 keep their RGB:
// MesaRender.ZeroAlphaKeepsItsColour.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/gtc/matrix_transform.hpp>
#include <random>
#include <string>

#include "core/camera.h"
#include "core/render.h"
#include "core/shade_geometry.h"
#include "tests/mesa/image_agreement.h"
#include "tests/mesa/image_scenes.h"
#include "tests/mesa/mesa_image.h"
#include "tests/mesa/mesa_reference.h"

namespace lightcast::mesa {
namespace {

// `ours` against Mesa's fixed-function image of `scene`.
ImageAgreement compare_with(const Scene& scene, const Image& ours, const std::string& name,
                            bool report = true, bool leave_out_saturated = false) {
  CompareOptions options;
  options.report = report;
  options.leave_out_saturated = leave_out_saturated;
  return compare_images(scene, mesa_render(scene), mesa_triangle_ids(scene), ours, name, options);
}

ImageAgreement compare(const Scene& scene, const std::string& name) {
  return compare_with(scene, lightcast_image(scene), name);
}

// ---- The harness itself ---------------------------------------------------------------------

// Before Mesa's image is trusted: the rows come out top first, the background is the clear colour,
// an emission-only quad is its emission, and the ID buffer covers exactly what was drawn.
TEST(MesaRender, HarnessOrientationAndIds) {
  Scene s = base_scene();
  s.camera.position = {0, 0, 5};
  s.lighting.ambient = {0, 0, 0, 1};
  Mesh quad;  // in the upper left of the view, two CCW triangles
  quad.positions = {-1.5f, 0.3f, 0, -0.3f, 0.3f, 0, -0.3f, 1.2f, 0, -1.5f, 1.2f, 0};
  quad.indices = {0, 1, 2, 0, 2, 3};
  quad.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  Object o;
  o.name = "quad";
  o.geometry = quad;
  o.material = o.back_material =
      material({0, 0, 0, 1}, {0, 0, 0, 0.5f}, {0, 0, 0, 1}, 0, {0.25f, 0.5f, 0.75f, 1});
  s.objects.push_back(o);
  const Image gl = mesa_render(s);
  const std::vector<uint32_t> ids = mesa_triangle_ids(s);
  ASSERT_EQ(gl.width, kWidth);
  ASSERT_EQ(gl.height, kHeight);
  size_t top = 0, bottom = 0, left = 0, right = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const float* p = gl.pixel(x, y);
      const uint32_t id = ids[static_cast<size_t>(y) * kWidth + x];
      const Color c(p[0], p[1], p[2], p[3]);
      if (id == 0) {
        EXPECT_EQ(c, s.image.background) << x << ", " << y;
        continue;
      }
      ASSERT_TRUE(id == 1 || id == 2) << id;
      EXPECT_NEAR(c.r, 0.25f, 1e-6f);
      EXPECT_NEAR(c.g, 0.5f, 1e-6f);
      EXPECT_NEAR(c.b, 0.75f, 1e-6f);
      EXPECT_NEAR(c.a, 0.5f, 1e-6f);  // alpha is the diffuse alpha
      (y < kHeight / 2 ? top : bottom)++;
      (x < kWidth / 2 ? left : right)++;
    }
  EXPECT_GT(top, 500u);
  EXPECT_EQ(bottom, 0u);
  EXPECT_GT(left, 500u);
  EXPECT_EQ(right, 0u);
}

// ---- (1), (2): Gouraud and flat -------------------------------------------------------------

TEST(MesaRender, GouraudMatchesGlSmooth) {
  Scene s = lit_objects_scene();
  set_shading(s, Shading::gouraud);
  const ImageAgreement a = compare(s, "gouraud (GL_SMOOTH)");
  EXPECT_EQ(a.failures, 0u);
  EXPECT_LE(a.max_diff, kTolerance);

  // The comparison can tell: lightcast's affine ("screen") interpolation is what GL does not do.
  Scene affine = s;
  affine.interpolation = Interpolation::screen;
  const ImageAgreement b = compare_with(s, lightcast_image(affine), "screen", false);
  std::printf("  lightcast interpolation \"screen\" vs GL_SMOOTH: max diff %d/255, %zu px > %d\n",
              b.max_diff, b.failures, kTolerance);
  EXPECT_GT(b.max_diff, 4 * kTolerance);
}

TEST(MesaRender, FlatProvokingMatchesGlFlat) {
  Scene s = lit_objects_scene();
  set_shading(s, Shading::flat);
  const ImageAgreement a = compare(s, "flat provoking (GL_FLAT)");
  EXPECT_EQ(a.failures, 0u);
  EXPECT_LE(a.max_diff, kTolerance);

  // The comparison can tell: the average of the three vertex colours is not GL's flat colour.
  Scene average = s;
  for (Object& o : average.objects) o.flat_color = FlatColor::average;
  const ImageAgreement b = compare_with(s, lightcast_image(average), "average", false);
  std::printf("  lightcast flat_color \"average\" vs GL_FLAT: max diff %d/255, %zu px > %d\n",
              b.max_diff, b.failures, kTolerance);
  EXPECT_GT(b.max_diff, 4 * kTolerance);
}

// ---- (3): two-sided lighting ----------------------------------------------------------------

// Interior pixels showing front and back faces, told apart by GL itself: the same scene with every
// light off, front emission red and back emission blue, two-sided.
std::pair<size_t, size_t> front_and_back_pixels(const Scene& scene) {
  Scene probe = scene;
  probe.lights.clear();
  probe.lighting.ambient = {0, 0, 0, 1};
  probe.lighting.two_side = true;
  probe.shading = Shading::flat;
  for (Object& o : probe.objects) {
    o.flat_color = FlatColor::provoking;
    o.material = material({0, 0, 0, 1}, {0, 0, 0, 1}, {0, 0, 0, 1}, 0, {1, 0, 0, 1});
    o.back_material = material({0, 0, 0, 1}, {0, 0, 0, 1}, {0, 0, 0, 1}, 0, {0, 0, 1, 1});
  }
  const Image sides = mesa_render(probe);
  const std::vector<uint32_t> ids = mesa_triangle_ids(probe);
  size_t front = 0, back = 0;
  const int w = scene.image.width, h = scene.image.height;
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      const uint32_t id = ids[static_cast<size_t>(y) * w + x];
      bool interior = id != 0;
      for (int dy = -1; dy <= 1 && interior; ++dy)
        for (int dx = -1; dx <= 1 && interior; ++dx)
          interior = ids[static_cast<size_t>(y + dy) * w + x + dx] == id;
      if (!interior) continue;
      front += sides.pixel(x, y)[0] == 1.0f;
      back += sides.pixel(x, y)[2] == 1.0f;
    }
  return {front, back};
}

TEST(MesaRender, TwoSidedOpenSurfacesMatchGl) {
  for (const bool two_side : {true, false})
    for (const Shading shading : {Shading::gouraud, Shading::flat}) {
      Scene s = open_surfaces_scene(two_side);
      set_shading(s, shading);
      const std::string name = std::string(two_side ? "two-sided " : "one-sided ") +
                               (shading == Shading::flat ? "flat" : "gouraud") + " open surfaces";
      const ImageAgreement a = compare(s, name);
      EXPECT_EQ(a.failures, 0u) << name;
      EXPECT_LE(a.max_diff, kTolerance) << name;
      const auto [front, back] = front_and_back_pixels(s);
      std::printf("  interior pixels facing: %zu front, %zu back\n", front, back);
      // Both sides must really be on show, each a good part of the picture.
      EXPECT_GT(front, a.interior / 5) << name;
      EXPECT_GT(back, a.interior / 5) << name;
    }
}

// The separate-specular case (see the top of this file), without the exclusion: Gouraud under
// separate specular where vertex colour sums exceed 1. Measured: up to 26/255 here (objects) and
// 14/255 (open surfaces), always lightcast darker, only in channels where a vertex's sum exceeds 1.
// Worked through at 160x120, open surfaces, pixel (126, 69) [row 0 = top], triangle 49 (the
// height field's 10th): perspective-correct barycentrics (0.304, 0.357, 0.339); Mesa's vertex
// primary R (0.8585, 0.8355, 0.8526), secondary R (0.0454, 0.0934, 0.2735); GL draws
// clamp(0.84825 + 0.13992) = 0.98818 (Mesa's pixel: 0.98818), lightcast the interpolation of the
// clamped sums (0.9039, 0.9289, 1) = 0.94539 (lightcast's pixel: 0.94539), 11/255 apart.
// (Fixed: lightcast now sums the two colours per sample.)
TEST(MesaRender, GouraudSeparateSpecularSumsPerFragment) {
  Scene objects = lit_objects_scene();
  set_shading(objects, Shading::gouraud);
  objects.lighting.separate_specular = true;
  Scene open = open_surfaces_scene(true);
  set_shading(open, Shading::gouraud);
  for (const auto& [scene, name] : {std::pair<const Scene&, const char*>{objects, "objects"},
                                    std::pair<const Scene&, const char*>{open, "open surfaces"}}) {
    const ImageAgreement a =
        compare_with(scene, lightcast_image(scene),
                     std::string("separate specular, gouraud, ") + name, true, false);
    EXPECT_EQ(a.failures, 0u) << name;
    EXPECT_LE(a.max_diff, kTolerance) << name;
  }
}

// Formerly a lightcast bug, now fixed: a colour of alpha 0 lost its RGB. GL writes the
// fragment's colour as it is, alpha 0 included (no blending), and the API says the background is
// written "alpha included" and colours unassociated; lightcast's resolve (core/render.cpp,
// shade_tile) divides the premultiplied sum by the alpha and writes (0, 0, 0, 0) where the alpha
// is 0. Measured, 64x48, background (0.1, 0.2, 0.3, 0), a sphere of diffuse alpha 0 under
// GL_LIGHT0: pixel (0, 0) Mesa (0.1, 0.2, 0.3, 0), lightcast (0, 0, 0, 0); pixel (32, 24) Mesa
// (0.832213, 0.63416, 0.436107, 0), lightcast (0, 0, 0, 0).
TEST(MesaRender, ZeroAlphaKeepsItsColour) {
  Scene s = lit_objects_scene();
  set_shading(s, Shading::gouraud);
  s.image.background.a = 0.0f;
  for (Object& o : s.objects) o.material.diffuse.a = o.back_material.diffuse.a = 0.0f;
  const Image ours = lightcast_image(s);
  const ImageAgreement a = compare_with(s, ours, "alpha 0");
  EXPECT_EQ(a.failures, 0u);
  const Image gl = mesa_render(s);
  const std::vector<uint32_t> ids = mesa_triangle_ids(s);
  size_t background_differs = 0;
  for (int y = 0; y < s.image.height; ++y)
    for (int x = 0; x < s.image.width; ++x)
      if (ids[static_cast<size_t>(y) * s.image.width + x] == 0)
        for (int c = 0; c < 4; ++c)
          background_differs += quantise(gl.pixel(x, y)[c]) != quantise(ours.pixel(x, y)[c]);
  EXPECT_EQ(background_differs, 0u) << "background channels unlike Mesa's";
}

TEST(MesaRender, RandomScenesMatchGl) {
  constexpr int kScenes = 40;
  constexpr unsigned kSeed = 20240612;
  Rand r(kSeed);
  ImageAgreement total;
  for (int i = 0; i < kScenes; ++i) {
    std::string description;
    const Scene s = random_scene(r, description);
    const std::string name = "random " + std::to_string(i);
    std::printf("%s: %s\n", name.c_str(), description.c_str());
    const ImageAgreement a = compare(s, name);
    EXPECT_LE(a.max_diff, kTolerance) << name << " (" << description << ")";
    total.add(a);
  }
  total.print("all random scenes");
  EXPECT_EQ(total.failures, 0u);
}

}  // namespace
}  // namespace lightcast::mesa
