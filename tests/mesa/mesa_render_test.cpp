// lightcast's images against Mesa's: the same scene rendered by lightcast::render (Embree rays,
// per-vertex lighting, perspective-correct barycentrics) and by OSMesa's llvmpipe (the
// fixed-function pipeline, see mesa_image.h), both quantised to 8 bits and compared pixel by
// pixel away from silhouettes and triangle edges, where which triangle covers a pixel is not in
// doubt: there the two must agree to 2/255. (Measured: they agree to ~6e-6 before quantising, so
// a 1/255 difference is a value within that of a rounding tie, k + 0.5 out of 255.)
//
// The interior mask comes from GL itself: an ID buffer (each triangle its own flat colour) and
// only pixels whose 3x3 neighbourhood is one single triangle. Triangles with a vertex where the
// lighting equation is discontinuous (a spot cone boundary, n.L ~ 0: see random_scene.h) are left
// out too: there a float rounding flips a whole vertex colour.
//
// Gouraud with separate specular interpolates GL's primary and secondary colours apart and sums
// them per sample, as GL's Color Sum stage does (GL 2.1 section 3.9):
// MesaRender.GouraudSeparateSpecularSumsPerFragment pins it (lightcast once interpolated the
// summed vertex colours, up to 26/255 darker). Colours of alpha 0 keep their RGB:
// MesaRender.ZeroAlphaKeepsItsColour.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <random>
#include <string>

#include "core/camera.h"
#include "core/render.h"
#include "core/shade_geometry.h"
#include "tests/mesa/mesa_image.h"
#include "tests/mesa/mesa_reference.h"
#include "tests/mesa/random_scene.h"

