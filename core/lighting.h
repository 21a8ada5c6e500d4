// The OpenGL 1.x fixed-function lighting equation (OpenGL 2.1, section 2.14.1) and the "lecture"
// model of API.md, evaluated in eye space.
//
// Two implementations of one equation: light_vertex() is the scalar, spec-literal form (used for
// per-sample Phong shading and as the reference in tests); lighting_batch.h is the vectorised
// structure-of-arrays form used to light whole meshes. Both split the equation the same way:
//
//   c = e_m + a_m * a_s + a_m * A + d_m * D + s_m * S
//   A = sum_i att_i spot_i a_i          (lecture: sum_i a_i, ambient not attenuated)
//   D = sum_i att_i spot_i (n . L_i)+ d_i
//   S = sum_i att_i spot_i f_i (n . h_i)+^shininess s_i
//
// which is the spec's sum with the material colours taken out of it, so that per-vertex materials
// (color_material) cost nothing in the light loop.
#pragma once

#include <vector>

#include "core/pow_exponent.h"
#include "core/scene.h"

namespace lightcast {

// One light, carried to eye space and reduced to what the equation reads.
struct EyeLight {
  glm::vec3 position{0.0f};   // positional: P_i / w in eye space
  glm::vec3 direction{0.0f};  // directional: unit vector towards the light, eye space
  bool directional = true;
  glm::vec3 spot_direction{0.0f, 0.0f, -1.0f};  // unit, eye space
  bool spot = false;                            // spot_cutoff != 180
  PowExponent spot_exponent;                    // .s is the exponent
  float spot_cos_cutoff = -1.0f;
  Attenuation attenuation;
  glm::vec3 ambient{0.0f}, diffuse{0.0f}, specular{0.0f};
};

// Everything the equation needs besides the material and the vertex.
struct LightingContext {
  LightModel model;
  std::vector<EyeLight> lights;
};

// Carries the scene's lights to eye space: "world" lights through `view` (position by the 4x4,
// spot direction by its upper-left 3x3, as glLight does), "eye" lights as given.
LightingContext prepare_lighting(const LightModel& model, const std::vector<Light>& lights,
                                 const glm::mat4& view);

// The sums A, D, S above for one vertex.
struct LightSums {
  glm::vec3 ambient{0.0f}, diffuse{0.0f}, specular{0.0f};
};

// A, D, S at eye-space position p with unit normal n (zero normal allowed: no diffuse, no
// specular), for a material of the given shininess.
LightSums light_sums(const LightingContext& ctx, float shininess, glm::vec3 p, glm::vec3 n);

// The two colours of GL's colour sum, each clamped: primary (alpha = diffuse alpha) and secondary
// (the specular terms with separate_specular; zero otherwise). GL interpolates them separately
// across a primitive and adds them per fragment (OpenGL 2.1, 3.9), so Gouraud shading needs both.
struct ColorParts {
  Color primary;
  glm::vec3 secondary;
};
// Inline: it runs once per vertex and per Phong sample, and out of line it cost as much as the
// lighting kernel (bench/render_bench profile).
inline ColorParts combine_parts(const LightModel& model, const Material& m, const LightSums& sums) {
  const glm::vec3 primary =
      glm::vec3(m.emission) + glm::vec3(m.ambient) * glm::vec3(model.ambient) +
      glm::vec3(m.ambient) * sums.ambient + glm::vec3(m.diffuse) * sums.diffuse;
  const glm::vec3 specular = glm::vec3(m.specular) * sums.specular;
  const float alpha = glm::clamp(m.diffuse.a, 0.0f, 1.0f);
  const auto clamp01 = [](glm::vec3 c) { return glm::clamp(c, glm::vec3(0.0f), glm::vec3(1.0f)); };
  // GL_SINGLE_COLOR: the specular terms are part of the primary colour.
  if (!model.separate_specular) return {Color(clamp01(primary + specular), alpha), glm::vec3(0.0f)};
  return {Color(clamp01(primary), alpha), clamp01(specular)};
}

// The colour sum: clamp(primary + secondary).
inline Color color_sum(const ColorParts& c) {
  return Color(glm::clamp(glm::vec3(c.primary) + c.secondary, glm::vec3(0.0f), glm::vec3(1.0f)),
               c.primary.a);
}

// Puts the material back in: color_sum(combine_parts(...)).
inline Color combine(const LightModel& model, const Material& m, const LightSums& sums) {
  return color_sum(combine_parts(model, m, sums));
}

// The lit colour of one vertex: combine(light_sums(...)). n need not be unit; it is normalized
// (GL_NORMALIZE). For the back colour of two-sided lighting pass the back material and -n.
Color light_vertex(const LightingContext& ctx, const Material& m, glm::vec3 p_eye, glm::vec3 n_eye);

// glColorMaterial: the material with the tracked property replaced by the vertex colour.
Material apply_color_material(const Material& m, ColorMaterial mode, const Color& color);

}  // namespace lightcast
