#include "api/json_views.h"

#include <glm/geometric.hpp>
#include <string>

#include "api/json_settings.h"
#include "api/json_values.h"

namespace lightcast::api {

std::vector<View> read_views(const JsonValue& value, const Scene& scene, const Limits& limits) {
  const auto a = value.array();
  const size_t count = element_count(a);
  if (count == 0) value.fail("views must hold at least one view (or leave views out)");
  if (count > limits.max_views) {
    value.fail_too_large(std::to_string(count) + " views is over the limit of " +
                         std::to_string(limits.max_views));
  }
  std::vector<View> views;
  views.reserve(count);
  size_t i = 0;
  for (simdjson::dom::element e : a) {
    const JsonValue v = value.element_at(e, i++);
    JsonObject o = v.object({"camera", "image"});
    View view{scene.camera, scene.image};
    if (auto c = o.take("camera")) view.camera = read_camera(*c, scene.camera);
    if (auto im = o.take("image")) view.image = read_image(*im, limits, scene.image);
    o.finish();
    views.push_back(std::move(view));
  }
  return views;
}

Turntable read_turntable(const JsonValue& value, const Limits& limits) {
  JsonObject o = value.object({"frames", "axis", "elevation", "azimuth"});
  Turntable t;
  if (auto v = o.take("frames")) {
    t.frames = int(v->integer_up_to_limit(1, int64_t(limits.max_views)));
  } else if (size_t(t.frames) > limits.max_views) {
    value.fail_too_large("the default of " + std::to_string(t.frames) +
                         " frames is over the limit of " + std::to_string(limits.max_views) +
                         " views (give turntable.frames)");
  }
  if (auto v = o.take("axis")) {
    t.axis = read_vec3(*v);
    if (!(glm::length(*t.axis) > 0.0f)) v->fail("turntable axis is zero");
  }
  if (auto v = o.take("elevation")) t.elevation = v->float_in(-90.0, 90.0);
  if (auto v = o.take("azimuth")) t.azimuth = v->to_float();
  o.finish();
  return t;
}

void check_views(const Scene& scene) {
  if (!scene.views.empty() && scene.turntable) {
    throw ApiException(
        invalid_scene("/turntable", "give views or turntable, not both (a turntable is views)"));
  }
  if (!scene.output.animated) return;
  if (scene.views.empty() && !scene.turntable) {
    throw ApiException(invalid_scene(
        "/output/animated", "an animation is of several views: give views or a turntable"));
  }
  if (scene.output.format != ImageFormat::png) {
    throw ApiException(
        invalid_scene("/output/animated", "an animation is an animated PNG: format must be png"));
  }
  for (size_t i = 1; i < scene.views.size(); ++i) {
    const auto size = [](const ImageSettings& im) {
      return im.region ? glm::ivec2(im.region->x1 - im.region->x0, im.region->y1 - im.region->y0)
                       : glm::ivec2(im.width, im.height);
    };
    if (size(scene.views[i].image) != size(scene.views[0].image)) {
      throw ApiException(
          invalid_scene("/views/" + std::to_string(i) + "/image",
                        "the frames of an animated PNG have one size: view " + std::to_string(i) +
                            " is " + std::to_string(size(scene.views[i].image).x) + "x" +
                            std::to_string(size(scene.views[i].image).y) + ", view 0 " +
                            std::to_string(size(scene.views[0].image).x) + "x" +
                            std::to_string(size(scene.views[0].image).y)));
    }
  }
}

}  // namespace lightcast::api
