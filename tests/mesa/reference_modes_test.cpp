// lightcast's modes that Mesa's fixed function cannot draw, each against an independent
// reference run by Mesa:
// - Phong, screen-space interpolation (Gouraud and Phong), the lecture model and color_material
//   under Phong against the GLSL restatement of the equation (glsl_reference.h, itself proved
//   against the fixed function in glsl_reference_test.cpp);
// - flat shading with flat_color "average" against GL's own vertex colours averaged per triangle
//   (mesa_flat_average);
// - supersampling against the accumulation-buffer anti-aliasing of the OpenGL Programming Guide:
//   the scene drawn once per sample position with the projection jittered to it, and the passes
//   averaged.
// Compared as the fixed-function image tests are (image_agreement.h): 2/255 per channel on pixels
// inside one triangle; for per-fragment lighting, pixels near a discontinuity of the equation are
// left out by the reference's own probe (glsl_singular_pixels). Each group also shows that its
// reference tells the modes apart: lightcast's neighbouring mode is far from it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <glm/gtc/matrix_transform.hpp>
#include <set>
#include <string>

#include "core/sample_pattern.h"
#include "tests/mesa/glsl_reference.h"
#include "tests/mesa/image_agreement.h"
#include "tests/mesa/image_scenes.h"
#include "tests/mesa/mesa_image.h"

namespace lightcast::mesa {
namespace {

constexpr int kScenes = 40;
// What "far from it" means for the checks that the references separate the modes.
constexpr int kSeparated = 4 * kTolerance;

// `ours` against the GLSL reference image of `reference_scene`.
// `check_coverage`: whether this one image must have enough pixels compared.
ImageAgreement against_glsl(const Scene& reference_scene, const Image& ours,
                            const std::string& name, bool report = true,
                            bool check_coverage = true) {
  const std::vector<bool> singular = glsl_singular_pixels(reference_scene);
  CompareOptions options;
  options.report = report;
  options.check_coverage = check_coverage;
  options.singular_pixels = &singular;
  return compare_images(reference_scene, glsl_render(reference_scene),
                        mesa_triangle_ids(reference_scene), ours, name, options);
}

ImageAgreement against_glsl(const Scene& s, const std::string& name) {
  return against_glsl(s, lightcast_image(s), name);
}

// What the scene is drawn as, after the test adapted it (the description is the generator's).
std::string modes(const Scene& s) {
  const char* shading[] = {"flat", "gouraud", "phong"};
  std::string out = shading[static_cast<int>(s.shading)];
  if (s.shading == Shading::flat)
    out += s.objects.empty() || s.objects[0].flat_color == FlatColor::provoking ? " provoking"
                                                                                : " average";
  if (s.interpolation == Interpolation::screen) out += ", screen";
  if (s.lighting.model == LightingModel::lecture) out += ", lecture";
  if (!s.objects.empty() && s.objects[0].color_material != ColorMaterial::none)
    out += ", color_material";
  if (s.image.samples > 1) out += ", " + std::to_string(s.image.samples) + " samples";
  return out;
}

void set_interpolation(Scene& s, Interpolation interpolation) {
  s.interpolation = interpolation;
  for (Object& o : s.objects) o.interpolation.reset();
}

// A random scene whose every vertex is inside the view volume (screen-mode references).
Scene random_scene_inside_view(Rand& r, std::string& description) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    description.clear();
    Scene s = random_scene(r, description, true);
    if (inside_view_volume(s)) return s;
  }
  ADD_FAILURE() << "no random scene inside the view volume in 100 attempts";
  return Scene{};
}

// kScenes random scenes, each adapted by `adapt` and compared with the GLSL reference.
void random_scenes_against_glsl(unsigned seed, bool inside_view,
                                const std::function<void(Rand&, Scene&)>& adapt,
                                const std::string& what) {
  Rand r(seed);
  ImageAgreement total;
  for (int i = 0; i < kScenes; ++i) {
    std::string description;
    Scene s = inside_view ? random_scene_inside_view(r, description) : random_scene(r, description);
    adapt(r, s);
    const std::string name = what + " random " + std::to_string(i);
    std::printf("%s: %s (drawn as: %s)\n", name.c_str(), description.c_str(), modes(s).c_str());
    const ImageAgreement a = against_glsl(s, lightcast_image(s), name, true, false);
    EXPECT_LE(a.max_diff, kTolerance) << name << " (" << description << ")";
    total.add(a);
  }
  total.print(("all " + what).c_str());
  EXPECT_EQ(total.failures, 0u);
  // What was compared, over all the scenes (one scene may show a small object of small triangles).
  EXPECT_GE(total.mask_share(), kMinInteriorShare);
  EXPECT_GE(total.interior, kScenes * kMinCompared);
}

