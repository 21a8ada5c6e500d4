#include "core/turntable.h"

#include <cmath>
#include <string>

#include "core/camera.h"
#include "core/error.h"

namespace lightcast {

std::vector<Camera> turntable_cameras(const Camera& camera, const Turntable& turntable,
                                      const std::optional<BoundingSphere>& sphere, float aspect) {
  const glm::vec3 axis = turntable.axis.value_or(camera.up);
  if (!(glm::length(axis) > 0.0f)) throw SceneError("turntable axis is zero", "/turntable/axis");
  std::vector<Camera> cameras;
  cameras.reserve(size_t(std::max(0, turntable.frames)));
  const auto azimuth_of = [&](double start, int k) {
    // The step in double: frame 9 of 36 at 90 degrees exactly (cos_sin_degrees is exact there).
    return start + 360.0 * double(k) / double(turntable.frames);
  };
  if (camera.fit) {
    if (!sphere) {
      throw SceneError(
          "the turntable's camera.fit needs geometry to frame, and the scene's objects have no "
          "vertices",
          "/camera/fit");
    }
    const double a0 = turntable.azimuth.value_or(camera.fit->azimuth);
    const float el = turntable.elevation.value_or(camera.fit->elevation);
    for (int k = 0; k < turntable.frames; ++k) {
      Camera c = camera;
      c.up = axis;
      c.fit->azimuth = float(azimuth_of(a0, k));
      c.fit->elevation = el;
      cameras.push_back(fitted_camera(c, *sphere, aspect));
    }
    return cameras;
  }
  if (camera.view_matrix) {
    throw SceneError(
        "a turntable orbits the camera's target: give the camera position and target (or fit), "
        "not view_matrix",
        "/camera/view_matrix");
  }
  const glm::dvec3 target(camera.target);
  const glm::dvec3 offset = glm::dvec3(camera.position) - target;
  const double distance = glm::length(offset);
  if (!(distance > 0.0)) {
    throw SceneError("a turntable orbits the camera's target, and the camera is on it",
                     "/camera/position");
  }
  const glm::dvec2 angles = orbit_angles(axis, offset);
  const double a0 = turntable.azimuth ? double(*turntable.azimuth) : angles.x;
  const double el = turntable.elevation ? double(*turntable.elevation) : angles.y;
  for (int k = 0; k < turntable.frames; ++k) {
    const OrbitFrame frame = orbit_frame(axis, azimuth_of(a0, k), el);
    Camera c = camera;
    c.position = glm::vec3(target + frame.back * distance);
    // Looking along the axis (elevation +-90), the axis cannot be up: the orbit's own is.
    const bool along =
        std::abs(glm::dot(frame.back, glm::normalize(glm::dvec3(axis)))) > 1.0 - 1e-6;
    c.up = along ? glm::vec3(frame.up) : axis;
    if (auto problem = check_camera(c))
      throw SceneError("turntable frame " + std::to_string(k) + ": " + problem->message,
                       "/turntable");
    cameras.push_back(c);
  }
  return cameras;
}

}  // namespace lightcast
