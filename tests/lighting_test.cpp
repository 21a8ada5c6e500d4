// Every term of the OpenGL 2.1 lighting equation (section 2.14.1) and of the lecture model,
// against values computed by hand. Comments show the arithmetic.
#include "core/lighting.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <glm/gtc/matrix_transform.hpp>
#include <random>

#include "core/lighting_batch.h"
#include "core/normal_matrix.h"

namespace lightcast {
namespace {

constexpr float kEps = 1e-5f;

void expect_rgba(const Color& c, float r, float g, float b, float a = 1.0f, float eps = kEps) {
  EXPECT_NEAR(c.r, r, eps);
  EXPECT_NEAR(c.g, g, eps);
  EXPECT_NEAR(c.b, b, eps);
  EXPECT_NEAR(c.a, a, eps);
}

// A black material (GL's ambient and diffuse defaults zeroed) so one term can be switched on.
Material black() {
  Material m;
  m.ambient = m.diffuse = m.specular = m.emission = Color(0, 0, 0, 1);
  return m;
}

// A light with no colour at all, to switch one colour on.
Light dark_light() {
  Light l;
  l.ambient = l.diffuse = l.specular = Color(0, 0, 0, 1);
  return l;
}

LightingContext context(std::vector<Light> lights, LightModel model = {},
                        glm::mat4 view = glm::mat4(1.0f)) {
  return prepare_lighting(model, lights, view);
}

LightModel no_global_ambient() {
  LightModel m;
  m.ambient = Color(0, 0, 0, 1);
  return m;
}

TEST(Lighting, EmissionAlone) {
  Material m = black();
  m.emission = Color(0.1f, 0.2f, 0.3f, 1);
  const Color c = light_vertex(context({}, no_global_ambient()), m, {0, 0, -1}, {0, 0, 1});
  expect_rgba(c, 0.1f, 0.2f, 0.3f);
}

TEST(Lighting, GlobalAmbientTimesMaterialAmbient) {
  Material m = black();
  m.ambient = Color(0.5f, 0.25f, 1.0f, 1);
  LightModel model;  // default ambient 0.2
  const Color c = light_vertex(context({}, model), m, {0, 0, -1}, {0, 0, 1});
  expect_rgba(c, 0.1f, 0.05f, 0.2f);
}

TEST(Lighting, DefaultsGiveGlLight0OnDefaultMaterial) {
  // GL defaults: a_s = 0.2, a_m = 0.2, d_m = 0.8, light 0 directional (0,0,1) white diffuse,
  // black ambient, white specular but material specular black. n = L: 0.04 + 0.8 = 0.84.
  const Color c = light_vertex(context({Light{}}), Material{}, {0, 0, -3}, {0, 0, 1});
  expect_rgba(c, 0.84f, 0.84f, 0.84f);
}

TEST(Lighting, LightAmbientIsAttenuatedInOpenGl) {
  Material m = black();
  m.ambient = Color(0.5f, 0.5f, 0.5f, 1);
  Light l = dark_light();
  l.ambient = Color(0.6f, 0.3f, 0.9f, 1);
  l.position = {0, 0, 0, 1};
  l.attenuation = {1.0f, 0.5f, 0.25f};  // d = 2: 1 + 1 + 1 = 3
  const Color c = light_vertex(context({l}, no_global_ambient()), m, {0, 0, -2}, {0, 0, 1});
  expect_rgba(c, 0.5f * 0.6f / 3, 0.5f * 0.3f / 3, 0.5f * 0.9f / 3);
}

TEST(Lighting, DiffuseIsCosineOfIncidence) {
  Material m = black();
  m.diffuse = Color(0.5f, 1.0f, 0.25f, 0.7f);
  Light l = dark_light();
  l.diffuse = Color(1, 1, 1, 1);
  // Directional light towards (sin 60, 0, cos 60); n = +z: n.L = 0.5.
  l.position = {std::sin(glm::radians(60.0f)), 0, std::cos(glm::radians(60.0f)), 0};
  const Color c = light_vertex(context({l}, no_global_ambient()), m, {0, 0, -1}, {0, 0, 1});
  expect_rgba(c, 0.25f, 0.5f, 0.125f, 0.7f);  // alpha is the material diffuse alpha
}

TEST(Lighting, DirectionalPositionIsNormalized) {
  Material m = black();
  m.diffuse = Color(1, 1, 1, 1);
  Light l = dark_light();
  l.diffuse = Color(1, 1, 1, 1);
  l.position = {0, 0, 10, 0};  // same as (0,0,1,0)
  const Color c = light_vertex(context({l}, no_global_ambient()), m, {5, 5, -1}, {0, 0, 1});
  expect_rgba(c, 1, 1, 1);
}

TEST(Lighting, BackFacingGetsNoDiffuseNoSpecular) {
  Material m = black();
  m.diffuse = Color(1, 1, 1, 1);
  m.specular = Color(1, 1, 1, 1);
  m.shininess = 1;
  Light l = dark_light();
  l.diffuse = l.specular = Color(1, 1, 1, 1);
  // L = (0.8, 0, -0.6): n.L = -0.6 < 0, but h = norm(0.8, 0, 0.4) has n.h = 0.447 > 0:
  // the f factor must remove that highlight.
  l.position = {0.8f, 0, -0.6f, 0};
  const Color c = light_vertex(context({l}, no_global_ambient()), m, {0, 0, -1}, {0, 0, 1});
  expect_rgba(c, 0, 0, 0);
}

TEST(Lighting, SpecularBlinnInfiniteViewer) {
  Material m = black();
  m.specular = Color(1, 0.5f, 0.25f, 1);
  m.shininess = 10;
  Light l = dark_light();
  l.specular = Color(1, 1, 1, 1);
  // L at 60 degrees from n = +z; h = norm(L + (0,0,1)) is at 30 degrees: n.h = cos 30.
  l.position = {std::sin(glm::radians(60.0f)), 0, std::cos(glm::radians(60.0f)), 0};
  const float s = std::pow(std::cos(glm::radians(30.0f)), 10.0f);  // 0.2373
  const Color c = light_vertex(context({l}, no_global_ambient()), m, {4, 0, -1}, {0, 0, 1});
  expect_rgba(c, s, 0.5f * s, 0.25f * s);
}

TEST(Lighting, SpecularLocalViewer) {
  Material m = black();
  m.specular = Color(1, 1, 1, 1);
  m.shininess = 4;
  Light l = dark_light();
  l.specular = Color(1, 1, 1, 1);
  l.position = {0, 0, 1, 0};
  LightModel model = no_global_ambient();
  model.local_viewer = true;
  // V = (3,0,-4): to the eye (-0.6, 0, 0.8); h = norm((0,0,1) + (-0.6,0,0.8)) = norm(-0.6,0,1.8)
  // n.h = 1.8 / sqrt(0.36 + 3.24) = 0.948683; ^4 = 0.81.
  const Color c = light_vertex(context({l}, model), m, {3, 0, -4}, {0, 0, 1});
  expect_rgba(c, 0.81f, 0.81f, 0.81f);
  // The infinite viewer sees the mirror direction: n.h = 1.
  model.local_viewer = false;
  expect_rgba(light_vertex(context({l}, model), m, {3, 0, -4}, {0, 0, 1}), 1, 1, 1);
}

TEST(Lighting, ShininessZeroGivesFullSpecularWhereLit) {
  Material m = black();
  m.specular = Color(0.3f, 0.3f, 0.3f, 1);
  m.shininess = 0;
  Light l = dark_light();
  l.specular = Color(1, 1, 1, 1);
  l.position = {1, 0, 0.01f, 0};  // grazing, n.L > 0: (n.h)^0 = 1
  Color c = light_vertex(context({l}, no_global_ambient()), m, {0, 0, -1}, {0, 0, 1});
  expect_rgba(c, 0.3f, 0.3f, 0.3f);
  l.position = {1, 0, -0.01f, 0};  // n.L < 0: f = 0
  c = light_vertex(context({l}, no_global_ambient()), m, {0, 0, -1}, {0, 0, 1});
  expect_rgba(c, 0, 0, 0);
}

TEST(Lighting, AttenuationConstantLinearQuadratic) {
  Material m = black();
  m.diffuse = Color(1, 1, 1, 1);
  Light l = dark_light();
  l.diffuse = Color(1, 1, 1, 1);
  l.position = {0, 0, 0, 1};  // at the eye
  struct Case {
    Attenuation k;
    float expected;  // vertex at distance 2 straight ahead, n facing the light: n.L = 1
  } cases[] = {{{1, 0, 0}, 1.0f},
               {{2, 0, 0}, 0.5f},
               {{0, 1, 0}, 0.5f},
               {{0, 0, 1}, 0.25f},
               {{1, 0.5f, 0.25f}, 1.0f / 3.0f}};
  for (const Case& cs : cases) {
    l.attenuation = cs.k;
    const Color c = light_vertex(context({l}, no_global_ambient()), m, {0, 0, -2}, {0, 0, 1});
    expect_rgba(c, cs.expected, cs.expected, cs.expected);
  }
}

TEST(Lighting, DirectionalLightIsNotAttenuated) {
  Material m = black();
  m.diffuse = Color(1, 1, 1, 1);
  Light l = dark_light();
  l.diffuse = Color(0.5f, 0.5f, 0.5f, 1);
  l.attenuation = {0, 0, 4};
  const Color c = light_vertex(context({l}, no_global_ambient()), m, {0, 0, -10}, {0, 0, 1});
  expect_rgba(c, 0.5f, 0.5f, 0.5f);
}

TEST(Lighting, SpotExponentAndCutoff) {
  Material m = black();
  m.ambient = Color(1, 1, 1, 1);
  Light l = dark_light();
  l.ambient = Color(1, 1, 1, 1);  // the ambient term shows the spot factor alone
  l.position = {0, 0, 0, 1};
  l.spot_direction = {0, 0, -1};
  l.spot_cutoff = 30;
  l.spot_exponent = 2;
  const auto ctx = context({l}, no_global_ambient());
  // On the axis: c = 1.
  expect_rgba(light_vertex(ctx, m, {0, 0, -2}, {0, 0, 1}), 1, 1, 1);
  // c = 2/sqrt(5) = 0.8944 >= cos 30 = 0.866: c^2 = 0.8.
  expect_rgba(light_vertex(ctx, m, {1, 0, -2}, {0, 0, 1}), 0.8f, 0.8f, 0.8f);
  // c = 0.7071 < cos 30: outside the cone.
  expect_rgba(light_vertex(ctx, m, {2, 0, -2}, {0, 0, 1}), 0, 0, 0);
}

TEST(Lighting, SpotCutoff180IsNoSpot) {
  Material m = black();
  m.ambient = Color(1, 1, 1, 1);
  Light l = dark_light();
  l.ambient = Color(1, 1, 1, 1);
  l.position = {0, 0, 0, 1};
  l.spot_exponent = 128;  // ignored without a cone
  l.spot_cutoff = 180;
  expect_rgba(light_vertex(context({l}, no_global_ambient()), m, {5, 0, 1}, {0, 0, 1}), 1, 1, 1);
}

TEST(Lighting, SpotOnTheConeBoundaryIsInside) {
  // The spec's test is c >= cos(cutoff). With cutoff 90 and the vertex beside the light, c = 0
  // exactly: inside, and 0^0 = 1 with exponent 0.
  Material m = black();
  m.ambient = Color(1, 1, 1, 1);
  Light l = dark_light();
  l.ambient = Color(1, 1, 1, 1);
  l.position = {0, 0, 0, 1};
  l.spot_cutoff = 90;
  expect_rgba(light_vertex(context({l}, no_global_ambient()), m, {3, 0, 0}, {0, 0, 1}), 1, 1, 1);
}

TEST(Lighting, LightAtTheVertexGivesAmbientOnly) {
  Material m = black();
  m.ambient = Color(1, 1, 1, 1);
  m.diffuse = Color(1, 1, 1, 1);
  m.specular = Color(1, 1, 1, 1);
  Light l = dark_light();
  l.ambient = Color(0.25f, 0.25f, 0.25f, 1);
  l.diffuse = l.specular = Color(1, 1, 1, 1);
  l.position = {1, 2, -3, 1};
  // d = 0: L has no direction, so n.L = 0 and there is no diffuse or specular; att = 1/kc = 1.
  const Color c = light_vertex(context({l}, no_global_ambient()), m, {1, 2, -3}, {0, 0, 1});
  expect_rgba(c, 0.25f, 0.25f, 0.25f);
  EXPECT_FALSE(std::isnan(c.r));
}

TEST(Lighting, ZeroNormalGivesNoNaN) {
  Material m;
  m.specular = Color(1, 1, 1, 1);
  m.shininess = 5;
  const Color c = light_vertex(context({Light{}}), m, {0, 0, -1}, {0, 0, 0});
  expect_rgba(c, 0.04f, 0.04f, 0.04f);  // global ambient only: 0.2 * 0.2
}

TEST(Lighting, NormalIsRenormalized) {
  const Color unit = light_vertex(context({Light{}}), Material{}, {0, 0, -1}, {0, 0.6f, 0.8f});
  const Color longer = light_vertex(context({Light{}}), Material{}, {0, 0, -1}, {0, 6, 8});
  expect_rgba(longer, unit.r, unit.g, unit.b);
  expect_rgba(unit, 0.04f + 0.8f * 0.8f, 0.04f + 0.8f * 0.8f, 0.04f + 0.8f * 0.8f);
}

TEST(Lighting, ClampsEachChannel) {
  Material m = black();
  m.emission = Color(0.7f, -0.5f, 0.2f, 1.5f);
  m.diffuse = Color(1, 1, 1, 1.5f);
  Light l = dark_light();
  l.diffuse = Color(0.6f, 0.2f, 0.0f, 1);
  const Color c = light_vertex(context({l}, no_global_ambient()), m, {0, 0, -1}, {0, 0, 1});
  expect_rgba(c, 1.0f, 0.0f, 0.2f, 1.0f);  // 1.3 -> 1, -0.3 -> 0, alpha 1.5 -> 1
}

TEST(Lighting, SeparateSpecularClampsPrimaryAndSecondaryApart) {
  Material m = black();
  m.diffuse = Color(1, 1, 1, 1);
  m.specular = Color(1, 1, 1, 1);
  m.shininess = 0;
  Light l = dark_light();
  l.diffuse = Color(-0.5f, 1.5f, 0.25f, 1);  // GL allows any light colour
  l.specular = Color(0.8f, -0.8f, 0.25f, 1);
  // n = L: primary = diffuse, secondary = specular (shininess 0, lit: factor 1).
  LightModel model = no_global_ambient();
  model.separate_specular = false;
  // clamp(p + s) = clamp(0.3, 0.7, 0.5)
  expect_rgba(light_vertex(context({l}, model), m, {0, 0, -1}, {0, 0, 1}), 0.3f, 0.7f, 0.5f);
  model.separate_specular = true;
  // clamp(clamp(p) + clamp(s)) = clamp(0 + 0.8, 1 + 0, 0.25 + 0.25)
  expect_rgba(light_vertex(context({l}, model), m, {0, 0, -1}, {0, 0, 1}), 0.8f, 1.0f, 0.5f);
}

TEST(Lighting, SumsOverLights) {
  Material m = black();
  m.diffuse = Color(1, 1, 1, 1);
  Light a = dark_light(), b = dark_light();
  a.diffuse = Color(0.25f, 0, 0, 1);
  b.diffuse = Color(0, 0.5f, 0, 1);
  b.position = {0, 1, 0, 0};  // perpendicular to n: contributes 0
  Light c = dark_light();
  c.diffuse = Color(0, 0, 0.5f, 1);
  c.position = {0, 0, 0, 1};  // positional at the eye, vertex straight ahead: n.L = 1
  expect_rgba(light_vertex(context({a, b, c}, no_global_ambient()), m, {0, 0, -4}, {0, 0, 1}),
              0.25f, 0, 0.5f);
}

TEST(Lighting, WorldLightsFollowTheViewEyeLightsDoNot) {
  Material m = black();
  m.diffuse = Color(1, 1, 1, 1);
  Light l = dark_light();
  l.diffuse = Color(1, 1, 1, 1);
  l.position = {1, 0, 0, 0};  // world +x
  // View: a camera rotated 90 degrees about y, so world +x is eye +z.
  const glm::mat4 view = glm::rotate(glm::mat4(1.0f), glm::radians(-90.0f), glm::vec3(0, 1, 0));
  ASSERT_NEAR((view * glm::vec4(1, 0, 0, 0)).z, 1.0f, 1e-6f);
  l.space = LightSpace::world;
  expect_rgba(light_vertex(context({l}, no_global_ambient(), view), m, {0, 0, -1}, {0, 0, 1}), 1, 1,
              1);
  l.space = LightSpace::eye;  // eye +x: perpendicular to n
  expect_rgba(light_vertex(context({l}, no_global_ambient(), view), m, {0, 0, -1}, {0, 0, 1}), 0, 0,
              0);
}

TEST(Lighting, SpotDirectionIsCarriedByTheView) {
  Light l;
  l.position = {0, 0, 0, 1};
  l.spot_direction = {1, 0, 0};
  l.spot_cutoff = 45;
  const glm::mat4 view = glm::rotate(glm::mat4(1.0f), glm::radians(-90.0f), glm::vec3(0, 1, 0));
  const LightingContext ctx = context({l}, LightModel{}, view);
  EXPECT_NEAR(ctx.lights[0].spot_direction.z, 1.0f, 1e-6f);
  EXPECT_NEAR(ctx.lights[0].spot_cos_cutoff, std::sqrt(0.5f), 1e-6f);
}

TEST(Lighting, TwoSidedBackUsesNegatedNormalAndBackMaterial) {
  Material back = black();
  back.diffuse = Color(0, 0, 1, 0.5f);
  Light l = dark_light();
  l.diffuse = Color(1, 1, 1, 1);
  // Light behind the surface (n = +z, L = -z): the front is dark, the back (-n) is lit.
  l.position = {0, 0, -1, 0};
  const auto ctx = context({l}, no_global_ambient());
  expect_rgba(light_vertex(ctx, back, {0, 0, -1}, {0, 0, -1}), 0, 0, 1, 0.5f);
}

TEST(Lighting, ColorMaterialReplacesTheTrackedProperty) {
  const Material m;
  const Color c(0.1f, 0.2f, 0.3f, 0.4f);
  EXPECT_EQ(apply_color_material(m, ColorMaterial::ambient, c).ambient, c);
  EXPECT_EQ(apply_color_material(m, ColorMaterial::ambient, c).diffuse, m.diffuse);
  EXPECT_EQ(apply_color_material(m, ColorMaterial::diffuse, c).diffuse, c);
  EXPECT_EQ(apply_color_material(m, ColorMaterial::ambient_and_diffuse, c).ambient, c);
  EXPECT_EQ(apply_color_material(m, ColorMaterial::ambient_and_diffuse, c).diffuse, c);
  EXPECT_EQ(apply_color_material(m, ColorMaterial::specular, c).specular, c);
  EXPECT_EQ(apply_color_material(m, ColorMaterial::emission, c).emission, c);
  EXPECT_EQ(apply_color_material(m, ColorMaterial::none, c).diffuse, m.diffuse);
}

// --- the lecture model of API.md ---

TEST(LectureModel, PhongReflectionNotBlinn) {
  Material m = black();
  m.specular = Color(1, 1, 1, 1);
  m.shininess = 2;
  Light l = dark_light();
  l.specular = Color(1, 1, 1, 1);
  l.position = {std::sin(glm::radians(60.0f)), 0, std::cos(glm::radians(60.0f)), 0};
  LightModel model = no_global_ambient();
  model.model = LightingModel::lecture;
  // R = 2 (n.L) n - L = (-0.866, 0, 0.5); V = (0,0,1): cos(alpha) = 0.5, ^2 = 0.25.
  expect_rgba(light_vertex(context({l}, model), m, {0, 0, -1}, {0, 0, 1}), 0.25f, 0.25f, 0.25f);
  // Blinn for comparison: cos(30)^2 = 0.75.
  model.model = LightingModel::opengl;
  expect_rgba(light_vertex(context({l}, model), m, {0, 0, -1}, {0, 0, 1}), 0.75f, 0.75f, 0.75f);
}

TEST(LectureModel, AmbientNotAttenuatedDiffuseAndSpecularAre) {
  Material m = black();
  m.ambient = Color(0.5f, 0.5f, 0.5f, 1);
  m.diffuse = Color(1, 1, 1, 1);
  m.specular = Color(1, 1, 1, 1);
  m.shininess = 1;
  Light l = dark_light();
  l.ambient = Color(0.2f, 0.2f, 0.2f, 1);
  l.diffuse = Color(0.3f, 0.3f, 0.3f, 1);
  l.specular = Color(0.1f, 0.1f, 0.1f, 1);
  l.position = {0, 0, 0, 1};
  l.attenuation = {0, 0, 1};  // D = 2: divide by 4
  LightModel model = no_global_ambient();
  model.model = LightingModel::lecture;
  model.local_viewer = true;
  // Vertex (0,0,-2) facing the eye: cos(theta) = 1, R = L = V: cos(alpha) = 1.
  // I = Ia*Ka + (Id*Kd*1 + Is*Ks*1) / 4 = 0.1 + (0.3 + 0.1) / 4 = 0.2.
  expect_rgba(light_vertex(context({l}, model), m, {0, 0, -2}, {0, 0, 1}), 0.2f, 0.2f, 0.2f);
  // OpenGL attenuates the ambient too: (0.1 + 0.3 + 0.1) / 4 = 0.125.
  model.model = LightingModel::opengl;
  expect_rgba(light_vertex(context({l}, model), m, {0, 0, -2}, {0, 0, 1}), 0.125f, 0.125f, 0.125f);
}

TEST(LectureModel, EmissionAndGlobalAmbientIncluded) {
  Material m = black();
  m.ambient = Color(0.5f, 0.5f, 0.5f, 1);
  m.emission = Color(0.1f, 0, 0, 1);
  LightModel model;
  model.model = LightingModel::lecture;
  model.ambient = Color(0.4f, 0.4f, 0.4f, 1);
  expect_rgba(light_vertex(context({}, model), m, {0, 0, -2}, {0, 0, 1}), 0.3f, 0.2f, 0.2f);
}

TEST(LectureModel, SpotMultipliesTheAttenuatedTermOnly) {
  Material m = black();
  m.ambient = Color(1, 1, 1, 1);
  m.diffuse = Color(1, 1, 1, 1);
  Light l = dark_light();
  l.ambient = Color(0.25f, 0.25f, 0.25f, 1);
  l.diffuse = Color(0.5f, 0.5f, 0.5f, 1);
  l.position = {0, 0, 0, 1};
  l.spot_cutoff = 10;
  LightModel model = no_global_ambient();
  model.model = LightingModel::lecture;
  // Outside the cone: the diffuse term is gone, the (unattenuated) ambient stays.
  expect_rgba(light_vertex(context({l}, model), m, {2, 0, -2}, {-0.7071f, 0, 0.7071f}), 0.25f,
              0.25f, 0.25f);
}

// --- the normal matrix ---

TEST(NormalMatrix, InverseTransposeOfNonUniformScale) {
  const glm::mat4 mv = glm::scale(glm::mat4(1.0f), glm::vec3(1, 4, 1));
  const glm::vec3 n = glm::normalize(normal_matrix(mv) * glm::vec3(0, 1, 1));
  // diag(1, 1/4, 1) (0,1,1) = (0, 0.25, 1), normalized: (0, 0.242536, 0.970143)
  EXPECT_NEAR(n.x, 0.0f, 1e-6f);
  EXPECT_NEAR(n.y, 0.25f / std::sqrt(1.0625f), 1e-6f);
  EXPECT_NEAR(n.z, 1.0f / std::sqrt(1.0625f), 1e-6f);
}

TEST(NormalMatrix, MirrorKeepsTheNormalOutward) {
  const glm::mat4 mv = glm::scale(glm::mat4(1.0f), glm::vec3(-2, 1, 1));
  const glm::vec3 n = glm::normalize(normal_matrix(mv) * glm::vec3(1, 0, 0));
  EXPECT_NEAR(n.x, -1.0f, 1e-6f);  // inverse transpose of diag(-2,1,1) is diag(-1/2,1,1)
}

TEST(NormalMatrix, SingularScaleStaysFinite) {
  const glm::mat4 mv = glm::scale(glm::mat4(1.0f), glm::vec3(1, 0, 1));
  const glm::vec3 m = normal_matrix(mv) * glm::vec3(0, 1, 0);
  EXPECT_TRUE(std::isfinite(m.x) && std::isfinite(m.y) && std::isfinite(m.z));
  EXPECT_NEAR(glm::normalize(m).y, 1.0f, 1e-6f);  // the flattened surface faces y
}

// --- the vectorised kernel computes the same sums as the scalar form ---

TEST(LightingBatch, MatchesScalarForEveryKindOfLight) {
  std::mt19937 rng(1234);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), pos(0.0f, 1.0f);
  for (int scene = 0; scene < 64; ++scene) {
    LightModel model;
    model.local_viewer = scene & 1;
    model.model = (scene & 2) ? LightingModel::lecture : LightingModel::opengl;
    std::vector<Light> lights;
    for (int i = 0; i < 1 + scene % 6; ++i) {
      Light l;
      const bool directional = (scene + i) % 3 == 0;
      l.position = {3 * u(rng), 3 * u(rng), 3 * u(rng), directional ? 0.0f : 1.0f};
      l.ambient = {pos(rng), pos(rng), pos(rng), 1};
      l.diffuse = {pos(rng), pos(rng), pos(rng), 1};
      l.specular = {pos(rng), pos(rng), pos(rng), 1};
      if ((scene + i) % 2) {
        l.spot_direction = {u(rng), u(rng), u(rng)};
        l.spot_cutoff = 5 + 85 * pos(rng);
        // Whole exponents in half the scenes: the kernel raises those by square-and-multiply.
        l.spot_exponent = 128 * pos(rng);
        if (scene & 4) l.spot_exponent = std::round(l.spot_exponent);
      }
      l.attenuation = {pos(rng), pos(rng), pos(rng)};
      lights.push_back(l);
    }
    float shininess = scene % 5 == 0 ? 0.0f : 128 * pos(rng);
    if (scene & 4) shininess = std::round(shininess);
    const LightingContext ctx = prepare_lighting(model, lights, glm::mat4(1.0f));
    std::vector<float> px(kLightBlock), py(kLightBlock), pz(kLightBlock), nx(kLightBlock),
        ny(kLightBlock), nz(kLightBlock);
    for (size_t i = 0; i < kLightBlock; ++i) {
      px[i] = 4 * u(rng), py[i] = 4 * u(rng), pz[i] = -5 + 4 * u(rng);
      const glm::vec3 n =
          glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(0, 0, 1e-3f));
      nx[i] = n.x, ny[i] = n.y, nz[i] = n.z;
    }
    // Every compiled variant this CPU runs (they differ in width and in the 1/sqrt estimate).
    for (const KernelIsa isa : {KernelIsa::baseline, KernelIsa::avx2, KernelIsa::avx512}) {
      if (!kernel_supported(isa)) continue;
      for (float sign : {1.0f, -1.0f}) {
        LightSumsBlock out;
        light_sums_block(
            isa, ctx, shininess,
            {px.data(), py.data(), pz.data(), nx.data(), ny.data(), nz.data(), kLightBlock - 3},
            sign, out);
        for (size_t i = 0; i < kLightBlock - 3; ++i) {
          const LightSums s = light_sums(ctx, shininess, {px[i], py[i], pz[i]},
                                         sign * glm::vec3(nx[i], ny[i], nz[i]));
          // simd::pow01 is within 4e-6 relative (tests/simd_math_test.cpp); a spot and a specular
          // factor multiply two of them: ~8e-6, plus float sums over up to 6 lights.
          const auto near = [](float a, float b) {
            return std::abs(a - b) <= 2e-5f * (1 + std::abs(b));
          };
          ASSERT_TRUE(near(out.ar[i], s.ambient.r) && near(out.ag[i], s.ambient.g) &&
                      near(out.ab[i], s.ambient.b))
              << "scene " << scene << " vertex " << i;
          ASSERT_TRUE(near(out.dr[i], s.diffuse.r) && near(out.dg[i], s.diffuse.g) &&
                      near(out.db[i], s.diffuse.b))
              << "scene " << scene << " vertex " << i;
          ASSERT_TRUE(near(out.sr[i], s.specular.r) && near(out.sg[i], s.specular.g) &&
                      near(out.sb[i], s.specular.b))
              << "scene " << scene << " vertex " << i << " kernel " << static_cast<int>(isa) << ": "
              << out.sr[i] << " vs " << s.specular.r;
        }
      }
    }
  }
}

