// The scene-wide sections of a request: camera, image, output, lighting, lights, materials.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "api/json_reader.h"
#include "api/limits.h"
#include "core/scene.h"

namespace lightcast::api {

// `base`: what fields not given keep (a view's camera and image over the scene's, read_views).
Camera read_camera(const JsonValue& value, const Camera& base = {});
ImageSettings read_image(const JsonValue& value, const Limits& limits,
                         const ImageSettings& base = {});
// 413 too_large at `path` for an image over the limits (read_image calls it; the scene parser
// for the default image of a scene that gives none).
void check_image_size(const ImageSettings& image, const Limits& limits, const std::string& path);
OutputSettings read_output(const JsonValue& value);
LightModel read_lighting(const JsonValue& value);
// vertex_output: how the per-vertex answer is written and which of its arrays are sent.
struct VertexOutput {
  VertexEncoding encoding = VertexEncoding::json;
  VertexFields fields = VertexFields::all();
  ColorSpace color_space = ColorSpace::linear;
  std::optional<VertexFormat> format;  // given
};
VertexOutput read_vertex_output(const JsonValue& value);
std::vector<Light> read_lights(const JsonValue& value, const Limits& limits);
std::map<std::string, Material> read_materials(const JsonValue& value);

Shading read_shading(const JsonValue& value);
Interpolation read_interpolation(const JsonValue& value);

}  // namespace lightcast::api