// A large plane of eight triangles receding from the camera at a grazing angle, lit by a spot
// light close above it and a point light, seen by a local viewer: the highlight and the cone's
// pool of light fall inside triangles (only per-fragment lighting shows them), and the triangles
// span depths of 1 to 2 (affine interpolation departs from perspective-correct). Every vertex is
// inside the view volume. A low `shininess` spreads the highlights over the vertices.
Scene grazing_plane_scene(float shininess = 40.0f) {
  Scene s = base_scene();
  s.camera.position = {0.0f, 1.6f, 5.0f};
  s.camera.target = {0.0f, 0.0f, 0.0f};
  s.camera.fov_y = 50.0f;
  s.camera.near = 1.0f;
  s.camera.far = 20.0f;
  s.lighting.local_viewer = true;
  s.lighting.ambient = {0.05f, 0.05f, 0.05f, 1};
  Light spot;
  spot.position = {0.2f, 0.6f, 0.3f, 1};  // aimed at the plane's centre vertex
  spot.spot_direction = {-0.2f, -0.6f, -0.3f};
  spot.spot_cutoff = 45.0f;
  spot.spot_exponent = 2.0f;
  spot.diffuse = {0.9f, 0.7f, 0.4f, 1};
  spot.specular = {0.8f, 0.8f, 0.8f, 1};
  spot.attenuation = {0.5f, 0.5f, 0.2f};
  Light lamp;
  lamp.position = {-1.5f, 0.8f, -1.0f, 1};
  lamp.diffuse = {0.2f, 0.3f, 0.6f, 1};
  lamp.specular = {0.9f, 0.9f, 1.0f, 1};
  s.lights = {spot, lamp};
  const glm::mat4 m = glm::rotate(glm::mat4(1.0f), glm::radians(-90.0f), glm::vec3(1, 0, 0));
  s.objects.push_back(primitive_object(
      "grazing plane", Plane{{4.0f, 4.0f}, {2, 2}}, m,
      material({0.2f, 0.2f, 0.2f, 1}, {0.8f, 0.8f, 0.8f, 1}, {0.9f, 0.9f, 0.9f, 1}, shininess)));
  return s;
}

// ---- Phong ----------------------------------------------------------------------------------

TEST(PhongReference, RandomScenesMatchGlsl) {
  random_scenes_against_glsl(
      20261301, false, [](Rand&, Scene& s) { set_shading(s, Shading::phong); }, "phong");
}

TEST(PhongReference, ColorMaterialMatchesGlsl) {
  random_scenes_against_glsl(
      20261302, false,
      [](Rand& r, Scene& s) {
        add_vertex_colors(r, s);
        set_shading(s, Shading::phong);
      },
      "phong color_material");
}

// The reference tells tracked colours from none under Phong too.
TEST(PhongReference, SeparatesColorMaterialFromNone) {
  Rand r(20261310);
  std::string description;
  Scene s = random_scene(r, description);
  add_vertex_colors(r, s);
  for (Object& o : s.objects) o.color_material = ColorMaterial::ambient_and_diffuse;
  set_shading(s, Shading::phong);
  const ImageAgreement a = against_glsl(s, "phong color_material");
  EXPECT_EQ(a.failures, 0u);
  Scene untracked = s;
  for (Object& o : untracked.objects) o.color_material = ColorMaterial::none;
  const ImageAgreement b = against_glsl(s, lightcast_image(untracked), "none", false);
  std::printf("  lightcast without color_material vs GLSL with: max diff %d/255, %zu px > %d\n",
              b.max_diff, b.failures, kTolerance);
  EXPECT_GT(b.max_diff, kSeparated);
  EXPECT_GT(b.failures, 1000u);
}

// Both sides on show with a back material unlike the front one, one- and two-sided, separate
// specular on: the case where Phong must flip the normal and take the back material.
TEST(PhongReference, OpenSurfacesMatchGlsl) {
  for (const bool two_side : {true, false}) {
    Scene s = open_surfaces_scene(two_side);
    set_shading(s, Shading::phong);
    const std::string name =
        two_side ? "phong two-sided open surfaces" : "phong one-sided open surfaces";
    const ImageAgreement a = against_glsl(s, name);
    EXPECT_EQ(a.failures, 0u) << name;
  }
}

