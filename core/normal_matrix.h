// The matrix that carries normals to eye space.
#pragma once

#include <glm/glm.hpp>

namespace lightcast {

// The inverse transpose of the upper-left 3x3 of `model_view` (OpenGL 2.1, 2.11.3). For a
// singular 3x3 (a scale of 0 on some axis), the transpose of the cofactor matrix is used: it is
// the inverse transpose times the determinant wherever that exists, and still maps the normals of
// the flattened surface onto the one direction that remains perpendicular to it.
glm::mat3 normal_matrix(const glm::mat4& model_view);

}  // namespace lightcast
