// The Mesa harness itself, checked against colours worked out by hand, before it is trusted as
// the reference for lightcast.
#include "tests/mesa/mesa_reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace lightcast::mesa {
namespace {

constexpr float kTol = 2e-5f;

void expect_color(const Color& got, const Color& want, const char* what) {
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(got[c], want[c], kTol) << what << " channel " << c;
}

MesaScene one_vertex(glm::vec3 p, glm::vec3 n) {
  MesaScene s;
  s.positions = {p};
  s.normals = {n};
  return s;
}

TEST(MesaReference, Context) {
  // GL_MAX_LIGHTS bounds the light count of every comparison.
  EXPECT_GE(max_lights(), 8);
  std::printf("Mesa reference: %s, %s, GL_MAX_LIGHTS %d\n", gl_version(), gl_renderer(),
              max_lights());
}

// GL_LIGHT0's defaults on the default material, normal facing the light:
// 0.2 * 0.2 (global ambient) + 0.8 * 1 (diffuse); alpha = diffuse alpha (1 by default).
TEST(MesaReference, DefaultLightAndMaterial) {
  MesaScene s = one_vertex({0, 0, 0}, {0, 0, 3});  // GL_NORMALIZE makes the normal unit
  s.lights = {Light{}};
  const MesaColors c = mesa_vertex_colors(s);
  ASSERT_EQ(c.front.size(), 1u);
  expect_color(c.front[0], {0.84f, 0.84f, 0.84f, 1}, "front");
  EXPECT_TRUE(c.back.empty());
}

// A positional light straight above the vertex at distance 2, attenuation 1 + 0.5 d = 2;
// local viewer with the vertex at (1,0,0): h = norm((0,0,1) + (-1,0,0)), n.h = 1/sqrt(2),
// (n.h)^10 = 1/32.
MesaScene attenuated_local_viewer() {
  MesaScene s = one_vertex({1, 0, 0}, {0, 0, 1});
  Light l;
  l.position = {1, 0, 2, 1};
  l.ambient = {0.1f, 0.1f, 0.1f, 1};
  l.diffuse = {1, 0.5f, 0.25f, 1};
  l.specular = {1, 1, 1, 1};
  l.attenuation = {1, 0.5f, 0};
  l.space = LightSpace::eye;
  s.lights = {l};
  s.model.local_viewer = true;
  s.front.diffuse = {0.8f, 0.8f, 0.8f, 0.5f};
  s.front.specular = {0.5f, 0.5f, 0.5f, 1};
  s.front.emission = {0.05f, 0, 0, 1};
  s.front.shininess = 10;
  s.back = s.front;
  return s;
}
// e + a_m a_s + att (a_m a_l + d_m d_l): r 0.05 + 0.04 + 0.5 (0.02 + 0.8), g 0.04 + 0.5 (0.02 +
// 0.4), b 0.04 + 0.5 (0.02 + 0.2). Specular: att / 32 * 0.5 = 1/128.
const Color kPrimary{0.5f, 0.25f, 0.15f, 0.5f};
constexpr float kSpecular = 1.0f / 128.0f;

TEST(MesaReference, AttenuatedLocalViewerSingleColor) {
  const MesaColors c = mesa_vertex_colors(attenuated_local_viewer());
  expect_color(c.front[0], kPrimary + Color(kSpecular, kSpecular, kSpecular, 0), "front");
}

TEST(MesaReference, SeparateSpecularSplitsAndSums) {
  MesaScene s = attenuated_local_viewer();
  s.model.separate_specular = true;
  const MesaColors c = mesa_vertex_colors(s);
  expect_color(c.front_primary[0], kPrimary, "primary");
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(c.front_secondary[0][k], kSpecular, kTol);
  expect_color(c.front[0], kPrimary + Color(kSpecular, kSpecular, kSpecular, 0), "sum");
  expect_color(mesa_framebuffer_colors(s)[0], c.front[0], "framebuffer");
}

// Two-sided, normal facing away from the light: the front gets only the ambient terms; the back
// is lit with -n and the back material.
TEST(MesaReference, TwoSidedBackColour) {
  MesaScene s = attenuated_local_viewer();
  s.normals = {{0, 0, -1}};
  s.model.two_side = true;
  s.back.ambient = {0, 0, 0, 1};
  s.back.diffuse = {0.2f, 0.4f, 0.6f, 0.25f};
  s.back.emission = {0, 0, 0, 1};
  const MesaColors c = mesa_vertex_colors(s);
  ASSERT_EQ(c.back.size(), 1u);
  // Front: 0.05 + 0.04 + 0.5 * 0.02 in red, 0.04 + 0.01 in green and blue.
  expect_color(c.front[0], {0.1f, 0.05f, 0.05f, 0.5f}, "front");
  // Back: 0.5 * d_m * d_l + 1/128 specular (same specular material, same geometry).
  expect_color(c.back[0],
               {0.5f * 0.2f + kSpecular, 0.5f * 0.4f * 0.5f + kSpecular,
                0.5f * 0.6f * 0.25f + kSpecular, 0.25f},
               "back");
}

// A world light is given under the view matrix, an eye light under the identity. View: the
// camera turned 90 degrees about y, which carries world +x to eye -z.
TEST(MesaReference, WorldAndEyeLights) {
  const glm::mat4 view = glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(0, 1, 0));
  MesaScene s = one_vertex({0, 0, 0}, {1, 0, 0});  // eye normal (0,0,-1)
  s.view = view;
  s.model.ambient = {0, 0, 0, 1};
  Light l;
  l.position = {1, 0, 0, 0};
  s.lights = {l};
  expect_color(mesa_vertex_colors(s).front[0], {0.8f, 0.8f, 0.8f, 1}, "world light");
  s.lights[0].space = LightSpace::eye;  // now pointing along eye +x: perpendicular to n
  expect_color(mesa_vertex_colors(s).front[0], {0, 0, 0, 1}, "eye light");
}