// Objects of all three shadings in one scene, phong among them, so that tiles hold samples of
// several objects and sides.
TEST(PhongReference, MixedShadingsMatchGlsl) {
  Scene s = lit_objects_scene();
  s.objects[0].shading = Shading::phong;
  s.objects[1].shading = Shading::gouraud;
  s.objects[2].shading = Shading::phong;
  s.lighting.two_side = true;
  s.lighting.separate_specular = true;
  const ImageAgreement a = against_glsl(s, "mixed shadings");
  EXPECT_EQ(a.failures, 0u);
}

// The reference tells Phong from Gouraud: lightcast's Gouraud is far from GLSL's Phong.
TEST(PhongReference, SeparatesPhongFromGouraud) {
  for (Scene s : {grazing_plane_scene(), lit_objects_scene()}) {
    set_shading(s, Shading::phong);
    const ImageAgreement a = against_glsl(s, "phong " + s.objects[0].name);
    EXPECT_EQ(a.failures, 0u);
    Scene gouraud = s;
    set_shading(gouraud, Shading::gouraud);
    const ImageAgreement b = against_glsl(s, lightcast_image(gouraud), "gouraud", false);
    std::printf("  lightcast gouraud vs GLSL phong: max diff %d/255, %zu px > %d\n", b.max_diff,
                b.failures, kTolerance);
    EXPECT_GT(b.max_diff, kSeparated);
    EXPECT_GT(b.failures, 100u);
  }
}

// ---- color_material under Gouraud: the fixed function's glColorMaterial --------------------

TEST(ColorMaterialReference, GouraudMatchesGlColorMaterial) {
  Rand r(20261309);
  ImageAgreement total, untracked_total;
  for (int i = 0; i < kScenes; ++i) {
    std::string description;
    Scene s = random_scene(r, description);
    add_vertex_colors(r, s);
    set_shading(s, Shading::gouraud);
    const std::string name = "gouraud color_material random " + std::to_string(i);
    std::printf("%s: %s, tracking %d\n", name.c_str(), description.c_str(),
                static_cast<int>(s.objects[0].color_material));
    const Image reference = mesa_render(s);
    const std::vector<uint32_t> ids = mesa_triangle_ids(s);
    CompareOptions options;
    options.check_coverage = false;
    const ImageAgreement a = compare_images(s, reference, ids, lightcast_image(s), name, options);
    EXPECT_LE(a.max_diff, kTolerance) << name;
    total.add(a);
    // The reference tells tracked colours from none.
    Scene untracked = s;
    for (Object& o : untracked.objects) o.color_material = ColorMaterial::none;
    options.report = false;
    untracked_total.add(
        compare_images(s, reference, ids, lightcast_image(untracked), name, options));
  }
  total.print("all gouraud color_material");
  EXPECT_EQ(total.failures, 0u);
  EXPECT_GE(total.mask_share(), kMinInteriorShare);
  EXPECT_GE(total.interior, kScenes * kMinCompared);
  std::printf("  lightcast without color_material vs the reference: max diff %d/255, %zu px > %d\n",
              untracked_total.max_diff, untracked_total.failures, kTolerance);
  EXPECT_GT(untracked_total.max_diff, kSeparated);
  EXPECT_GT(untracked_total.failures, 1000u);
}

// ---- Screen-space interpolation -------------------------------------------------------------

TEST(ScreenReference, GouraudRandomScenesMatchGlsl) {
  random_scenes_against_glsl(
      20261303, true,
      [](Rand&, Scene& s) {
        set_shading(s, Shading::gouraud);
        set_interpolation(s, Interpolation::screen);
      },
      "screen gouraud");
}

TEST(ScreenReference, PhongRandomScenesMatchGlsl) {
  random_scenes_against_glsl(
      20261304, true,
      [](Rand& r, Scene& s) {
        if (r.chance(0.3)) add_vertex_colors(r, s);
        set_shading(s, Shading::phong);
        set_interpolation(s, Interpolation::screen);
      },
      "screen phong");
}

