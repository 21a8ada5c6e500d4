#include "core/lighting.h"

#include <algorithm>
#include <cfloat>
#include <cmath>

namespace lightcast {
namespace {

// norm(x) of the spec, with the zero vector left zero (a light at the vertex, a zero normal):
// every dot product with it is then 0, which is the limit GL implementations take.
glm::vec3 safe_normalize(glm::vec3 v) {
  const float len2 = glm::dot(v, v);
  return len2 > 0.0f ? v / std::sqrt(len2) : glm::vec3(0.0f);
}

}  // namespace

LightingContext prepare_lighting(const LightModel& model, const std::vector<Light>& lights,
                                 const glm::mat4& view) {
  LightingContext ctx;
  ctx.model = model;
  ctx.lights.reserve(lights.size());
  for (const Light& light : lights) {
    // glLight transforms the position by the current ModelView and the spot direction by its
    // upper-left 3x3 (not the inverse transpose).
    const glm::mat4 mv = light.space == LightSpace::world ? view : glm::mat4(1.0f);
    const glm::vec4 p = mv * light.position;
    EyeLight e;
    e.directional = p.w == 0.0f;
    if (e.directional) {
      e.direction = safe_normalize(glm::vec3(p));
    } else {
      e.position = glm::vec3(p) / p.w;
    }
    e.spot = light.spot_cutoff != 180.0f;
    e.spot_direction = safe_normalize(glm::mat3(mv) * light.spot_direction);
    e.spot_exponent = pow_exponent(light.spot_exponent);
    e.spot_cos_cutoff = e.spot ? std::cos(glm::radians(light.spot_cutoff)) : -1.0f;
    e.attenuation = light.attenuation;
    e.ambient = glm::vec3(light.ambient);
    e.diffuse = glm::vec3(light.diffuse);
    e.specular = glm::vec3(light.specular);
    ctx.lights.push_back(e);
  }
  return ctx;
}

LightSums light_sums(const LightingContext& ctx, float shininess, glm::vec3 p, glm::vec3 n) {
  const bool lecture = ctx.model.model == LightingModel::lecture;
  // Direction to the viewer: the eye at the origin (local viewer) or +z (infinite viewer).
  const glm::vec3 to_eye = ctx.model.local_viewer ? safe_normalize(-p) : glm::vec3(0, 0, 1);
  LightSums sums;
  for (const EyeLight& light : ctx.lights) {
    glm::vec3 l;
    float att = 1.0f;
    if (light.directional) {
      l = light.direction;
    } else {
      const glm::vec3 to_light = light.position - p;
      const float d = glm::length(to_light);
      l = safe_normalize(to_light);
      const Attenuation& k = light.attenuation;
      const float denom = k.constant + k.linear * d + k.quadratic * d * d;
      att = denom > 0.0f ? 1.0f / denom : FLT_MAX;
    }
    float spot = 1.0f;
    if (light.spot) {
      // Angle between the spot direction and the ray from the light to the vertex.
      const float c = glm::dot(-l, light.spot_direction);
      spot = c >= light.spot_cos_cutoff ? std::pow(std::max(c, 0.0f), light.spot_exponent.s) : 0.0f;
    }
    const float n_dot_l = glm::dot(n, l);
    const float diffuse = std::max(n_dot_l, 0.0f);
    float specular = 0.0f;
    if (n_dot_l > 0.0f) {  // f_i: no highlight on the unlit side
      float base;
      if (lecture) {
        const glm::vec3 r = 2.0f * n_dot_l * n - l;  // light reflected about n
        base = std::max(glm::dot(r, to_eye), 0.0f);
      } else {
        base = std::max(glm::dot(n, safe_normalize(l + to_eye)), 0.0f);
      }
      specular = shininess == 0.0f ? 1.0f : std::pow(base, shininess);
    }
    const float k = att * spot;
    sums.ambient += (lecture ? 1.0f : k) * light.ambient;
    sums.diffuse += (k * diffuse) * light.diffuse;
    sums.specular += (k * specular) * light.specular;
  }
  return sums;
}

Color light_vertex(const LightingContext& ctx, const Material& m, glm::vec3 p_eye,
                   glm::vec3 n_eye) {
  return combine(ctx.model, m, light_sums(ctx, m.shininess, p_eye, safe_normalize(n_eye)));
}

Material apply_color_material(const Material& m, ColorMaterial mode, const Color& color) {
  Material out = m;
  switch (mode) {
    case ColorMaterial::none:
      break;
    case ColorMaterial::ambient:
      out.ambient = color;
      break;
    case ColorMaterial::diffuse:
      out.diffuse = color;
      break;
    case ColorMaterial::ambient_and_diffuse:
      out.ambient = color;
      out.diffuse = color;
      break;
    case ColorMaterial::specular:
      out.specular = color;
      break;
    case ColorMaterial::emission:
      out.emission = color;
      break;
  }
  return out;
}

}  // namespace lightcast
