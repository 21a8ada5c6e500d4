// The per-vertex path: scene -> shaded mesh -> eye space -> lit colours, against hand values.
#include "core/vertex_colors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "core/lighting.h"

namespace lightcast {
namespace {

// One triangle in the z = 0 plane facing +z, with the given normal at every vertex.
Object triangle(glm::vec3 normal) {
  Mesh mesh;
  mesh.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  mesh.indices = {0, 1, 2};
  mesh.normals = {normal.x, normal.y, normal.z, normal.x, normal.y,
                  normal.z, normal.x, normal.y, normal.z};
  Object o;
  o.name = "tri";
  o.geometry = mesh;
  return o;
}

Scene one_object(Object o) {
  Scene s;
  s.camera.view_matrix = glm::mat4(1.0f);  // eye space = world space
  s.lights.push_back(Light{});             // GL_LIGHT0: directional towards +z, white
  s.objects.push_back(std::move(o));
  return s;
}

TEST(VertexColors, DefaultMaterialUnderLight0) {
  const auto out = shade_vertices(one_object(triangle({0, 0, 1})));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].name, "tri");
  ASSERT_EQ(out[0].colors.size(), 12u);
  EXPECT_TRUE(out[0].back_colors.empty());
  EXPECT_FALSE(out[0].mesh->vertex_set_changed);  // given normals keep the vertices
  for (int v = 0; v < 3; ++v) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(out[0].colors[4 * v + c], 0.84f, 1e-6f);  // 0.04 + 0.8
    EXPECT_NEAR(out[0].colors[4 * v + 3], 1.0f, 1e-6f);
  }
}

TEST(VertexColors, TwoSidedBackColours) {
  Scene s = one_object(triangle({0, 0, 1}));
  s.lighting.two_side = true;
  s.lights[0].position = {0, 0, -1, 0};  // behind: lights only the back side
  Material back;
  back.diffuse = Color(0.0f, 0.5f, 0.0f, 0.25f);
  back.ambient = Color(0, 0, 0, 1);
  s.objects[0].back_material = back;
  const auto out = shade_vertices(s);
  ASSERT_EQ(out[0].back_colors.size(), 12u);
  // Front: only global ambient 0.2 * 0.2. Back: -n faces the light: diffuse 0.5 in green.
  EXPECT_NEAR(out[0].colors[0], 0.04f, 1e-6f);
  EXPECT_NEAR(out[0].back_colors[0], 0.0f, 1e-6f);
  EXPECT_NEAR(out[0].back_colors[1], 0.5f, 1e-6f);
  EXPECT_NEAR(out[0].back_colors[3], 0.25f, 1e-6f);
}

TEST(VertexColors, ColorMaterialTracksMeshColours) {
  Object o = triangle({0, 0, 1});
  auto& mesh = std::get<Mesh>(o.geometry);
  mesh.colors = {1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 0.5f};
  o.color_material = ColorMaterial::diffuse;
  const auto out = shade_vertices(one_object(o));
  // Vertex 2: ambient 0.04 + diffuse (0,0,1) * 1; alpha from the tracked diffuse: 0.5.
  EXPECT_NEAR(out[0].colors[8], 0.04f, 1e-6f);
  EXPECT_NEAR(out[0].colors[9], 0.04f, 1e-6f);
  EXPECT_NEAR(out[0].colors[10], 1.0f, 1e-6f);
  EXPECT_NEAR(out[0].colors[11], 0.5f, 1e-6f);
  // Vertex 0: red.
  EXPECT_NEAR(out[0].colors[0], 1.0f, 1e-6f);
  EXPECT_NEAR(out[0].colors[1], 0.04f, 1e-6f);
}

TEST(VertexColors, ColorMaterialWithoutMeshColoursTracksWhite) {
  Object o = triangle({0, 0, 1});
  o.color_material = ColorMaterial::ambient_and_diffuse;
  const auto out = shade_vertices(one_object(o));
  // glColor's default (1,1,1,1): 0.2 * 1 + 1 * 1 -> clamped to 1.
  EXPECT_NEAR(out[0].colors[0], 1.0f, 1e-6f);
}