// The grazing plane in every mode against its own reference, and each reference far from the
// neighbouring mode: screen from perspective, for Gouraud and for Phong.
TEST(ScreenReference, GrazingPlaneSeparatesTheModes) {
  // Separate specular with broad highlights: the secondary colour, interpolated apart, varies
  // across the triangles as much as the primary.
  for (const bool separate : {false, true}) {
    Scene base = grazing_plane_scene(separate ? 4.0f : 40.0f);
    base.lighting.separate_specular = separate;
    ASSERT_TRUE(inside_view_volume(base));
    for (const Shading shading : {Shading::gouraud, Shading::phong}) {
      for (const Interpolation interpolation :
           {Interpolation::perspective, Interpolation::screen}) {
        Scene s = base;
        set_shading(s, shading);
        set_interpolation(s, interpolation);
        const std::string name =
            std::string(shading == Shading::phong ? "phong " : "gouraud ") +
            (interpolation == Interpolation::screen ? "screen" : "perspective") +
            (separate ? ", separate specular" : "");
        const ImageAgreement a = against_glsl(s, name);
        EXPECT_EQ(a.failures, 0u) << name;

        Scene other = s;
        set_interpolation(other, interpolation == Interpolation::screen ? Interpolation::perspective
                                                                        : Interpolation::screen);
        const ImageAgreement b = against_glsl(s, lightcast_image(other), name, false);
        std::printf("  the other interpolation vs this reference: max diff %d/255, %zu px > %d\n",
                    b.max_diff, b.failures, kTolerance);
        EXPECT_GT(b.max_diff, kSeparated) << name;
        EXPECT_GT(b.failures, 100u) << name;
      }
    }
  }
}

// Hand-computed: a triangle that reaches far outside the view on the left (GL would clip it),
// with the vertex colours red, green and blue as emission (color_material), in screen mode. At
// pixels inside it, lightcast's colour is the triangle's 2D barycentrics in window space, with
// the projection worked out here from the camera (gluPerspective's formula).
TEST(ScreenReference, ClippedTriangleIsLinearInWindowSpace) {
  Scene s = base_scene();
  s.camera.position = {0, 0, 0};
  s.camera.target = {0, 0, -1};
  s.camera.up = {0, 1, 0};
  s.camera.fov_y = 60.0f;
  s.lighting.ambient = {0, 0, 0, 1};
  const double vx[3] = {-9.0, 1.5, 0.5}, vy[3] = {-1.0, -1.2, 1.4}, vz[3] = {-3.0, -6.0, -4.0};
  Mesh m;
  for (int k = 0; k < 3; ++k)
    m.positions.insert(m.positions.end(), {float(vx[k]), float(vy[k]), float(vz[k])});
  m.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1};
  m.colors = {1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1};
  m.indices = {0, 1, 2};
  Object o;
  o.name = "triangle";
  o.geometry = m;
  o.material = o.back_material = material({0, 0, 0, 1}, {0, 0, 0, 1}, {0, 0, 0, 1}, 0);
  o.color_material = ColorMaterial::emission;
  s.objects.push_back(o);
  set_interpolation(s, Interpolation::screen);
  EXPECT_FALSE(inside_view_volume(s));  // the case glsl_render refuses

  // Window position of each vertex, GL's y up: x_ndc = (f / aspect) x / -z, y_ndc = f y / -z.
  const double f = 1.0 / std::tan(M_PI / 6.0), aspect = double(kWidth) / kHeight;
  double wx[3], wy[3];
  for (int k = 0; k < 3; ++k) {
    wx[k] = (f / aspect * vx[k] / -vz[k] + 1.0) / 2.0 * kWidth;
    wy[k] = (f * vy[k] / -vz[k] + 1.0) / 2.0 * kHeight;
  }
  const double area = (wx[1] - wx[0]) * (wy[2] - wy[0]) - (wx[2] - wx[0]) * (wy[1] - wy[0]);
  for (const Shading shading : {Shading::gouraud, Shading::phong}) {
    set_shading(s, shading);
    const Image ours = lightcast_image(s);
    size_t checked = 0;
    for (int py = 2; py < kHeight; py += 7)
      for (int px = 1; px < kWidth; px += 7) {
        const double x = px + 0.5, y = kHeight - (py + 0.5);
        const double b1 = ((x - wx[0]) * (wy[2] - wy[0]) - (wx[2] - wx[0]) * (y - wy[0])) / area;
        const double b2 = ((wx[1] - wx[0]) * (y - wy[0]) - (x - wx[0]) * (wy[1] - wy[0])) / area;
        const double b0 = 1.0 - b1 - b2;
        if (b0 < 0.01 || b1 < 0.01 || b2 < 0.01) continue;  // not clearly inside
        const float* p = ours.pixel(px, py);
        EXPECT_NEAR(p[0], b0, 1e-3) << px << ", " << py;
        EXPECT_NEAR(p[1], b1, 1e-3) << px << ", " << py;
        EXPECT_NEAR(p[2], b2, 1e-3) << px << ", " << py;
        ++checked;
      }
    EXPECT_GT(checked, 300u);
  }
}

