// The turntable shorthand (Scene::turntable): its frames' cameras, orbiting about an axis at one
// elevation, evenly spaced in azimuth. Pure math on the scene model.
#pragma once

#include <optional>
#include <vector>

#include "core/camera_fit.h"
#include "core/scene.h"

namespace lightcast {

// The cameras of `turntable`'s frames, frame k at azimuth a0 + 360 k / frames about the axis
// (turntable.axis, else camera.up), in camera.fit's orbit convention (docs/API.md).
// - `camera` has a fit: each frame is that camera with up = the axis and the fit's azimuth and
//   elevation set (defaults: the fit's own), fitted to `sphere` (fitted_camera) for `aspect`.
// - Otherwise: each frame looks at camera.target from its distance to camera.position, up the
//   axis (the frame's own up when it looks along the axis); the defaults are the angles of the
//   scene camera's position, so that frame 0 is the scene's camera.
// Throws SceneError at /turntable/... (or /camera/...) for what cannot orbit: a camera given by
// view_matrix, a position on the target, a zero axis, a fit without geometry (sphere nullopt).
std::vector<Camera> turntable_cameras(const Camera& camera, const Turntable& turntable,
                                      const std::optional<BoundingSphere>& sphere, float aspect);

}  // namespace lightcast
