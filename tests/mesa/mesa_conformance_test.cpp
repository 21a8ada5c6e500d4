// lightcast's lighting against Mesa 22.3's fixed-function pipeline (llvmpipe, through OSMesa):
// a few hundred random scenes, each lit (a) vertex by vertex with lightcast::light_vertex and
// (b) through the whole per-vertex path lightcast::shade_vertices, both compared with the
// colours Mesa computes for the same GL state. What is left out, and why, is in random_scene.h.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <random>
#include <string>

#include "core/lighting.h"
#include "core/vertex_colors.h"
#include "tests/mesa/mesa_reference.h"
#include "tests/mesa/random_scene.h"

namespace lightcast::mesa {
namespace {

constexpr float kTolerance = 1e-3f;  // per channel
constexpr int kScenes = 400;
constexpr unsigned kSeed = 20240611;

// Max error and counts of one comparison path.
struct Agreement {
  explicit Agreement(const char* n) : name(n) {}
  const char* name;
  size_t vertex_comparisons = 0;  // one per vertex and side
  size_t channels = 0;
  size_t unsaturated = 0;  // Mesa channels strictly inside (0,1): the ones a clamp cannot hide
  size_t failures = 0;
  double max_error = 0.0;
  std::string worst;

  void add(const Color& mesa, const Color& ours, const std::string& where) {
    ++vertex_comparisons;
    double err = 0.0;
    for (int c = 0; c < 4; ++c) {
      ++channels;
      if (mesa[c] > 1e-3f && mesa[c] < 1.0f - 1e-3f) ++unsaturated;
      err = std::max(err, static_cast<double>(std::abs(mesa[c] - ours[c])));
    }
    if (err > max_error) {
      max_error = err;
      worst = where;
    }
    if (err > kTolerance && ++failures <= 10)
      ADD_FAILURE() << name << " differs from Mesa by " << err << " at " << where << ": Mesa ("
                    << mesa.x << ", " << mesa.y << ", " << mesa.z << ", " << mesa.w
                    << "), lightcast (" << ours.x << ", " << ours.y << ", " << ours.z << ", "
                    << ours.w << ")";
  }
  void print() const {
    std::printf(
        "%-28s %7zu vertex comparisons, %7zu channels (%.0f%% unsaturated), max error %.3g"
        " (%s)\n",
        name, vertex_comparisons, channels, 100.0 * unsaturated / std::max<size_t>(channels, 1),
        max_error, worst.c_str());
  }
};

Color vertex_color(const MesaScene& s, size_t i) {
  // GL's current colour is (1,1,1,1) unless a colour is sent, and lightcast's default agrees.
  return s.color_material == ColorMaterial::none ? Color(1.0f) : s.colors[i];
}

// (a) The scalar equation, with the eye-space position and normal computed here the way the
// spec states them: ModelView = view * model, normals by the inverse transpose of its 3x3.
struct ScalarColors {
  std::vector<Color> front, back;
};
ScalarColors light_scalar(const MesaScene& s) {
  const LightingContext ctx = prepare_lighting(s.model, s.lights, s.view);
  const glm::mat4 mv = s.view * s.model_matrix;
  const glm::mat3 nm = glm::inverseTranspose(glm::mat3(mv));
  ScalarColors out;
  for (size_t i = 0; i < s.positions.size(); ++i) {
    const glm::vec3 p(mv * glm::vec4(s.positions[i], 1.0f));
    const glm::vec3 n = nm * s.normals[i];
    const Color c = vertex_color(s, i);
    out.front.push_back(
        light_vertex(ctx, apply_color_material(s.front, s.color_material, c), p, n));
    if (s.model.two_side)
      out.back.push_back(
          light_vertex(ctx, apply_color_material(s.back, s.color_material, c), p, -n));
  }
  return out;
}

// (b) The same configuration as a Scene: one object, a triangle-list Mesh with given normals.
Scene to_scene(const MesaScene& s) {
  Scene scene;
  scene.camera.view_matrix = s.view;
  scene.lighting = s.model;
  scene.lights = s.lights;
  Mesh mesh;
  for (size_t i = 0; i < s.positions.size(); ++i) {
    for (int k = 0; k < 3; ++k) mesh.positions.push_back(s.positions[i][k]);
    for (int k = 0; k < 3; ++k) mesh.normals.push_back(s.normals[i][k]);
    if (s.color_material != ColorMaterial::none)
      for (int k = 0; k < 4; ++k) mesh.colors.push_back(s.colors[i][k]);
  }
  Object object;
  object.name = "random";
  object.geometry = std::move(mesh);
  object.model = s.model_matrix;
  object.material = s.front;
  object.back_material = s.back;
  object.normals.mode = NormalsMode::given;
  object.color_material = s.color_material;
  scene.objects.push_back(std::move(object));
  return scene;
}

Color rgba_at(const Buffer<float>& v, size_t i) {
  return Color(v[4 * i], v[4 * i + 1], v[4 * i + 2], v[4 * i + 3]);
}

// Input vertex -> shaded vertex. Given normals should keep the vertex set; map anyway, so a
// reordering would not be mistaken for a lighting error.
std::vector<size_t> shaded_index(const ObjectVertexColors& o, size_t inputs) {
  std::vector<size_t> at(inputs, SIZE_MAX);
  for (size_t j = 0; j < o.mesh->vertex_count(); ++j) {
    const size_t src = o.mesh->vertex_set_changed ? o.mesh->source_vertex.at(j) : j;
    if (src < inputs && at[src] == SIZE_MAX) at[src] = j;
  }
  return at;
}

std::string where(int scene, size_t vertex, const char* side) {
  return "scene " + std::to_string(scene) + " vertex " + std::to_string(vertex) + " " + side;
}

// Lights one scene in Mesa and both lightcast paths, and records the differences.
void compare_scene(const MesaScene& s, int sc, Agreement& scalar, Agreement& batch) {
  const MesaColors gl = mesa_vertex_colors(s);
  const ScalarColors a = light_scalar(s);
  const std::vector<ObjectVertexColors> b = shade_vertices(to_scene(s));
  ASSERT_EQ(b.size(), 1u);
  const std::vector<size_t> at = shaded_index(b[0], s.positions.size());
  ASSERT_EQ(b[0].back_colors.empty(), !s.model.two_side);
  for (size_t i = 0; i < s.positions.size(); ++i) {
    scalar.add(gl.front[i], a.front[i], where(sc, i, "front"));
    ASSERT_NE(at[i], SIZE_MAX) << "vertex " << i << " missing from the shaded mesh";
    batch.add(gl.front[i], rgba_at(b[0].colors, at[i]), where(sc, i, "front"));
    if (s.model.two_side) {
      scalar.add(gl.back[i], a.back[i], where(sc, i, "back"));
      batch.add(gl.back[i], rgba_at(b[0].back_colors, at[i]), where(sc, i, "back"));
    }
  }
}

TEST(MesaConformance, RandomScenesMatchMesa) {
  std::mt19937 rng(kSeed);
  SceneOptions options;
  // Mesa's GL_MAX_LIGHTS bounds what can be compared (8 on Mesa 22.3).
  options.max_lights = std::min(8, max_lights());
  Exclusions excluded;
  Agreement scalar("light_vertex (scalar)");
  Agreement batch("shade_vertices (per-vertex)");
  size_t lights = 0, two_sided = 0, separate = 0, local = 0, shininess_zero = 0;
  size_t kinds[4] = {}, eye_lights = 0, attenuated = 0;

  for (int sc = 0; sc < kScenes; ++sc) {
    const MesaScene s = random_scene(rng, options, excluded);
    lights += s.lights.size();
    two_sided += s.model.two_side, separate += s.model.separate_specular;
    local += s.model.local_viewer;
    shininess_zero += s.front.shininess == 0.0f || (s.model.two_side && s.back.shininess == 0.0f);
    for (const Light& l : s.lights) {
      const bool directional = l.position.w == 0.0f, cone = l.spot_cutoff != 180.0f;
      ++kinds[directional ? (cone ? 1 : 0) : (cone ? 3 : 2)];
      eye_lights += l.space == LightSpace::eye;
      attenuated += l.attenuation.constant != 1.0f || l.attenuation.linear != 0.0f ||
                    l.attenuation.quadratic != 0.0f;
    }
    compare_scene(s, sc, scalar, batch);
  }

  std::printf(
      "%d scenes (seed %u): %zu lights, %zu two-sided, %zu separate specular, %zu local "
      "viewer, %zu with shininess 0\n",
      kScenes, kSeed, lights, two_sided, separate, local, shininess_zero);
  std::printf(
      "left out by construction: %d shininess 0 with attenuation/spot, %d two-sided with "
      "one side of shininess 0, %d vertices near a spot cone, %d singular vertices, %d degenerate "
      "scenes redrawn\n",
      excluded.shininess_zero_with_attenuation_or_spot, excluded.two_side_one_shininess_zero,
      excluded.cone_boundary_vertices, excluded.singular_vertices, excluded.degenerate_scenes);
  std::printf(
      "lights: %zu directional, %zu directional with a cone, %zu point, %zu spot; %zu in "
      "eye space, %zu with attenuation\n",
      kinds[0], kinds[1], kinds[2], kinds[3], eye_lights, attenuated);
  scalar.print();
  batch.print();
  EXPECT_GE(scalar.vertex_comparisons, 5000u);
  EXPECT_GE(batch.vertex_comparisons, 5000u);
  EXPECT_EQ(scalar.failures, 0u);
  EXPECT_EQ(batch.failures, 0u);
  // The comparisons mean something only if most colours are not clamped flat.
  EXPECT_GT(scalar.unsaturated, scalar.channels / 2);
}

// Shininess 0 makes the highlight factor (n.h)^0 = 1 wherever n.L > 0. The random scenes mostly
// lose it to exclusion 1; here it is on both sides, with only the lights where Mesa follows the
// spec for it (directional, or positional without attenuation or cone).
TEST(MesaConformance, ShininessZeroWithPlainLights) {
  std::mt19937 rng(kSeed + 2);
  SceneOptions options;
  options.max_lights = std::min(8, max_lights());
  options.shininess_zero = true;
  Exclusions excluded;
  Agreement scalar("light_vertex, shininess 0");
  Agreement batch("shade_vertices, shininess 0");
  for (int sc = 0; sc < 40; ++sc)
    compare_scene(random_scene(rng, options, excluded), sc, scalar, batch);
  scalar.print();
  batch.print();
  EXPECT_GE(scalar.vertex_comparisons, 800u);
  EXPECT_EQ(scalar.failures, 0u);
  EXPECT_EQ(batch.failures, 0u);
}

// Feedback gives the primary and the secondary colour separately; what a framebuffer shows is
// Mesa's own colour sum. The two must agree, or the reference would be comparing the wrong thing.
// (The float framebuffer holds the sum unclamped, see mesa_reference.h: it is clamped here as a
// fixed-point framebuffer would.)
TEST(MesaConformance, FeedbackColourSumMatchesFramebuffer) {
  std::mt19937 rng(kSeed + 1);
  SceneOptions options;
  options.max_lights = std::min(8, max_lights());
  Exclusions excluded;
  double max_error = 0.0;
  size_t compared = 0, with_secondary = 0, over_one = 0;
  for (int sc = 0; sc < 40; ++sc) {
    MesaScene s = random_scene(rng, options, excluded);
    s.model.separate_specular = sc % 4 != 0;
    const MesaColors gl = mesa_vertex_colors(s);
    const std::vector<Color> fb = mesa_framebuffer_colors(s);
    for (size_t i = 0; i < fb.size(); ++i) {
      for (int c = 0; c < 4; ++c) {
        over_one += fb[i][c] > 1.0f;
        const float shown = std::min(fb[i][c], 1.0f);
        max_error = std::max(max_error, static_cast<double>(std::abs(shown - gl.front[i][c])));
      }
      ++compared;
      with_secondary += glm::length(glm::vec3(gl.front_secondary[i])) > 1e-3f;
    }
  }
  std::printf(
      "framebuffer vs feedback primary+secondary: %zu vertices (%zu with a secondary "
      "colour), max difference %.3g; %zu float-framebuffer channels above 1\n",
      compared, with_secondary, max_error, over_one);
  EXPECT_LT(max_error, 1e-5);
  EXPECT_GT(with_secondary, compared / 10);
}

// A sphere squashed by a non-uniform scale: Mesa carries its normals by the inverse transpose of
// the ModelView's 3x3, and so does lightcast; carrying them by the 3x3 itself, which is what one
// gets by treating normals like positions, is visibly wrong.
TEST(MesaConformance, NonUniformScaleNeedsInverseTranspose) {
  Scene scene;
  scene.camera.position = {1, 2, 6};
  Light sun;
  sun.position = {1, 2, 3, 0};
  Light lamp;
  lamp.position = {-2, 1, 3, 1};
  lamp.diffuse = {0.6f, 0.5f, 0.4f, 1};
  lamp.specular = {0.5f, 0.5f, 0.5f, 1};
  lamp.attenuation = {1, 0.05f, 0.01f};
  scene.lights = {sun, lamp};
  scene.lighting.local_viewer = true;
  Object sphere;
  sphere.name = "squashed";
  sphere.geometry = Primitive{Sphere{1.0f, 32, 16}};
  sphere.model = glm::scale(glm::rotate(glm::mat4(1.0f), glm::radians(30.0f), glm::vec3(1, 1, 0)),
                            glm::vec3(3, 0.4f, 1));
  sphere.material.diffuse = {0.8f, 0.7f, 0.6f, 1};
  sphere.material.specular = {0.3f, 0.3f, 0.3f, 1};
  sphere.material.shininess = 30;
  sphere.back_material = sphere.material;
  scene.objects.push_back(sphere);

  const std::vector<ObjectVertexColors> ours = shade_vertices(scene);
  ASSERT_EQ(ours.size(), 1u);
  const ShadedMesh& mesh = *ours[0].mesh;
  ASSERT_GT(mesh.vertex_count(), 100u);

  MesaScene s;
  s.model = scene.lighting;
  s.lights = scene.lights;
  s.view = glm::lookAt(scene.camera.position, scene.camera.target, scene.camera.up);
  s.model_matrix = sphere.model;
  s.front = s.back = sphere.material;
  for (size_t i = 0; i < mesh.vertex_count(); ++i) {
    s.positions.emplace_back(mesh.positions[3 * i], mesh.positions[3 * i + 1],
                             mesh.positions[3 * i + 2]);
    s.normals.emplace_back(mesh.normals[3 * i], mesh.normals[3 * i + 1], mesh.normals[3 * i + 2]);
  }
  const MesaColors gl = mesa_vertex_colors(s);

  const LightingContext ctx = prepare_lighting(s.model, s.lights, s.view);
  const glm::mat4 mv = s.view * s.model_matrix;
  double right = 0.0, wrong = 0.0;
  for (size_t i = 0; i < mesh.vertex_count(); ++i) {
    const glm::vec3 p(mv * glm::vec4(s.positions[i], 1.0f));
    const Color plain = light_vertex(ctx, s.front, p, glm::mat3(mv) * s.normals[i]);
    const Color shaded = rgba_at(ours[0].colors, i);
    for (int c = 0; c < 4; ++c) {
      right = std::max(right, static_cast<double>(std::abs(shaded[c] - gl.front[i][c])));
      wrong = std::max(wrong, static_cast<double>(std::abs(plain[c] - gl.front[i][c])));
    }
  }
  std::printf(
      "squashed sphere, %zu vertices: inverse transpose max error %.3g, plain ModelView "
      "3x3 max error %.3g\n",
      mesh.vertex_count(), right, wrong);
  EXPECT_LT(right, kTolerance);
  EXPECT_GT(wrong, 0.05);
}

}  // namespace
}  // namespace lightcast::mesa