namespace lightcast::mesa {
namespace {

constexpr int kWidth = 320, kHeight = 240;  // small enough for llvmpipe to stay fast
constexpr int kTolerance = 2;               // per channel, in 1/255
// The interior must be a meaningful part of what GL drew, or the test would compare nothing.
constexpr double kMinInteriorShare = 0.30;
constexpr size_t kMinCompared = 1000;                 // pixels, after the triangles left out
constexpr bool kLeaveOutSaturatedColourSums = false;  // the bug it worked around is fixed

int quantise(float v) {
  return static_cast<int>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}

// lightcast on two threads (the machine is shared); the image does not depend on the count.
Image lightcast_image(const Scene& scene) {
  tbb::task_arena arena(2);
  Image image;
  arena.execute([&] { image = render(scene); });
  return image;
}

// ---- Triangles left out: a vertex where the equation jumps (random_scene.h's margins) ----------

struct EyeLight {
  bool directional;
  glm::dvec3 position_or_direction;
  bool spot;
  glm::dvec3 spot_direction;
  double cos_cutoff;
};

EyeLight eye_light(const Light& l, const glm::dmat4& view) {
  const glm::dmat4 mv = l.space == LightSpace::world ? view : glm::dmat4(1.0);
  const glm::dvec4 p = mv * glm::dvec4(l.position);
  EyeLight e;
  e.directional = p.w == 0.0;
  e.position_or_direction = e.directional ? glm::normalize(glm::dvec3(p)) : glm::dvec3(p) / p.w;
  e.spot = l.spot_cutoff != 180.0f;
  e.spot_direction = glm::normalize(glm::dmat3(mv) * glm::dvec3(l.spot_direction));
  e.cos_cutoff = std::cos(glm::radians(static_cast<double>(l.spot_cutoff)));
  return e;
}

// A vertex whose colour two correct float implementations may disagree on by far more than a
// rounding: on a spot cone's boundary (Mesa counts it as outside), n.L ~ 0 (the highlight
// switches on with f_i), at the eye or at a light, or with a half vector near zero.
bool singular_vertex(const std::vector<EyeLight>& lights, bool local_viewer, glm::dvec3 v,
                     glm::dvec3 n) {
  if (local_viewer && glm::length(v) < 1e-3) return true;
  const glm::dvec3 to_eye = local_viewer ? glm::normalize(-v) : glm::dvec3(0, 0, 1);
  for (const EyeLight& l : lights) {
    glm::dvec3 to_light = l.position_or_direction;
    if (!l.directional) {
      to_light = l.position_or_direction - v;
      if (glm::length(to_light) < 1e-3) return true;
      to_light = glm::normalize(to_light);
    }
    if (std::abs(glm::dot(n, to_light)) < kFacingMargin) return true;
    if (glm::length(to_light + to_eye) < 0.01) return true;
    if (l.spot && std::abs(glm::dot(-to_light, l.spot_direction) - l.cos_cutoff) < kConeMargin)
      return true;
  }
  return false;
}

// Per triangle id (as mesa_triangle_ids numbers them, 0 unused), whether it is left out.
std::vector<bool> singular_triangles(const Scene& scene, size_t& count) {
  const glm::dmat4 view(view_matrix(scene.camera));
  std::vector<EyeLight> lights;
  for (const Light& l : scene.lights) lights.push_back(eye_light(l, view));
  std::vector<bool> out(1, false);
  count = 0;
  for (const Object& o : scene.objects) {
    const ShadedMesh mesh = shade_geometry(o);
    const glm::dmat4 mv = view * glm::dmat4(o.model);
    const glm::dmat3 nm = glm::inverseTranspose(glm::dmat3(mv));
    std::vector<bool> vertex(mesh.vertex_count());
    for (size_t i = 0; i < vertex.size(); ++i) {
      const glm::dvec3 p(mesh.positions[3 * i], mesh.positions[3 * i + 1],
                         mesh.positions[3 * i + 2]);
      const glm::dvec3 n(mesh.normals[3 * i], mesh.normals[3 * i + 1], mesh.normals[3 * i + 2]);
      const glm::dvec3 ne = nm * n;
      vertex[i] = glm::length(ne) == 0.0 ||
                  singular_vertex(lights, scene.lighting.local_viewer,
                                  glm::dvec3(mv * glm::dvec4(p, 1.0)), glm::normalize(ne));
    }
    for (size_t t = 0; t < mesh.triangle_count(); ++t) {
      const bool s = vertex[mesh.indices[3 * t]] || vertex[mesh.indices[3 * t + 1]] ||
                     vertex[mesh.indices[3 * t + 2]];
      out.push_back(s);
      count += s;
    }
  }
  return out;
}

// Per triangle id, whether a per-vertex colour sum could show (the separate-specular bug, fixed):
// a Gouraud object under separate specular with a vertex whose primary + secondary colour, as
// Mesa's vertex stage computes them, exceeds 1 in a channel, on either side.
std::vector<bool> saturated_sum_triangles(const Scene& scene, size_t& count) {
  std::vector<bool> out(1, false);
  count = 0;
  for (const Object& o : scene.objects) {
    const ShadedMesh mesh = shade_geometry(o);
    std::vector<bool> vertex(mesh.vertex_count(), false);
    if (scene.lighting.separate_specular && o.shading.value_or(scene.shading) == Shading::gouraud) {
      MesaScene m;
      m.model = scene.lighting;
      m.lights = scene.lights;
      m.view = view_matrix(scene.camera);
      m.model_matrix = o.model;
      m.front = o.material;
      m.back = o.back_material;
      m.color_material = o.color_material;
      for (size_t i = 0; i < mesh.vertex_count(); ++i) {
        m.positions.emplace_back(mesh.positions[3 * i], mesh.positions[3 * i + 1],
                                 mesh.positions[3 * i + 2]);
        m.normals.emplace_back(mesh.normals[3 * i], mesh.normals[3 * i + 1],
                               mesh.normals[3 * i + 2]);
        m.colors.push_back(mesh.colors.empty()
                               ? Color(1.0f)
                               : Color(mesh.colors[4 * i], mesh.colors[4 * i + 1],
                                       mesh.colors[4 * i + 2], mesh.colors[4 * i + 3]));
      }
      const MesaColors c = mesa_vertex_colors(m);
      const auto over = [](const Color& p, const Color& q) {
        return p.r + q.r > 1.0f || p.g + q.g > 1.0f || p.b + q.b > 1.0f;
      };
      for (size_t i = 0; i < vertex.size(); ++i)
        vertex[i] = over(c.front_primary[i], c.front_secondary[i]) ||
                    (scene.lighting.two_side && over(c.back_primary[i], c.back_secondary[i]));
    }
    for (size_t t = 0; t < mesh.triangle_count(); ++t) {
      const bool s = vertex[mesh.indices[3 * t]] || vertex[mesh.indices[3 * t + 1]] ||
                     vertex[mesh.indices[3 * t + 2]];
      out.push_back(s);
      count += s;
    }
  }
  return out;
}

// ---- The comparison -------------------------------------------------------------------------

struct ImageAgreement {
  size_t object_pixels = 0;  // pixels where GL drew a triangle
  size_t interior = 0;       // of those, compared: 3x3 of one triangle, not left out
  size_t left_out = 0;       // interior-shaped pixels of singular triangles
  size_t singular_triangles = 0;
  size_t left_out_saturated = 0;  // interior-shaped pixels of saturated-sum triangles (the bug)
  size_t saturated_triangles = 0;
  int max_diff = 0;           // over the interior, in 1/255
  int max_diff_anywhere = 0;  // over every pixel (edges included), for the record
  float max_float_diff = 0;   // over the interior, before quantising (both clamped to [0,1])
  size_t histogram[4] = {};   // interior pixels by max channel difference 0, 1, 2, > 2
  size_t failures = 0;
  std::string worst;

