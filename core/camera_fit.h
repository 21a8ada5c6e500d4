// camera.fit: a camera placed so that the bounding sphere of the scene's geometry fills the frame.
// Pure math on the scene model (no JSON); api/ calls fit_camera once every object's geometry is
// known (after the files are loaded), and the scene then holds an ordinary camera.
#pragma once

#include <optional>
#include <string>

#include "core/scene.h"

namespace lightcast {

struct BoundingSphere {
  glm::vec3 center{0.0f};
  float radius = 0.0f;
};

// The bounding sphere of every object's vertices after Object::model: meshes (stored ones too),
// loaded files and primitives (their tessellation, whose vertices lie on the analytic surface).
// The centre is that of the points' axis-aligned box, the radius the distance of the farthest
// point from it (exact for shapes symmetric about their box centre, within sqrt(3) of the
// smallest sphere for any). nullopt when there is no vertex at all. Throws Cancelled when the
// request is cancelled.
std::optional<BoundingSphere> scene_bounds(const Scene& scene);

// The camera `camera.fit` asks for (its fit, fov_y, target/up, projection kind) placed around
// `sphere` for an image of the given aspect (width / height): position, target, up, near, far
// and (orthographic) height set; fit cleared. The conventions are docs/API.md's ("camera.fit").
// Throws SceneError at /camera/target when a given target lies so far beyond the sphere that
// the camera would have to stand behind it, at /camera/fit when the camera would not be finite
// or usable (check_camera) in float precision.
// camera.fit's orbit (docs/API.md): seen from (azimuth, elevation) degrees about `up`, the unit
// direction from the orbit centre toward the camera and the camera's own up (orthogonal to it).
struct OrbitFrame {
  glm::dvec3 back, up;
};
OrbitFrame orbit_frame(const glm::vec3& up, double azimuth, double elevation);
// Its inverse: the (azimuth, elevation) in degrees of `direction` (nonzero) about `up`.
glm::dvec2 orbit_angles(const glm::vec3& up, const glm::dvec3& direction);

Camera fitted_camera(const Camera& camera, const BoundingSphere& sphere, float aspect);

}  // namespace lightcast
