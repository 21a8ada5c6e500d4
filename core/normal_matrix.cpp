#include "core/normal_matrix.h"

#include <cmath>

namespace lightcast {

glm::mat3 normal_matrix(const glm::mat4& model_view) {
  const glm::mat3 m(model_view);
  // Cofactor matrix: column i of cof is the cross product of the other two columns of m.
  const glm::mat3 cof(glm::cross(m[1], m[2]), glm::cross(m[2], m[0]), glm::cross(m[0], m[1]));
  const float det = glm::dot(m[0], cof[0]);
  // inverse(m) = transpose(cof) / det, so inverse(m)^T = cof / det.
  const float scale = std::abs(det) > 0.0f && std::isfinite(1.0f / det) ? 1.0f / det : 1.0f;
  return cof * scale;
}

}  // namespace lightcast
