// Camera matrices exactly as gluLookAt / gluPerspective / glOrtho build them.
#pragma once

#include <optional>
#include <string>

#include "core/scene.h"

namespace lightcast {

// The ModelView of the camera: view_matrix if given, else gluLookAt(position, target, up).
glm::mat4 view_matrix(const Camera& camera);

// The projection for an image of the given aspect ratio (width / height).
glm::mat4 projection_matrix(const Camera& camera, float aspect);

// Why the camera cannot form an image, with the offending field name ("up", "near", ...),
// or nullopt when it is usable.
struct CameraProblem {
  std::string field;
  std::string message;
};
std::optional<CameraProblem> check_camera(const Camera& camera);

}  // namespace lightcast