// ---- The lecture model ----------------------------------------------------------------------

TEST(LectureReference, RandomScenesMatchGlsl) {
  random_scenes_against_glsl(
      20261305, false,
      [](Rand& r, Scene& s) {
        s.lighting.model = LightingModel::lecture;
        if (r.chance(0.5)) set_shading(s, Shading::phong);
      },
      "lecture");
}

// The reference tells the two models apart: lightcast's opengl model is far from the lecture one
// (Phong on the grazing plane: the reflection vector's highlight is not the half vector's).
TEST(LectureReference, SeparatesLectureFromOpenGl) {
  Scene s = grazing_plane_scene();
  set_shading(s, Shading::phong);
  s.lighting.model = LightingModel::lecture;
  const ImageAgreement a = against_glsl(s, "lecture phong grazing plane");
  EXPECT_EQ(a.failures, 0u);
  Scene opengl = s;
  opengl.lighting.model = LightingModel::opengl;
  const ImageAgreement b = against_glsl(s, lightcast_image(opengl), "opengl", false);
  std::printf("  lightcast opengl vs GLSL lecture: max diff %d/255, %zu px > %d\n", b.max_diff,
              b.failures, kTolerance);
  EXPECT_GT(b.max_diff, kSeparated);
  EXPECT_GT(b.failures, 100u);
}

// ---- Flat average ---------------------------------------------------------------------------

void set_flat_average(Scene& s) {
  s.shading = Shading::flat;
  for (Object& o : s.objects) {
    o.shading.reset();
    o.flat_color = FlatColor::average;
  }
}

TEST(FlatAverageReference, RandomScenesMatchGlVertexColours) {
  Rand r(20261306);
  ImageAgreement total, provoking_total;
  for (int i = 0; i < kScenes; ++i) {
    std::string description;
    Scene s = random_scene(r, description);
    if (r.chance(0.3)) add_vertex_colors(r, s);
    set_flat_average(s);
    const std::string name = "flat average random " + std::to_string(i);
    std::printf("%s: %s (drawn as: %s)\n", name.c_str(), description.c_str(), modes(s).c_str());
    const Image reference = mesa_flat_average(s);
    const std::vector<uint32_t> ids = mesa_triangle_ids(s);
    CompareOptions options;
    options.check_coverage = false;  // over all the scenes, below
    const ImageAgreement a = compare_images(s, reference, ids, lightcast_image(s), name, options);
    EXPECT_LE(a.max_diff, kTolerance) << name;
    total.add(a);
    Scene provoking = s;
    for (Object& o : provoking.objects) o.flat_color = FlatColor::provoking;
    CompareOptions quiet;
    quiet.report = false;
    provoking_total.add(compare_images(s, reference, ids, lightcast_image(provoking), name, quiet));
  }
  total.print("all flat average");
  EXPECT_EQ(total.failures, 0u);
  EXPECT_GE(total.mask_share(), kMinInteriorShare);
  EXPECT_GE(total.interior, kScenes * kMinCompared);
  // The reference tells the two flat colours apart.
  std::printf("  lightcast flat provoking vs the average reference: max diff %d/255, %zu px > %d\n",
              provoking_total.max_diff, provoking_total.failures, kTolerance);
  EXPECT_GT(provoking_total.max_diff, kSeparated);
  EXPECT_GT(provoking_total.failures, 1000u);
}

// ---- Supersampling --------------------------------------------------------------------------