  // The interior mask's part of the object: pixels compared plus those left out by triangle.
  size_t mask() const { return interior + left_out + left_out_saturated; }
  double mask_share() const { return object_pixels ? double(mask()) / object_pixels : 0.0; }
  void add(const ImageAgreement& o) {
    object_pixels += o.object_pixels, interior += o.interior, left_out += o.left_out;
    singular_triangles += o.singular_triangles;
    left_out_saturated += o.left_out_saturated, saturated_triangles += o.saturated_triangles;
    max_diff = std::max(max_diff, o.max_diff);
    max_diff_anywhere = std::max(max_diff_anywhere, o.max_diff_anywhere);
    max_float_diff = std::max(max_float_diff, o.max_float_diff);
    for (int i = 0; i < 4; ++i) histogram[i] += o.histogram[i];
    failures += o.failures;
  }
  void print(const char* name) const {
    std::printf(
        "%-34s mask %6zu of %6zu object px (%4.1f%%), compared %6zu: max diff %d/255 "
        "(0:%zu 1:%zu 2:%zu >2:%zu), in float %.2g; anywhere %d/255; left out: %zu px of %zu "
        "singular triangles, %zu px of %zu saturated-sum triangles\n",
        name, mask(), object_pixels, 100.0 * mask_share(), interior, max_diff, histogram[0],
        histogram[1], histogram[2], histogram[3], max_float_diff, max_diff_anywhere, left_out,
        singular_triangles, left_out_saturated, saturated_triangles);
  }
};

std::string rgba_string(const float* p) {
  char s[160];
  std::snprintf(s, sizeof s, "(%.5f %.5f %.5f %.5f) = 8-bit (%d %d %d %d)", p[0], p[1], p[2], p[3],
                quantise(p[0]), quantise(p[1]), quantise(p[2]), quantise(p[3]));
  return s;
}

// Compares `ours` with Mesa's image of `scene` over the interior mask. `report` = false only
// counts (for the checks that lightcast's other modes are visibly NOT what GL draws);
// `leave_out_saturated` leaves out triangles the fixed separate-specular bug affected.
ImageAgreement compare_with(const Scene& scene, const Image& ours, const std::string& name,
                            bool report = true,
                            bool leave_out_saturated = kLeaveOutSaturatedColourSums) {
  const Image gl = mesa_render(scene);
  const std::vector<uint32_t> ids = mesa_triangle_ids(scene);
  ImageAgreement a;
  const std::vector<bool> singular = singular_triangles(scene, a.singular_triangles);
  const std::vector<bool> saturated = leave_out_saturated
                                          ? saturated_sum_triangles(scene, a.saturated_triangles)
                                          : std::vector<bool>(singular.size(), false);
  const int w = scene.image.width, h = scene.image.height;
  EXPECT_EQ(ours.width, w);
  EXPECT_EQ(ours.height, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const uint32_t id = ids[static_cast<size_t>(y) * w + x];
      const float* g = gl.pixel(x, y);
      const float* o = ours.pixel(x, y);
      int diff = 0;
      for (int c = 0; c < 4; ++c) diff = std::max(diff, std::abs(quantise(g[c]) - quantise(o[c])));
      a.max_diff_anywhere = std::max(a.max_diff_anywhere, diff);
      if (id == 0) continue;
      ++a.object_pixels;
      bool interior = x > 0 && y > 0 && x + 1 < w && y + 1 < h;
      for (int dy = -1; dy <= 1 && interior; ++dy)
        for (int dx = -1; dx <= 1 && interior; ++dx)
          interior = ids[static_cast<size_t>(y + dy) * w + x + dx] == id;
      if (!interior) continue;
      if (singular.at(id)) {
        ++a.left_out;
        continue;
      }
      if (saturated.at(id)) {
        ++a.left_out_saturated;
        continue;
      }
      ++a.interior;
      ++a.histogram[std::min(diff, 3)];
      for (int c = 0; c < 4; ++c)
        a.max_float_diff = std::max(a.max_float_diff, std::abs(std::clamp(g[c], 0.0f, 1.0f) -
                                                               std::clamp(o[c], 0.0f, 1.0f)));
      if (diff > a.max_diff) {
        a.max_diff = diff;
        a.worst = "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") triangle " +
                  std::to_string(id - 1) + ": Mesa " + rgba_string(g) + ", lightcast " +
                  rgba_string(o);
      }
      if (diff > kTolerance && ++a.failures <= 5 && report)
        ADD_FAILURE() << name << ": pixel (" << x << ", " << y << ") [row 0 = top], triangle "
                      << id - 1 << " differs by " << diff << "/255: Mesa " << rgba_string(g)
                      << ", lightcast " << rgba_string(o);
    }
  if (report) {
    a.print(name.c_str());
    if (a.max_diff > 0) std::printf("  worst: %s\n", a.worst.c_str());
    EXPECT_GE(a.mask_share(), kMinInteriorShare)
        << name << ": the interior mask holds too little of the object";
    EXPECT_GE(a.interior, kMinCompared) << name << ": too few pixels compared";
  }
  return a;
}

ImageAgreement compare(const Scene& scene, const std::string& name) {
  return compare_with(scene, lightcast_image(scene), name);
}

// ---- Scenes ---------------------------------------------------------------------------------

Scene base_scene() {
  Scene s;
  s.image.width = kWidth;
  s.image.height = kHeight;
  s.image.background = Color(0.15f, 0.1f, 0.2f, 1.0f);
  return s;
}

Material material(Color ambient, Color diffuse, Color specular, float shininess,
                  Color emission = Color(0, 0, 0, 1)) {
  Material m;
  m.ambient = ambient, m.diffuse = diffuse, m.specular = specular, m.emission = emission;
  m.shininess = shininess;
  return m;
}

Object primitive_object(const char* name, Primitive p, const glm::mat4& model, const Material& m) {
  Object o;
  o.name = name;
  o.geometry = std::move(p);
  o.model = model;
  o.material = o.back_material = m;
  return o;
}

// A close perspective camera on a squashed sphere, a torus and a coarse plane receding from the
// camera (its large triangles span a wide range of depths: affine interpolation would show), lit
// by a directional light, an attenuated point light, a spot light and an eye-space headlight.
Scene lit_objects_scene() {
  Scene s = base_scene();
  s.camera.position = {0.5f, 1.6f, 3.6f};
  s.camera.target = {0.0f, -0.2f, 0.0f};
  s.camera.fov_y = 60.0f;
  s.lighting.local_viewer = true;
  s.lighting.ambient = {0.1f, 0.1f, 0.12f, 1};

  Light sun;
  sun.position = {0.3f, 1.0f, 0.6f, 0};
  sun.diffuse = {0.6f, 0.55f, 0.5f, 1};
  sun.specular = {0.5f, 0.5f, 0.5f, 1};
  Light lamp;
  lamp.position = {-1.2f, 0.4f, 1.0f, 1};
  lamp.diffuse = {0.3f, 0.5f, 0.9f, 1};
  lamp.specular = {0.6f, 0.6f, 0.8f, 1};
  lamp.ambient = {0.05f, 0.05f, 0.05f, 1};
  lamp.attenuation = {0.6f, 0.3f, 0.1f};
  Light spot;
  spot.position = {1.5f, 1.5f, 0.5f, 1};
  spot.spot_direction = {-1.2f, -1.6f, -0.4f};
  spot.spot_cutoff = 35.0f;
  spot.spot_exponent = 8.0f;
  spot.diffuse = {0.9f, 0.6f, 0.2f, 1};
  spot.specular = {0.8f, 0.8f, 0.8f, 1};
  Light head;
  head.space = LightSpace::eye;
  head.position = {0, 0, 1, 0};
  head.diffuse = {0.15f, 0.15f, 0.15f, 1};
  head.specular = {0.2f, 0.2f, 0.2f, 1};
  s.lights = {sun, lamp, spot, head};

  glm::mat4 m = glm::translate(glm::mat4(1.0f), {-0.55f, 0.1f, 0.2f});
  m = glm::rotate(m, glm::radians(35.0f), glm::vec3(1, 0.5f, 0.2f));
  m = glm::scale(m, {0.9f, 0.5f, 0.7f});
  s.objects.push_back(primitive_object(
      "squashed sphere", Sphere{1.0f, 20, 10}, m,
      material({0.3f, 0.2f, 0.2f, 1}, {0.8f, 0.4f, 0.3f, 1}, {0.7f, 0.7f, 0.6f, 1}, 24.0f)));

  m = glm::translate(glm::mat4(1.0f), {0.8f, 0.0f, -0.3f});
  m = glm::rotate(m, glm::radians(-60.0f), glm::vec3(1, 0.2f, 0));
  m = glm::scale(m, {0.7f, 0.9f, 0.8f});
  s.objects.push_back(primitive_object(
      "torus", Torus{1.0f, 0.4f, 20, 10}, m,
      material({0.1f, 0.3f, 0.2f, 1}, {0.3f, 0.8f, 0.5f, 1}, {0.5f, 0.5f, 0.5f, 1}, 60.0f)));

  m = glm::translate(glm::mat4(1.0f), {0.0f, -0.9f, -1.0f});
  m = glm::rotate(m, glm::radians(-90.0f), glm::vec3(1, 0, 0));
  s.objects.push_back(primitive_object(
      "floor", Plane{{5.0f, 6.0f}, {2, 2}}, m,
      material({0.2f, 0.2f, 0.2f, 1}, {0.7f, 0.7f, 0.75f, 0.8f}, {0.4f, 0.4f, 0.4f, 1}, 10.0f)));
  return s;
}

// An open tube tipped towards the camera, so that its inside (back faces) shows through the open
// end next to its outside, and a height field seen at a grazing angle from below its rim, with a
// back material unlike the front one.
Scene open_surfaces_scene(bool two_side) {
  Scene s = base_scene();
  s.camera.position = {0.0f, 0.6f, 4.2f};
  s.camera.target = {0.0f, 0.0f, 0.0f};
  s.camera.fov_y = 50.0f;
  s.lighting.two_side = two_side;
  s.lighting.separate_specular = true;
  Light key;
  key.position = {0.5f, 1.0f, 1.0f, 0};
  key.diffuse = {0.8f, 0.8f, 0.75f, 1};
  key.specular = {0.7f, 0.7f, 0.7f, 1};
  Light fill;
  fill.position = {-1.0f, -0.5f, 1.5f, 1};
  fill.diffuse = {0.3f, 0.35f, 0.5f, 1};
  fill.specular = {0.4f, 0.4f, 0.5f, 1};
  fill.attenuation = {1.0f, 0.1f, 0.05f};
  Light inside;  // behind and above the surfaces: lights the back faces
  inside.position = {0.2f, 2.0f, -2.0f, 1};
  inside.diffuse = {0.6f, 0.3f, 0.3f, 1};
  inside.specular = {0.5f, 0.5f, 0.5f, 1};
  s.lights = {key, fill, inside};

  const Material outside =
      material({0.3f, 0.2f, 0.1f, 1}, {0.9f, 0.6f, 0.2f, 1}, {0.6f, 0.6f, 0.6f, 1}, 30.0f);
  const Material back = material({0.1f, 0.2f, 0.3f, 1}, {0.2f, 0.5f, 0.9f, 0.7f},
                                 {0.3f, 0.8f, 0.3f, 1}, 5.0f, {0.05f, 0.0f, 0.1f, 1});
  Cylinder tube;
  tube.radius = 0.8f;
  tube.height = 1.6f;
  tube.segments = 20;
  tube.caps = false;
  glm::mat4 m = glm::translate(glm::mat4(1.0f), {-0.75f, 0.1f, 0.0f});
  m = glm::rotate(m, glm::radians(-50.0f), glm::vec3(1, 0, 0));  // open end towards the camera
  m = glm::rotate(m, glm::radians(20.0f), glm::vec3(0, 1, 0));
  m = glm::scale(m, {1.0f, 0.8f, 1.0f});
  Object o = primitive_object("open tube", tube, m, outside);
  o.back_material = back;
  s.objects.push_back(o);

  FunctionSurface hills;
  hills.z = "0.35*sin(1.5*x)*cos(1.5*y)";
  hills.x_range = {-1.0f, 1.0f};
  hills.y_range = {-1.0f, 1.0f};
  hills.resolution = {8, 8};
  m = glm::translate(glm::mat4(1.0f), {0.9f, -0.1f, 0.0f});
  m = glm::rotate(m, glm::radians(-80.0f), glm::vec3(1, 0, 0));  // nearly edge-on, from below
  m = glm::rotate(m, glm::radians(30.0f), glm::vec3(0, 0, 1));
  m = glm::scale(m, {0.7f, 0.9f, 1.0f});
  o = primitive_object("height field", hills, m, outside);
  o.back_material = back;
  s.objects.push_back(o);
  return s;
}

void set_shading(Scene& s, Shading shading) {
  s.shading = shading;
  for (Object& o : s.objects) o.flat_color = FlatColor::provoking;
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

// ---- (4): random scenes ---------------------------------------------------------------------

class Rand {
 public:
  explicit Rand(unsigned seed) : g_(seed) {}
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
  glm::vec3 unit() {
    std::normal_distribution<float> n;
    for (;;) {
      const glm::vec3 v(n(g_), n(g_), n(g_));
      if (glm::length(v) > 1e-3f) return glm::normalize(v);
    }
  }
  Color color(double lo, double hi, double alpha_lo = 1.0) {
    return Color(uniformf(lo, hi), uniformf(lo, hi), uniformf(lo, hi), uniformf(alpha_lo, 1.0));
  }

 private:
  std::mt19937 g_;
};

Material random_material(Rand& r) {
  Material m;
  m.ambient = r.color(0.0, 1.0);
  m.diffuse = r.color(0.0, 1.0, 0.1);  // alpha 0 has its own test: ZeroAlphaKeepsItsColour
  m.specular = r.color(0.0, 1.0);
  m.emission = r.color(0.0, 0.3);
  m.shininess = r.chance(0.15) ? 0.0f : r.exponentf(1.0, r.chance(0.5) ? 10.0 : 128.0);
  return m;
}

const char* primitive_name(const Primitive& p) {
  static const char* names[] = {"sphere", "torus", "cylinder", "cone", "plane", "box", "function"};
  return names[p.index()];
}

// One of the four primitives, coarse enough that its triangles have interiors at 160x120, with a
// base scale that brings it to a radius of about 1.
std::pair<Primitive, float> random_primitive(Rand& r) {
  switch (r.integer(0, 3)) {
    case 0:
      return {Sphere{1.0f, r.integer(10, 20), r.integer(6, 10)}, 1.0f};
    case 1:
      return {Torus{1.0f, r.uniformf(0.35, 0.5), r.integer(10, 16), r.integer(6, 8)}, 0.75f};
    case 2: {
      Cylinder c;
      c.radius = 1.0f;
      c.height = r.uniformf(1.0, 2.5);
      c.segments = r.integer(10, 20);
      c.caps = r.chance(0.5);  // open tubes show their insides: back faces
      return {c, 0.8f};
    }
    default: {
      static const char* functions[] = {"0.5*sin(x)*cos(y)", "0.3*(x*x - y*y)", "exp(-(x*x + y*y))",
                                        "0.4*sin(x + y) + 0.2*cos(2*x)"};
      FunctionSurface f;
      f.z = functions[r.integer(0, 3)];
      f.x_range = {-2.0f, 2.0f};
      f.y_range = {-2.0f, 2.0f};
      f.resolution = {r.integer(5, 10), r.integer(5, 10)};
      return {f, 0.5f};
    }
  }
}

// T * R * S with a non-uniform, sometimes mirroring, scale.
glm::mat4 random_model(Rand& r, float base_scale, glm::vec3 at) {
  glm::vec3 scale;
  for (int k = 0; k < 3; ++k)
    scale[k] = base_scale * static_cast<float>(std::exp(r.uniform(std::log(0.5), std::log(1.6)))) *
               (r.chance(0.1) ? -1.0f : 1.0f);
  glm::mat4 m = glm::translate(glm::mat4(1.0f), at);
  m = glm::rotate(m, r.uniformf(0.0, 2.0 * M_PI), r.unit());
  return glm::scale(m, scale);
}

Light random_light(Rand& r, glm::vec3 centre, float radius, const glm::mat4& view) {
  Light l;
  const int kind = r.integer(0, 2);  // directional, point, spot
  l.ambient = r.color(0.0, 0.2);
  l.diffuse = r.color(0.1, 0.8);
  l.specular = r.color(0.0, 0.8);
  if (kind == 0) {
    l.position = glm::vec4(r.unit() * r.uniformf(0.5, 2.0), 0.0f);
  } else {
    const float w = r.chance(0.3) ? r.uniformf(0.5, 2.0) : 1.0f;
    l.position = glm::vec4((centre + r.unit() * radius * r.uniformf(1.5, 4.0)) * w, w);
    if (r.chance(0.5)) {
      l.attenuation.constant = r.uniformf(0.3, 1.5);
      l.attenuation.linear = r.chance(0.7) ? r.uniformf(0.0, 0.5) / radius : 0.0f;
      l.attenuation.quadratic = r.chance(0.7) ? r.uniformf(0.0, 0.3) / (radius * radius) : 0.0f;
    }
  }
  if (kind == 2) {
    // Aimed near the object, so that the cone's edge often crosses it.
    const glm::vec3 p = glm::vec3(l.position) / l.position.w;
    l.spot_direction = glm::normalize(centre - p) + r.unit() * 0.3f;
    l.spot_cutoff = r.chance(0.1) ? 90.0f : r.uniformf(15.0, 60.0);
    l.spot_exponent = r.chance(0.2) ? 0.0f : r.exponentf(0.0, 64.0);
  }
  if (r.chance(0.3)) {  // fixed to the eye, where the world light would have been
    l.space = LightSpace::eye;
    l.position = view * l.position;
    l.spot_direction = glm::mat3(view) * l.spot_direction;
  }
  return l;
}

bool attenuated_or_spot(const Light& l) {
  return l.spot_cutoff != 180.0f || l.attenuation.constant != 1.0f ||
         l.attenuation.linear != 0.0f || l.attenuation.quadratic != 0.0f;
}

Scene random_scene(Rand& r, std::string& description) {
  Scene s = base_scene();
  s.image.background = r.color(0.0, 0.4, 0.1);
  s.lighting.ambient = r.color(0.0, 0.3);
  s.lighting.local_viewer = r.chance(0.5);
  s.lighting.separate_specular = r.chance(0.5);
  s.lighting.two_side = r.chance(0.5);
  s.shading = r.chance(0.5) ? Shading::gouraud : Shading::flat;

  const int objects = r.chance(0.3) ? 2 : 1;
  for (int i = 0; i < objects; ++i) {
    auto [primitive, base] = random_primitive(r);
    const glm::vec3 at = objects == 1 ? glm::vec3(0.0f) : glm::vec3(i == 0 ? -1.1f : 1.1f, 0, 0);
    Object o = primitive_object(primitive_name(primitive), primitive,
                                random_model(r, base, at + r.unit() * 0.2f), random_material(r));
    o.back_material = r.chance(0.5) ? o.material : random_material(r);
    o.flat_color = FlatColor::provoking;
    o.front_face = r.chance(0.15) ? FrontFace::cw : FrontFace::ccw;
    description += std::string(i ? "+" : "") + o.name;
    s.objects.push_back(o);
  }

  // Frame the objects: a bounding sphere of their world-space vertices, a camera from a random
  // direction at a distance where the sphere fills most of the height.
  glm::vec3 lo(1e30f), hi(-1e30f);
  std::vector<glm::vec3> world;
  for (const Object& o : s.objects) {
    const ShadedMesh mesh = shade_geometry(o);
    for (size_t i = 0; i < mesh.vertex_count(); ++i) {
      world.emplace_back(o.model * glm::vec4(mesh.positions[3 * i], mesh.positions[3 * i + 1],
                                             mesh.positions[3 * i + 2], 1.0f));
      lo = glm::min(lo, world.back());
      hi = glm::max(hi, world.back());
    }
  }
  const glm::vec3 centre = 0.5f * (lo + hi);
  float radius = 0.0f;
  for (const glm::vec3& p : world) radius = std::max(radius, glm::length(p - centre));
  s.camera.fov_y = r.uniformf(30.0, 60.0);
  const float distance =
      radius / std::sin(glm::radians(0.5f * s.camera.fov_y)) * r.uniformf(0.75, 1.15);
  for (;;) {
    s.camera.position = centre + r.unit() * distance;
    s.camera.target = centre + r.unit() * (0.1f * radius);
    s.camera.up = r.unit();
    if (glm::length(glm::cross(glm::normalize(s.camera.target - s.camera.position), s.camera.up)) >
        0.2f)
      break;
  }
  s.camera.near = 0.5f * (distance - 1.2f * radius);  // everything between near and far: no
  s.camera.far = 2.0f * (distance + 1.2f * radius);   // clipped triangles
  if (r.chance(0.2)) {
    s.camera.projection = ProjectionKind::orthographic;
    s.camera.height = 2.0f * radius * r.uniformf(0.75, 1.15);
    description += " ortho";
  }

  const glm::mat4 view = view_matrix(s.camera);
  const int lights = r.integer(1, 4);
  for (int i = 0; i < lights; ++i) s.lights.push_back(random_light(r, centre, radius, view));

  // The exclusions of random_scene.h: shininess 0 only with plain lights (Mesa uses (n.L)^(n.L)
  // otherwise); two-sided never with exactly one side of shininess 0 (Mesa's pow(0,0) is then 0).
  bool quirky = false;
  for (const Light& l : s.lights) quirky = quirky || attenuated_or_spot(l);
  for (Object& o : s.objects) {
    for (Material* m : {&o.material, &o.back_material})
      if (quirky && m->shininess == 0.0f) m->shininess = r.uniformf(1.0, 128.0);
    if (s.lighting.two_side &&
        (o.material.shininess == 0.0f) != (o.back_material.shininess == 0.0f))
      o.back_material.shininess = o.material.shininess;
  }

  int kinds[3] = {};
  for (const Light& l : s.lights)
    ++kinds[l.position.w == 0.0f ? 0 : (l.spot_cutoff != 180 ? 2 : 1)];
  description += std::string(s.shading == Shading::flat ? ", flat" : ", gouraud") +
                 (s.lighting.two_side ? ", two-sided" : "") +
                 (s.lighting.local_viewer ? ", local viewer" : "") +
                 (s.lighting.separate_specular ? ", separate specular" : "") + ", lights " +
                 std::to_string(kinds[0]) + " dir/" + std::to_string(kinds[1]) + " point/" +
                 std::to_string(kinds[2]) + " spot";
  return s;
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