// The entry point without an instruction set runs the best one this CPU has, and a light at the
// vertex itself (distance 0, where 1/sqrt has no value) gives finite sums in every variant.
TEST(LightingBatch, DefaultIsTheBestVariantAndDistanceZeroStaysFinite) {
  ASSERT_TRUE(kernel_supported(best_kernel_isa()));
  ASSERT_TRUE(kernel_supported(KernelIsa::baseline));
  Light l;
  l.position = {0, 0, -2, 1};  // exactly at the first vertex
  l.ambient = {0.5f, 0.5f, 0.5f, 1};
  l.diffuse = {1, 1, 1, 1};
  l.attenuation = {1, 0.5f, 0.25f};
  const LightingContext ctx = prepare_lighting(LightModel{}, {l}, glm::mat4(1.0f));
  std::vector<float> px(kLightLanes, 0.5f), py(kLightLanes, 0.0f), pz(kLightLanes, -2.0f),
      nx(kLightLanes, 0.0f), ny(kLightLanes, 0.0f), nz(kLightLanes, 1.0f);
  px[0] = 0.0f;
  const VertexBlock block{px.data(), py.data(), pz.data(), nx.data(), ny.data(), nz.data(), 2};
  LightSumsBlock best, chosen;
  light_sums_block(ctx, 32.0f, block, 1.0f, best);
  light_sums_block(best_kernel_isa(), ctx, 32.0f, block, 1.0f, chosen);
  EXPECT_EQ(std::memcmp(best.dr, chosen.dr, kLightLanes * sizeof(float)), 0);  // the written lanes
  EXPECT_EQ(std::memcmp(best.sr, chosen.sr, kLightLanes * sizeof(float)), 0);
  for (const KernelIsa isa : {KernelIsa::baseline, KernelIsa::avx2, KernelIsa::avx512}) {
    if (!kernel_supported(isa)) continue;
    LightSumsBlock out;
    light_sums_block(isa, ctx, 32.0f, block, 1.0f, out);
    // GL: L = 0 at the light (no direction), so no diffuse, and the attenuation at distance 0 is
    // 1 / k_c = 1 on the ambient term: 0.5 (a 1/sqrt of infinity there would make the distance
    // NaN and the attenuation huge). The neighbour half a unit away: 1 / (1 + 0.25 + 0.0625) of
    // it, and n.L = 0 (the light is in its plane): no diffuse.
    for (int i = 0; i < 2; ++i) {
      EXPECT_TRUE(std::isfinite(out.dr[i]) && std::isfinite(out.sr[i]) && std::isfinite(out.ar[i]))
          << static_cast<int>(isa) << " vertex " << i;
      EXPECT_EQ(out.dr[i], 0.0f) << static_cast<int>(isa) << " vertex " << i;
    }
    EXPECT_NEAR(out.ar[0], 0.5f, 1e-6f) << static_cast<int>(isa);
    EXPECT_NEAR(out.ar[1], 0.5f / 1.3125f, 1e-6f) << static_cast<int>(isa);
  }
}

}  // namespace
}  // namespace lightcast
