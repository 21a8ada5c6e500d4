// The image passes (core/render_passes.h) against independent references: depth against Mesa's
// depth buffer and object_id against Mesa's drawing of the same geometry, both on held-out random
// scenes (a seed of their own, not the colour tests'); normal and distance against the analytic
// sphere that a finely tessellated sphere primitive approximates.
//
// Depth: Mesa's 24-bit depth buffer holds round(z * (2^24 - 1)) of a z that Mesa computes in
// float all the way: the vertex's clip coordinates (a 4-term dot product of the float ModelView-
// projection product), the perspective divide and the viewport transform (each a few ulps of
// terms up to 1 in size: ~8 steps of 2^-24 together), then llvmpipe's plane equation z0 +
// dzdx dx + dzdy dy evaluated in float (~3 more), and the quantisation (half a step). Our value
// is the exact one of our float eye-space point, in double. Tolerance: 16 steps of the 24-bit
// buffer, 16 / (2^24 - 1) ~ 9.5e-7 (measured: at most ~11 steps, 6.6e-7, on these scenes; a
// depth mapping wrong in any way, say the far plane off by 0.1%, misses by far more). Compared
// only where both renderers see the same triangle with
// certainty: pixels whose 3x3 neighbourhood in Mesa's triangle-ID buffer is one triangle (as the
// colour tests do), and which lightcast's object_id puts on that triangle's object.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>
#include <string>

#include "core/camera.h"
#include "core/render.h"
#include "core/shade_geometry.h"
#include "tests/mesa/gl_state.h"
#include "tests/mesa/image_scenes.h"
#include "tests/mesa/mesa_image.h"

namespace lightcast::mesa {
namespace {

constexpr double kDepthTolerance = 16.0 / 16777215.0;
constexpr unsigned kSeed = 20261221;  // held out: no other test draws scenes from it
constexpr int kScenes = 30;

PassImages lightcast_passes(const Scene& scene, PassSet wanted) {
  PassImages passes;
  passes.wanted = wanted;
  tbb::task_arena arena(2);
  arena.execute([&] { render(scene, nullptr, {}, nullptr, &passes); });
  return passes;
}

// Mesa's depth buffer after mesa_render(scene), rows from the top.
std::vector<float> mesa_depth(const Scene& scene) {
  mesa_render(scene);
  const int w = scene.image.width, h = scene.image.height;
  std::vector<float> bottom_up(size_t(w) * h);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, bottom_up.data());
  check_gl("glReadPixels depth");
  std::vector<float> out(bottom_up.size());
  for (int y = 0; y < h; ++y)
    std::copy_n(&bottom_up[size_t(h - 1 - y) * w], w, &out[size_t(y) * w]);
  return out;
}

// Whether (x, y)'s 3x3 neighbourhood is all one id.
bool interior(const std::vector<uint32_t>& ids, int w, int h, int x, int y) {
  if (x < 1 || y < 1 || x + 1 >= w || y + 1 >= h) return false;
  const uint32_t id = ids[size_t(y) * w + x];
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      if (ids[size_t(y + dy) * w + x + dx] != id) return false;
  return true;
}

// Per Mesa triangle id (mesa_triangle_ids' numbering), the object it belongs to + 1.
std::vector<uint32_t> object_of_triangle(const Scene& scene) {
  std::vector<uint32_t> out{0};
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const size_t n = shade_geometry(scene.objects[i]).triangle_count();
    out.insert(out.end(), n, uint32_t(i + 1));
  }
  return out;
}

TEST(MesaPasses, DepthAndObjectIdMatchMesaOnRandomScenes) {
  Rand r(kSeed);
  size_t compared = 0, background = 0, id_compared = 0, object_pixels = 0;
  double max_diff = 0.0;
  int failures = 0;
  for (int i = 0; i < kScenes; ++i) {
    std::string description;
    const Scene s = random_scene(r, description);
    const int w = s.image.width, h = s.image.height;
    PassSet want;
    want.depth = want.object_id = true;
    const PassImages ours = lightcast_passes(s, want);
    ASSERT_EQ(ours.width, w);
    ASSERT_EQ(ours.height, h);
    const std::vector<float> gl = mesa_depth(s);
    const std::vector<uint32_t> ids = mesa_triangle_ids(s);
    const std::vector<uint32_t> object = object_of_triangle(s);
    size_t scene_compared = 0, scene_object = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t p = size_t(y) * w + x;
        if (ids[p] != 0) ++scene_object;
        if (!interior(ids, w, h, x, y)) continue;
        ASSERT_LT(ids[p], object.size());
        // object_id: Mesa's object at the pixel, 0 for its background.
        ++id_compared;
        if (ours.object_id[p] != object[ids[p]] && ++failures <= 10)
          ADD_FAILURE() << "scene " << i << " (" << x << ", " << y << "): object_id "
                        << ours.object_id[p] << ", Mesa drew object " << object[ids[p]];
        if (ids[p] == 0) {
          ++background;
          if (ours.depth[p] != 1.0f || gl[p] != 1.0f) {
            if (++failures <= 10)
              ADD_FAILURE() << "scene " << i << " background (" << x << ", " << y << "): ours "
                            << ours.depth[p] << ", Mesa " << gl[p];
          }
          continue;
        }
        if (ours.object_id[p] != object[ids[p]]) continue;
        ++compared, ++scene_compared;
        const double d = std::abs(double(ours.depth[p]) - double(gl[p]));
        max_diff = std::max(max_diff, d);
        if (d > kDepthTolerance && ++failures <= 10)
          ADD_FAILURE() << "scene " << i << " (" << description << ") at (" << x << ", " << y
                        << "): depth " << ours.depth[p] << ", Mesa " << gl[p] << " (diff " << d
                        << ")";
      }
    object_pixels += scene_object;
    // Each scene compares a meaningful part of what GL drew.
    EXPECT_GT(scene_compared, scene_object / 4) << "scene " << i << ": " << description;
  }
  std::printf(
      "depth: %zu object px compared of %zu, %zu background px; max |diff| %.3g "
      "(tolerance %.3g = 16 steps of 24 bits); object_id: %zu px compared\n",
      compared, object_pixels, background, max_diff, kDepthTolerance, id_compared);
  EXPECT_GT(compared, size_t(10000));
  EXPECT_GT(background, size_t(1000));
  EXPECT_EQ(failures, 0);
}

