#include "core/camera_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/camera.h"
#include "core/cancellation.h"
#include "core/error.h"
#include "core/primitives.h"

namespace lightcast {
namespace {

// Every vertex of every object, in world space, to `f`.
template <class F>
void for_each_world_point(const Scene& scene, F&& f) {
  CancelPoll poll;
  auto points = [&](const std::vector<float>& positions, const glm::mat4& model) {
    const glm::dmat4 m(model);
    for (size_t i = 0; i + 2 < positions.size(); i += 3) {
      const glm::dvec4 p = m * glm::dvec4(positions[i], positions[i + 1], positions[i + 2], 1.0);
      f(p.w == 1.0 ? glm::dvec3(p) : glm::dvec3(p) / p.w);
      poll.tick();
    }
  };
  for (size_t index = 0; index < scene.objects.size(); ++index) {
    const Object& o = scene.objects[index];
    if (const Mesh* mesh = mesh_of(o)) {
      points(mesh->positions, o.model);
    } else if (const auto* file = std::get_if<FileGeometry>(&o.geometry)) {
      if (file->loaded) points(file->loaded->mesh.positions, o.model);
    } else if (const auto* primitive = std::get_if<Primitive>(&o.geometry)) {
      Mesh mesh;
      try {
        mesh = tessellate(*primitive);
      } catch (const SceneError& e) {
        throw SceneError(e.what(), "/objects/" + std::to_string(index) +
                                       (e.field().empty() ? "" : "/" + e.field()));
      }
      points(mesh.positions, o.model);
    }
  }
}

// The rotation by the shortest arc taking +y to `up` (unit), applied to v. For up = -y, the
// half turn about +x.
glm::dvec3 rotate_from_y(const glm::dvec3& up, const glm::dvec3& v) {
  const glm::dvec3 y(0.0, 1.0, 0.0);
  const double c = glm::dot(y, up);
  if (c < -1.0 + 1e-12) return glm::dvec3(v.x, -v.y, -v.z);
  const glm::dvec3 k = glm::cross(y, up);  // |k| = sin(angle)
  // Rodrigues with the unnormalised axis: v c + (k x v) + k (k.v) / (1 + c).
  return v * c + glm::cross(k, v) + k * (glm::dot(k, v) / (1.0 + c));
}

// cos and sin of an angle in degrees, exact at the multiples of 90 (azimuth 90 puts the camera
// on +x, not 8.7e-17 off it).
glm::dvec2 cos_sin_degrees(double degrees) {
  double d = std::fmod(degrees, 360.0);
  if (d < 0.0) d += 360.0;
  if (d == 0.0) return {1.0, 0.0};
  if (d == 90.0) return {0.0, 1.0};
  if (d == 180.0) return {-1.0, 0.0};
  if (d == 270.0) return {0.0, -1.0};
  const double r = glm::radians(d);
  return {std::cos(r), std::sin(r)};
}

}  // namespace

OrbitFrame orbit_frame(const glm::vec3& orbit_up, double azimuth, double elevation) {
  const glm::dvec3 up = glm::normalize(glm::dvec3(orbit_up));
  const glm::dvec3 front = rotate_from_y(up, glm::dvec3(0.0, 0.0, 1.0));  // azimuth 0
  const glm::dvec3 side = glm::cross(up, front);                          // azimuth 90
  const glm::dvec2 az = cos_sin_degrees(azimuth);
  const glm::dvec2 el = cos_sin_degrees(elevation);
  const glm::dvec3 horizontal = az.x * front + az.y * side;
  return {el.x * horizontal + el.y * up, -el.y * horizontal + el.x * up};
}

glm::dvec2 orbit_angles(const glm::vec3& orbit_up, const glm::dvec3& direction) {
  const glm::dvec3 up = glm::normalize(glm::dvec3(orbit_up));
  const glm::dvec3 front = rotate_from_y(up, glm::dvec3(0.0, 0.0, 1.0));
  const glm::dvec3 side = glm::cross(up, front);
  const glm::dvec3 d = glm::normalize(direction);
  const double elevation = glm::degrees(std::asin(std::clamp(glm::dot(d, up), -1.0, 1.0)));
  const double azimuth = glm::degrees(std::atan2(glm::dot(d, side), glm::dot(d, front)));
  return {azimuth, elevation};
}

std::optional<BoundingSphere> scene_bounds(const Scene& scene) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  glm::dvec3 lo(inf), hi(-inf);
  bool any = false;
  for_each_world_point(scene, [&](const glm::dvec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
    any = true;
  });
  if (!any) return std::nullopt;
  const glm::dvec3 c = (lo + hi) * 0.5;
  double r2 = 0.0;
  for_each_world_point(scene, [&](const glm::dvec3& p) {
    const glm::dvec3 d = p - c;
    r2 = std::max(r2, glm::dot(d, d));
  });
  return BoundingSphere{glm::vec3(c), float(std::sqrt(r2))};
}