// Spot at the eye looking down -z, cutoff 30, exponent 2; vertex at (0.3, 0, -1) facing the light.
TEST(MesaReference, SpotLight) {
  const glm::vec3 p(0.3f, 0, -1);
  MesaScene s = one_vertex(p, -p);
  s.model.ambient = {0, 0, 0, 1};
  Light l;
  l.position = {0, 0, 0, 1};
  l.spot_direction = {0, 0, -2};  // GL normalizes it
  l.spot_cutoff = 30;
  l.spot_exponent = 2;
  l.space = LightSpace::eye;
  s.lights = {l};
  const double c = 1.0 / std::sqrt(1.09);  // cos of the angle between (0.3,0,-1) and (0,0,-1)
  const float lit = static_cast<float>(0.8 * c * c);  // spot c^2, n.L = 1
  expect_color(mesa_vertex_colors(s).front[0], {lit, lit, lit, 1}, "inside");
  s.lights[0].spot_cutoff = 15;  // the vertex is 16.7 degrees off axis: outside
  expect_color(mesa_vertex_colors(s).front[0], {0, 0, 0, 1}, "outside");
}

// glColorMaterial(GL_FRONT_AND_BACK, GL_DIFFUSE): the vertex colour replaces the diffuse colour,
// alpha included.
TEST(MesaReference, ColorMaterialDiffuse) {
  MesaScene s = one_vertex({0, 0, 0}, {0, 0, 1});
  s.lights = {Light{}};
  s.color_material = ColorMaterial::diffuse;
  s.colors = {{0.5f, 0.25f, 0, 0.75f}};
  expect_color(mesa_vertex_colors(s).front[0], {0.54f, 0.29f, 0.04f, 0.75f}, "front");
}

}  // namespace
}  // namespace lightcast::mesa