// lightcast's sample positions restated from API.md and core/sample_pattern.h's comment: N > 1
// samples are the centres of ceil(sqrt N) columns by as many rows as needed, the last row's
// cells widened so that the row is covered evenly; x from the pixel's left, y from its top.
std::vector<glm::vec2> stratified_offsets(int n) {
  const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const int rows = (n + cols - 1) / cols;
  std::vector<glm::vec2> out;
  for (int row = 0; row < rows; ++row) {
    const int cells = row + 1 < rows ? cols : n - cols * (rows - 1);
    for (int c = 0; c < cells; ++c) out.emplace_back((c + 0.5f) / cells, (row + 0.5f) / rows);
  }
  return out;
}

using ReferenceDraw = std::function<Image(const Scene&, PixelOffset)>;

struct SupersampleAgreement {
  size_t compared = 0;  // pixels whose every sample is unambiguous
  size_t mixed = 0;     // of those, pixels whose samples see more than one triangle (or background)
  size_t failures = 0;
  int max_diff = 0;
  std::string worst;
};

// The accumulation reference: one pass per sample offset, each a one-sample image drawn with the
// projection jittered to that offset, resolved as API.md says lightcast resolves (box filter,
// colour weighted by alpha, alpha the mean). A pixel is compared only where each of its samples
// is unambiguous: the ID buffer gives the same triangle at the sample and 0.01 px around it, and
// the reference's probe finds no discontinuity there.
SupersampleAgreement check_supersampling(const Scene& scene, const ReferenceDraw& draw,
                                         const std::string& name, const Image* other = nullptr) {
  const bool report = other == nullptr;
  Scene one = scene;
  one.image.samples = 1;
  const int w = scene.image.width, h = scene.image.height;
  const size_t pixels = static_cast<size_t>(w) * h;
  const std::vector<glm::vec2> offsets = stratified_offsets(scene.image.samples);
  std::vector<glm::vec3> premultiplied(pixels, glm::vec3(0.0f)), plain(pixels, glm::vec3(0.0f));
  std::vector<float> alpha(pixels, 0.0f);
  std::vector<bool> ambiguous(pixels, false);
  std::vector<std::set<uint32_t>> seen(pixels);
  constexpr float kNudge = 0.01f;
  for (const glm::vec2& o : offsets) {
    const Image pass = draw(one, o);
    const std::vector<uint32_t> ids = mesa_triangle_ids(one, o);
    const std::vector<bool> singular = glsl_singular_pixels(one, o);
    for (const glm::vec2 d : {glm::vec2(kNudge, 0), glm::vec2(-kNudge, 0), glm::vec2(0, kNudge),
                              glm::vec2(0, -kNudge)}) {
      const std::vector<uint32_t> nudged = mesa_triangle_ids(one, o + d);
      for (size_t i = 0; i < pixels; ++i) ambiguous[i] = ambiguous[i] || nudged[i] != ids[i];
    }
    for (size_t i = 0; i < pixels; ++i) {
      ambiguous[i] = ambiguous[i] || singular[i];
      seen[i].insert(ids[i]);
      const float* c = &pass.rgba[4 * i];
      premultiplied[i] += glm::vec3(c[0], c[1], c[2]) * c[3];
      plain[i] += glm::vec3(c[0], c[1], c[2]);
      alpha[i] += c[3];
    }
  }
  const Image ours = other ? *other : lightcast_image(scene);
  SupersampleAgreement a;
  const float n = static_cast<float>(offsets.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (ambiguous[i]) continue;
      const glm::vec3 rgb = alpha[i] > 0.0f ? premultiplied[i] / alpha[i] : plain[i] / n;
      const float expected[4] = {rgb.r, rgb.g, rgb.b, alpha[i] / n};
      const float* got = ours.pixel(x, y);
      int diff = 0;
      for (int c = 0; c < 4; ++c)
        diff = std::max(diff, std::abs(quantise(expected[c]) - quantise(got[c])));
      ++a.compared;
      a.mixed += seen[i].size() > 1;
      if (diff > a.max_diff) {
        a.max_diff = diff;
        a.worst = "pixel (" + std::to_string(x) + ", " + std::to_string(y) + "): reference " +
                  rgba_string(expected) + ", lightcast " + rgba_string(got);
      }
      if (diff > kTolerance && ++a.failures <= 5 && report)
        ADD_FAILURE() << name << ": pixel (" << x << ", " << y << ") differs by " << diff
                      << "/255: reference " << rgba_string(expected) << ", lightcast "
                      << rgba_string(got);
    }
  if (!report) return a;
  std::printf("%-36s compared %6zu px (%5zu of them antialiased edges): max diff %d/255\n",
              name.c_str(), a.compared, a.mixed, a.max_diff);
  if (a.max_diff > 0) std::printf("  worst: %s\n", a.worst.c_str());
  return a;
}

