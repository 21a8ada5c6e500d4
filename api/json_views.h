// Several views in one request: "views" (each a camera and an image merged over the scene's) and
// the "turntable" shorthand. docs/API.md "Several views".
#pragma once

#include <vector>

#include "api/json_reader.h"
#include "api/limits.h"
#include "core/scene.h"

namespace lightcast::api {

// "views": a non-empty array of {"camera": {...}, "image": {...}}, both optional, each merged
// over `scene`'s camera and image as given (read_camera / read_image with a base): fields a view
// leaves out are the scene's. 413 at /views over limits.max_views.
std::vector<View> read_views(const JsonValue& value, const Scene& scene, const Limits& limits);

// "turntable": {"frames", "axis", "elevation", "azimuth"}; frames 1..limits.max_views.
Turntable read_turntable(const JsonValue& value, const Limits& limits);

// The request-wide checks of views, once the scene is read: views and turntable not both; an
// animated answer's frames all of one size. Throws ApiException (422) with the field's pointer.
void check_views(const Scene& scene);

}  // namespace lightcast::api