Camera fitted_camera(const Camera& camera, const BoundingSphere& sphere, float aspect) {
  const CameraFit fit = camera.fit.value_or(CameraFit{});
  Camera out = camera;
  out.fit.reset();
  out.view_matrix.reset();

  const glm::dvec3 up = glm::normalize(glm::dvec3(camera.up));
  const OrbitFrame frame = orbit_frame(camera.up, fit.azimuth, fit.elevation);
  const glm::dvec2 el = cos_sin_degrees(fit.elevation);
  const glm::dvec3 back = frame.back, cam_up = frame.up;
  const glm::dvec3 right = glm::cross(cam_up, back);

  const glm::dvec3 centre(sphere.center);
  // A point has no size to fit: it is fitted as a unit sphere.
  const double r = sphere.radius > 0.0f ? double(sphere.radius) : 1.0;
  const double fit_r = r * (1.0 + double(fit.margin));
  const glm::dvec3 target = fit.target_given ? glm::dvec3(camera.target) : centre;
  // The sphere's centre in the camera's frame, the camera at target + back * (offset + depth).
  const glm::dvec3 rel = centre - target;
  const double x = std::abs(glm::dot(rel, right));
  const double y = std::abs(glm::dot(rel, cam_up));
  const double offset = glm::dot(rel, back);  // the centre's depth is (distance - offset)

  double depth = 0.0;  // of the sphere's centre in front of the camera
  if (camera.projection == ProjectionKind::orthographic) {
    const double half_h = std::max(y + fit_r, (x + fit_r) / double(aspect));
    out.height = float(2.0 * half_h);
    depth = 2.0 * r;
  } else {
    // Inside the plane of half-angle a through the eye: depth >= (|off-axis| cos a + R) / sin a.
    const double a = glm::radians(double(camera.fov_y)) * 0.5;
    const double b = std::atan(double(aspect) * std::tan(a));
    depth =
        std::max((y * std::cos(a) + fit_r) / std::sin(a), (x * std::cos(b) + fit_r) / std::sin(b));
  }
  const double distance = depth - offset;
  if (!(distance > depth * 1e-6)) {
    throw SceneError(
        "camera.fit: the target is so far behind the geometry, seen from this azimuth and "
        "elevation, that no camera looking at it frames the geometry (give another target, or "
        "none: the bounding sphere's centre)",
        "/camera/target");
  }
  out.target = glm::vec3(target);
  out.position = glm::vec3(target + back * distance);
  // The orbit's up, unless the view is along it (elevation +-90): then the camera's own.
  out.up = std::abs(el.x) > 1e-3 ? glm::vec3(up) : glm::vec3(cam_up);
  // Halfway between the eye and the sphere, and half a radius behind it.
  out.near = float((depth - r) * 0.5);
  out.far = float(depth + 1.5 * r);
  if (!(out.near > 0.0f)) out.near = float(depth * 1e-4);
  // Bounds near the float range's ends (a radius of 1e38, or 1e-40 a million units out) give a
  // camera that floats cannot hold.
  bool finite = std::isfinite(out.height) && std::isfinite(out.near) && std::isfinite(out.far);
  for (int i = 0; i < 3; ++i) finite = finite && std::isfinite(out.position[i]);
  if (!finite || check_camera(out)) {
    throw SceneError("camera.fit: the scene's bounding sphere (radius " + std::to_string(r) +
                         ") is too large or too small for its distance from the origin to place "
                         "a camera in float precision",
                     "/camera/fit");
  }
  return out;
}

}  // namespace lightcast