TEST(SupersamplingReference, SamplePatternIsTheStratifiedGrid) {
  for (const int n : {1, 2, 3, 4, 5, 7, 16, 17, 63, 64}) {
    const std::vector<glm::vec2> ours = sample_offsets(n);
    const std::vector<glm::vec2> restated =
        n == 1 ? std::vector<glm::vec2>{glm::vec2(0.5f)} : stratified_offsets(n);
    ASSERT_EQ(ours.size(), restated.size()) << n;
    for (size_t k = 0; k < ours.size(); ++k) {
      EXPECT_FLOAT_EQ(ours[k].x, restated[k].x) << n << " sample " << k;
      EXPECT_FLOAT_EQ(ours[k].y, restated[k].y) << n << " sample " << k;
    }
  }
}

// With `screen`, every other scene is inside the view and uses screen interpolation (the GLSL
// reference only: the fixed function has none).
void check_random_supersampling(unsigned seed, Shading shading, const ReferenceDraw& draw,
                                const std::string& what, bool screen = false) {
  Rand r(seed);
  for (const int samples : {4, 16, 64}) {
    size_t compared = 0, mixed = 0, failures = 0;
    for (int i = 0; i < 4; ++i) {
      std::string description;
      const bool this_screen = screen && i % 2 == 1;
      Scene s =
          this_screen ? random_scene_inside_view(r, description) : random_scene(r, description);
      set_shading(s, shading);
      if (this_screen) {
        set_interpolation(s, Interpolation::screen);
        description += ", screen";
      }
      if (samples == 64) s.image.width /= 2, s.image.height /= 2;  // 64 passes: a smaller image
      s.image.samples = samples;
      const std::string name =
          what + " x" + std::to_string(samples) + " random " + std::to_string(i);
      std::printf("%s: %s (drawn as: %s)\n", name.c_str(), description.c_str(), modes(s).c_str());
      const SupersampleAgreement a = check_supersampling(s, draw, name);
      EXPECT_LE(a.max_diff, kTolerance) << name << ": " << a.worst;
      compared += a.compared, mixed += a.mixed, failures += a.failures;
    }
    EXPECT_EQ(failures, 0u) << what << " x" << samples;
    // The check must reach the antialiased edges, not only the interiors.
    EXPECT_GT(mixed, 300u) << what << " x" << samples;
    EXPECT_GT(compared, 20000u) << what << " x" << samples;
  }
}

TEST(SupersamplingReference, GouraudMatchesAccumulatedFixedFunction) {
  check_random_supersampling(
      20261307, Shading::gouraud, [](const Scene& s, PixelOffset o) { return mesa_render(s, o); },
      "gouraud");
}

// Phong, half of the scenes with screen interpolation (whose window positions follow the sample).
TEST(SupersamplingReference, PhongMatchesAccumulatedGlsl) {
  check_random_supersampling(
      20261308, Shading::phong, [](const Scene& s, PixelOffset o) { return glsl_render(s, o); },
      "phong", true);
}

// The reference tells supersampling from one sample: lightcast's one-sample image is far from
// the 16-pass accumulation along the edges.
TEST(SupersamplingReference, SeparatesSamplesFromOne) {
  Scene s = lit_objects_scene();
  set_shading(s, Shading::gouraud);
  s.image.samples = 16;
  const SupersampleAgreement a = check_supersampling(
      s, [](const Scene& one, PixelOffset o) { return mesa_render(one, o); }, "lit objects x16");
  EXPECT_EQ(a.failures, 0u);
  EXPECT_GT(a.mixed, 300u);
  Scene one = s;
  one.image.samples = 1;
  const Image single = lightcast_image(one);
  const SupersampleAgreement b = check_supersampling(
      s, [](const Scene& one, PixelOffset o) { return mesa_render(one, o); }, "one sample",
      &single);
  std::printf("  lightcast's one sample vs the 16-pass reference: max diff %d/255, %zu px > %d\n",
              b.max_diff, b.failures, kTolerance);
  EXPECT_GT(b.max_diff, kSeparated);
  EXPECT_GT(b.failures, 300u);
}

}  // namespace
}  // namespace lightcast::mesa
