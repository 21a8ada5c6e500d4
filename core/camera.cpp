#include "core/camera.h"

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace lightcast {

glm::mat4 view_matrix(const Camera& camera) {
  if (camera.view_matrix) return *camera.view_matrix;
  return glm::lookAtRH(camera.position, camera.target, camera.up);
}

glm::mat4 projection_matrix(const Camera& camera, float aspect) {
  switch (camera.projection) {
    case ProjectionKind::perspective:
      return glm::perspectiveRH_NO(glm::radians(camera.fov_y), aspect, camera.near, camera.far);
    case ProjectionKind::orthographic: {
      const float h = camera.height * 0.5f;
      const float w = h * aspect;
      return glm::orthoRH_NO(-w, w, -h, h, camera.near, camera.far);
    }
    case ProjectionKind::matrix:
      return camera.projection_matrix;
  }
  return glm::mat4(1.0f);
}

std::optional<CameraProblem> check_camera(const Camera& camera) {
  if (!camera.view_matrix) {
    const glm::vec3 dir = camera.target - camera.position;
    if (glm::length(dir) <= 0.0f)
      return CameraProblem{"target", "camera target equals its position: no view direction"};
    if (glm::length(camera.up) <= 0.0f) return CameraProblem{"up", "camera up vector is zero"};
    const float s = glm::length(glm::cross(glm::normalize(dir), glm::normalize(camera.up)));
    if (!(s > 1e-6f))
      return CameraProblem{"up", "camera up vector is parallel to the view direction"};
  } else if (std::abs(glm::determinant(*camera.view_matrix)) < 1e-12f) {
    return CameraProblem{"view_matrix", "view_matrix is singular"};
  }
  if (camera.projection == ProjectionKind::matrix) {
    if (std::abs(glm::determinant(camera.projection_matrix)) < 1e-20f)
      return CameraProblem{"projection_matrix", "projection_matrix is singular"};
    return std::nullopt;
  }
  if (camera.projection == ProjectionKind::perspective) {
    if (!(camera.near > 0.0f))
      return CameraProblem{"near", "near must be > 0 for a perspective camera"};
    if (!(camera.fov_y > 0.0f && camera.fov_y < 180.0f))
      return CameraProblem{"fov_y", "fov_y must be in (0, 180) degrees"};
  } else {
    if (!(camera.height > 0.0f)) return CameraProblem{"height", "height must be > 0"};
  }
  if (!(camera.far > camera.near)) return CameraProblem{"far", "far must be greater than near"};
  return std::nullopt;
}

}  // namespace lightcast
