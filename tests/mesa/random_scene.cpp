#include "tests/mesa/random_scene.h"

#include <cmath>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <optional>

#include "tests/mesa/rand.h"

namespace lightcast::mesa {

// A light as the equation sees it at one vertex, in double.
EyeLightD eye_light(const Light& l, const glm::mat4& view) {
  const glm::dmat4 mv = l.space == LightSpace::world ? glm::dmat4(view) : glm::dmat4(1.0);
  const glm::dvec4 p = mv * glm::dvec4(l.position);
  EyeLightD e;
  e.directional = p.w == 0.0;
  e.position_or_direction = e.directional ? glm::normalize(glm::dvec3(p)) : glm::dvec3(p) / p.w;
  e.spot = l.spot_cutoff != 180.0f;
  e.spot_direction = glm::normalize(glm::dmat3(mv) * glm::dvec3(l.spot_direction));
  e.cos_cutoff = std::cos(glm::radians(static_cast<double>(l.spot_cutoff)));
  return e;
}

namespace {

// Spot cones on directional lights too: the spec's spot factor is written for a positional light
// (the ray from P_i to V), but with the ray taken as -L both Mesa and lightcast give w = 0 lights
// a cone that lights all vertices alike or none; checked by hand, then left in the mix.
Light random_light(Rand& r, const glm::mat4& view, bool plain) {
  Light l;
  const int kind = r.integer(0, plain ? 1 : 2);  // 0 directional, 1 point, 2 spot
  l.ambient = r.color(0.0, 0.3, 0.0);
  l.diffuse = r.color(0.0, 0.8, 0.0);
  l.specular = r.color(0.0, 0.8, 0.0);
  if (kind == 0) {
    l.position =
        glm::vec4(glm::vec3(r.unit_d() * r.uniform(0.5, 2.0)), 0.0f);  // not unit: GL normalizes
  } else {
    // Homogeneous positions with w != 1 too: the light is at xyz / w.
    const float w = r.chance(0.3) ? r.uniformf(0.25, 4.0) : 1.0f;
    l.position = glm::vec4(r.in_box(4.0) * w, w);
  }
  if (kind == 0 && !plain && r.chance(0.3)) {
    // Near the direction the light travels, so that the cone often holds the whole object.
    l.spot_direction = -glm::vec3(l.position) + glm::vec3(r.unit_d() * 0.5);
    l.spot_cutoff = r.uniformf(5.0, 90.0);
    l.spot_exponent = r.chance(0.2) ? 0.0f : r.exponentf(0.0, 128.0);
  }
  if (kind == 2) {
    // Aim near the object (at the world origin) so that the cone lights part of it.
    const glm::vec3 at = r.in_box(1.0);
    const glm::vec3 p = glm::vec3(l.position) / l.position.w;
    l.spot_direction =
        (glm::normalize(at - p) + glm::vec3(r.unit_d() * 0.3)) * r.uniformf(0.5, 2.0);
    l.spot_cutoff = r.chance(0.1) ? 90.0f : r.uniformf(5.0, 90.0);
    l.spot_exponent = r.chance(0.2) ? 0.0f : r.exponentf(0.0, 128.0);
  }
  // Attenuation is drawn for directional lights too: GL ignores it there.
  if (!plain && r.chance(0.5)) {
    l.attenuation.constant = r.uniformf(0.2, 2.0);
    l.attenuation.linear = r.chance(0.7) ? r.uniformf(0.0, 1.0) : 0.0f;
    l.attenuation.quadratic = r.chance(0.7) ? r.uniformf(0.0, 0.5) : 0.0f;
  }
  if (r.chance(0.5)) {
    // A light fixed to the eye: give it where the world light would have been, in eye space.
    l.space = LightSpace::eye;
    l.position = view * l.position;
    l.spot_direction = glm::mat3(view) * l.spot_direction;
  }
  return l;
}

Material random_material(Rand& r) {
  Material m;
  m.ambient = r.color(0.0, 1.0, 0.0);
  m.diffuse = r.color(0.0, 1.0, 0.0);
  m.specular = r.color(0.0, 1.0, 0.0);
  m.emission = r.color(0.0, 0.4, 0.0);
  // Half the shininesses low, or highlights would be too narrow to show at random vertices.
  m.shininess = r.chance(0.15) ? 0.0f : r.exponentf(0.0, r.chance(0.5) ? 10.0 : 128.0);
  return m;
}

glm::mat4 random_view(Rand& r) {
  for (;;) {
    const glm::vec3 eye(r.unit_d() * r.uniform(4.0, 12.0));
    const glm::vec3 target = r.in_box(1.0);
    const glm::vec3 up(r.unit_d());
    if (glm::length(glm::cross(glm::normalize(target - eye), up)) > 0.1f)
      return glm::lookAt(eye, target, up);
  }
}

// T * R * S with a non-uniform (sometimes mirroring) scale.
glm::mat4 random_model(Rand& r) {
  glm::vec3 scale;
  for (int k = 0; k < 3; ++k)
    scale[k] = static_cast<float>(std::exp(r.uniform(std::log(0.25), std::log(4.0)))) *
               (r.chance(0.1) ? -1.0f : 1.0f);
  glm::mat4 m = glm::translate(glm::mat4(1.0f), r.in_box(1.5));
  m = glm::rotate(m, r.uniformf(0.0, 2.0 * M_PI), glm::vec3(r.unit_d()));
  return glm::scale(m, scale);
}

bool attenuated_or_spot(const Light& l) {
  return l.spot_cutoff != 180.0f || l.attenuation.constant != 1.0f ||
         l.attenuation.linear != 0.0f || l.attenuation.quadratic != 0.0f;
}

enum class VertexCheck { ok, cone_boundary, singular };

VertexCheck check_vertex(const std::vector<EyeLightD>& lights, bool local_viewer, bool two_side,
                         glm::dvec3 v, glm::dvec3 n) {
  if (glm::length(v) < 0.3) return VertexCheck::singular;
  const glm::dvec3 to_eye = local_viewer ? glm::normalize(-v) : glm::dvec3(0, 0, 1);
  for (const EyeLightD& l : lights) {
    glm::dvec3 to_light = l.position_or_direction;
    if (!l.directional) {
      to_light = l.position_or_direction - v;
      if (glm::length(to_light) < 0.3) return VertexCheck::singular;
      to_light = glm::normalize(to_light);
    }
    if (std::abs(glm::dot(n, to_light)) < kFacingMargin) return VertexCheck::singular;
    // A half vector near zero has an ill-conditioned direction; it matters where a highlight is
    // evaluated: n.L > 0 on the front, or on either side with two-sided lighting.
    const bool highlight = two_side || glm::dot(n, to_light) > 0.0;
    if (highlight && glm::length(to_light + to_eye) < 0.01) return VertexCheck::singular;
    if (l.spot && std::abs(glm::dot(-to_light, l.spot_direction) - l.cos_cutoff) < kConeMargin)
      return VertexCheck::cone_boundary;
  }
  return VertexCheck::ok;
}

// One attempt; nullopt when the configuration leaves (almost) no usable vertex.
std::optional<MesaScene> try_scene(Rand& r, const SceneOptions& options, Exclusions& excluded) {
  MesaScene s;
  s.view = random_view(r);
  s.model_matrix = random_model(r);
  s.model.ambient = r.color(0.0, 0.4, 0.0);
  s.model.local_viewer = r.chance(0.5);
  s.model.two_side = r.chance(0.5);
  s.model.separate_specular = r.chance(0.5);
  const int lights = r.integer(1, options.max_lights);
  for (int i = 0; i < lights; ++i)
    s.lights.push_back(random_light(r, s.view, options.shininess_zero));
  s.front = random_material(r);
  s.back = r.chance(0.5) ? s.front : random_material(r);
  if (options.shininess_zero) s.front.shininess = s.back.shininess = 0.0f;
  s.color_material = static_cast<ColorMaterial>(r.integer(0, 5));

  // Exclusion 1 (GL-LIGHTING.md): shininess 0 with an attenuated or spot light.
  bool quirky = false;
  for (const Light& l : s.lights) quirky = quirky || attenuated_or_spot(l);
  if (quirky) {
    for (Material* m : {&s.front, &s.back}) {
      if (m->shininess == 0.0f) {
        m->shininess = r.uniformf(0.5, 128.0);
        ++excluded.shininess_zero_with_attenuation_or_spot;
      }
    }
  }
  // Exclusion 2: two-sided where only one side has shininess 0.
  if (s.model.two_side && (s.front.shininess == 0.0f) != (s.back.shininess == 0.0f)) {
    s.back.shininess = s.front.shininess;
    ++excluded.two_side_one_shininess_zero;
  }

  std::vector<EyeLightD> eye_lights;
  for (const Light& l : s.lights) eye_lights.push_back(eye_light(l, s.view));
  const glm::dmat4 mv = glm::dmat4(s.view) * glm::dmat4(s.model_matrix);
  const glm::dmat3 normal_matrix = glm::inverseTranspose(glm::dmat3(mv));
  // A multiple of 3: lightcast gets the vertices as a triangle list.
  const int count = 3 * (r.integer(options.min_vertices, options.max_vertices) / 3);
  int tries = 0;
  while (static_cast<int>(s.positions.size()) < count) {
    // Some configurations are degenerate for almost every vertex (a directional light straight
    // towards the infinite viewer has no half vector): give up on them.
    if (++tries > 100 * count) return std::nullopt;
    const glm::vec3 p = r.in_box(1.0);
    const glm::vec3 n(r.unit_d() * r.uniform(0.2, 3.0));
    const Color c = r.color(0.0, 1.0, 0.0);
    const glm::dvec3 v(mv * glm::dvec4(glm::dvec3(p), 1.0));
    const glm::dvec3 ne = glm::normalize(normal_matrix * glm::dvec3(n));
    // Exclusion 3 (GL-LIGHTING.md): the spot cone boundary, by a margin; and the singular points.
    switch (check_vertex(eye_lights, s.model.local_viewer, s.model.two_side, v, ne)) {
      case VertexCheck::cone_boundary:
        ++excluded.cone_boundary_vertices;
        continue;
      case VertexCheck::singular:
        ++excluded.singular_vertices;
        continue;
      case VertexCheck::ok:
        break;
    }
    s.positions.push_back(p);
    s.normals.push_back(n);
    s.colors.push_back(c);
  }
  return s;
}

}  // namespace

MesaScene random_scene(std::mt19937& rng, const SceneOptions& options, Exclusions& excluded) {
  Rand r(rng);
  for (;;) {
    if (std::optional<MesaScene> s = try_scene(r, options, excluded)) return *std::move(s);
    ++excluded.degenerate_scenes;
  }
}

}  // namespace lightcast::mesa
