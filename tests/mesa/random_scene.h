// Random lighting configurations for comparing lightcast with Mesa: every kind of light, random
// materials, cameras, non-uniformly scaled models, light-model switches and colour-material
// modes, with the few configurations where Mesa 22.3 departs from the spec
// (/work/shared/GL-LIGHTING.md) left out by construction.
#pragma once

#include <random>

#include "tests/mesa/mesa_reference.h"

namespace lightcast::mesa {

// How often each exclusion had to step in, to say what was left out.
struct Exclusions {
  // Shininess 0 redrawn because the scene has an attenuated or spot light (Mesa then uses
  // (n.L)^(n.L) as the specular factor).
  int shininess_zero_with_attenuation_or_spot = 0;
  // Two-sided with exactly one side of shininess 0 (Mesa's pow(0,0) is then 0): back made equal.
  int two_side_one_shininess_zero = 0;
  // Vertices redrawn for lying within kConeMargin of a spot cone (Mesa counts the boundary as
  // outside; float rounding decides either way).
  int cone_boundary_vertices = 0;
  // Vertices redrawn where the equation itself is discontinuous or undefined, so that two correct
  // float implementations may disagree: n.L within kFacingMargin of 0 (the highlight switches on
  // with f_i), a vertex at the eye (local viewer) or at a positional light, a half vector near 0.
  int singular_vertices = 0;
  // Whole configurations redrawn because nearly every vertex was singular.
  int degenerate_scenes = 0;
};

// |cos(angle to the spot axis) - cos(cutoff)| of every kept vertex is above this.
inline constexpr double kConeMargin = 1e-3;
// |n.L| of every kept vertex and light is above this.
inline constexpr double kFacingMargin = 1e-3;

struct SceneOptions {
  int max_lights = 8;
  // Only lights without spot cone or attenuation, and shininess 0 on both sides: the case the
  // exclusions above mostly remove, kept where Mesa follows the spec.
  bool shininess_zero = false;
  int min_vertices = 9;
  int max_vertices = 36;
};

MesaScene random_scene(std::mt19937& rng, const SceneOptions& options, Exclusions& excluded);

// A light as the equation sees it, in double: glLight's eye-space position (the point, or the
// unit direction towards a directional light), spot axis and cos(cutoff). For the margins above.
struct EyeLightD {
  bool directional;
  glm::dvec3 position_or_direction;
  bool spot;
  glm::dvec3 spot_direction;
  double cos_cutoff;
};
EyeLightD eye_light(const Light& l, const glm::mat4& view);

}  // namespace lightcast::mesa