// A sphere of radius 1 at `centre`, tessellated finely, seen by `camera`: every pixel whose ray
// hits the exact sphere well inside its silhouette gets the exact sphere's normal (the eye-space
// direction from the centre) and distance, to within the tessellation's error.
void check_sphere(const Camera& camera, const char* name) {
  Scene s = base_scene();
  s.camera = camera;
  s.shading = Shading::gouraud;
  Object o = primitive_object(
      "ball", Sphere{1.0f, 512, 256}, glm::mat4(1.0f),
      material(Color(0.2f, 0.2f, 0.2f, 1), Color(0.8f, 0.8f, 0.8f, 1), Color(0, 0, 0, 1), 0.0f));
  const glm::vec3 centre_world(0.3f, -0.2f, 0.0f);
  o.model = glm::translate(glm::mat4(1.0f), centre_world);
  s.objects.push_back(o);
  PassSet want;
  want.depth = want.distance = want.normal = want.object_id = true;
  const PassImages ours = lightcast_passes(s, want);
  const int w = s.image.width, h = s.image.height;
  const glm::mat4 view = view_matrix(camera);
  const glm::mat4 proj = projection_matrix(camera, float(w) / float(h));
  const glm::dvec3 c(view * glm::vec4(centre_world, 1.0f));
  const glm::dmat4 inv = glm::inverse(glm::dmat4(proj));
  const bool ortho = camera.projection == ProjectionKind::orthographic;
  size_t compared = 0;
  double max_n = 0, max_d = 0, max_z = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // The pixel centre's ray in eye space, from the near to the far plane.
      const double nx = 2.0 * (x + 0.5) / w - 1.0, ny = 1.0 - 2.0 * (y + 0.5) / h;
      glm::dvec4 a = inv * glm::dvec4(nx, ny, -1, 1), b = inv * glm::dvec4(nx, ny, 1, 1);
      const glm::dvec3 org = glm::dvec3(a) / a.w,
                       dir = glm::normalize(glm::dvec3(b) / b.w - glm::dvec3(a) / a.w);
      // |org + t dir - c| = 1
      const glm::dvec3 oc = org - c;
      const double bq = glm::dot(oc, dir), cq = glm::dot(oc, oc) - 1.0, disc = bq * bq - cq;
      const size_t p = size_t(y) * w + x;
      if (disc < 0.0) {
        if (disc < -0.05) {  // well outside: background
          EXPECT_EQ(ours.object_id[p], 0u);
          EXPECT_EQ(ours.depth[p], 1.0f);
          EXPECT_EQ(ours.distance[p], std::numeric_limits<float>::infinity());
          EXPECT_EQ(ours.normal[3 * p] + ours.normal[3 * p + 1] + ours.normal[3 * p + 2], 0.0f);
        }
        continue;
      }
      const glm::dvec3 hit = org + (-bq - std::sqrt(disc)) * dir;
      const glm::dvec3 n = hit - c;
      if (-glm::dot(n, dir) < 0.3) continue;  // near the silhouette
      ++compared;
      ASSERT_EQ(ours.object_id[p], 1u) << x << ", " << y;
      const glm::dvec3 got(ours.normal[3 * p], ours.normal[3 * p + 1], ours.normal[3 * p + 2]);
      max_n = std::max(max_n, glm::length(got - n));
      const double distance = ortho ? -hit.z : glm::length(hit);
      max_d = std::max(max_d, std::abs(ours.distance[p] - distance));
      const glm::dvec4 clip = glm::dmat4(proj) * glm::dvec4(hit, 1.0);
      max_z = std::max(max_z, std::abs(ours.depth[p] - (0.5 * clip.z / clip.w + 0.5)));
    }
  std::printf(
      "%s: %zu px; max |normal - exact| %.3g, |distance - exact| %.3g, |depth - exact| "
      "%.3g\n",
      name, compared, max_n, max_d, max_z);
  EXPECT_GT(compared, size_t(5000));
  // 512 x 256 segments: the chord's sagitta is r (1 - cos(pi / 256)) ~ 7.5e-5 of the radius;
  // interpolated normals err by about the angle between neighbouring vertex normals squared.
  EXPECT_LT(max_n, 2e-3);
  EXPECT_LT(max_d, 2e-4);
  EXPECT_LT(max_z, 2e-5);
}

TEST(MesaPasses, SphereNormalAndDistanceAreTheExactSpheres) {
  Camera perspective;
  perspective.position = glm::vec3(0.5f, 1.0f, 4.0f);
  perspective.fov_y = 50.0f;
  perspective.near = 1.0f;
  perspective.far = 20.0f;
  check_sphere(perspective, "perspective");
  Camera ortho = perspective;
  ortho.projection = ProjectionKind::orthographic;
  ortho.height = 3.0f;
  check_sphere(ortho, "orthographic");
}

}  // namespace
}  // namespace lightcast::mesa