TEST(VertexColors, NonUniformScaleUsesTheInverseTranspose) {
  // Object normal (0,1,1)/sqrt2 under scale (1,4,1). Inverse transpose: (0, 1/4, 1), so the eye
  // normal is (0, 0.2425, 0.9701) and n.L with L = +z is 0.970143. The ModelView itself would give
  // (0, 4, 1) -> n.L = 0.242536: a colour 0.58 lower.
  Object o = triangle(glm::normalize(glm::vec3(0, 1, 1)));
  o.model = glm::scale(glm::mat4(1.0f), glm::vec3(1, 4, 1));
  const auto out = shade_vertices(one_object(o));
  const float right = 0.04f + 0.8f * (1.0f / std::sqrt(1.0625f));
  const float wrong = 0.04f + 0.8f * (1.0f / std::sqrt(17.0f));
  EXPECT_NEAR(out[0].colors[0], right, 1e-5f);
  EXPECT_GT(std::abs(out[0].colors[0] - wrong), 0.5f);
  EXPECT_NEAR(out[0].eye_normals[1], 0.25f / std::sqrt(1.0625f), 1e-6f);
  EXPECT_NEAR(out[0].eye_normals[2], 1.0f / std::sqrt(1.0625f), 1e-6f);
}

TEST(VertexColors, EyeSpacePositionsComeFromViewTimesModel) {
  // A point light at world (0,0,0) and the vertex at world (0,0,-2) via the model translation;
  // the camera looks from +z. Attenuation makes the distance visible: 1 / (1 + 2 * 0.5) = 0.5.
  Object o = triangle({0, 0, 1});
  o.model = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, -2));
  Scene s = one_object(o);
  s.camera.view_matrix.reset();
  s.camera.position = {0, 0, 5};
  s.lighting.ambient = Color(0, 0, 0, 1);
  s.lights[0].position = {0, 0, 0, 1};
  s.lights[0].attenuation = {1, 0.5f, 0};
  const auto out = shade_vertices(s);
  EXPECT_NEAR(out[0].colors[0], 0.8f * 0.5f, 1e-6f);  // vertex 0 at world (0,0,-2), n.L = 1
}

TEST(VertexColors, ManyVerticesMatchTheScalarEquation) {
  // More than one block, with a remainder: every vertex equals light_vertex on the same input.
  Mesh mesh;
  const int n = 3 * 1000 + 3 * 7;
  for (int i = 0; i < n; ++i) {
    const float a = 0.013f * i;
    mesh.positions.insert(mesh.positions.end(), {std::cos(a), std::sin(a), 0.001f * i});
    mesh.normals.insert(mesh.normals.end(), {std::cos(a), std::sin(a), 0.3f});
  }
  Object o;
  o.geometry = mesh;
  o.material.specular = Color(1, 1, 1, 1);
  o.material.shininess = 20;
  Scene s = one_object(o);
  s.lighting.local_viewer = true;
  Light p;
  p.position = {1, 2, 3, 1};
  p.attenuation = {1, 0.1f, 0.05f};
  s.lights.push_back(p);
  const auto out = shade_vertices(s);
  const LightingContext ctx = prepare_lighting(s.lighting, s.lights, glm::mat4(1.0f));
  for (int i = 0; i < n; ++i) {
    const glm::vec3 pos(mesh.positions[3 * i], mesh.positions[3 * i + 1],
                        mesh.positions[3 * i + 2]);
    const glm::vec3 nor(mesh.normals[3 * i], mesh.normals[3 * i + 1], mesh.normals[3 * i + 2]);
    const Color c = light_vertex(ctx, o.material, pos, nor);
    for (int k = 0; k < 4; ++k) ASSERT_NEAR(out[0].colors[4 * i + k], c[k], 1e-5f) << i;
  }
}

}  // namespace
}  // namespace lightcast
