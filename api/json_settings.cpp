#include "api/json_settings.h"

#include <algorithm>
#include <glm/geometric.hpp>
#include <string>
#include <tuple>

#include "api/api_error.h"
#include "api/json_values.h"
#include "api/pass_encoder.h"
#include "api/vertex_fields.h"
#include "core/camera.h"

namespace lightcast::api {

namespace {

// camera.fit: the view's direction and margin; the rest is fitted once the geometry is known
// (api/requests.cpp, core/camera_fit.h).
CameraFit read_camera_fit(const JsonValue& value, const CameraFit& base = {}) {
  JsonObject o = value.object({"azimuth", "elevation", "margin"});
  CameraFit fit = base;
  if (auto v = o.take("azimuth")) fit.azimuth = v->to_float();
  if (auto v = o.take("elevation")) fit.elevation = v->float_in(-90.0, 90.0);
  if (auto v = o.take("margin")) {
    fit.margin = v->float_in(0.0, 1.0);
    if (!(fit.margin < 1.0f))
      v->fail("margin must be >= 0 and < 1, got " + format_number(v->number()));
  }
  o.finish();
  return fit;
}

}  // namespace

Camera read_camera(const JsonValue& value, const Camera& base) {
  JsonObject o = value.object({"position", "target", "up", "view_matrix", "projection", "fov_y",
                               "near", "far", "height", "projection_matrix", "fit"});
  Camera c = base;
  // A view's camera over the scene's (read_views): what places the camera replaces the other way
  // of placing it; a fit inherited is refused with what it would overwrite, as one given is.
  if (o.has("fit")) c.view_matrix.reset();
  if (o.has("position") || o.has("view_matrix")) c.fit.reset();
  if (o.has("position") || o.has("target") || o.has("up")) c.view_matrix.reset();
  if (o.has("projection") && c.projection == ProjectionKind::matrix) c.projection_matrix = {};
  if (c.fit && !o.has("fit")) {
    for (std::string_view key : {"projection_matrix", "height", "near", "far"}) {
      if (o.has(key)) {
        o.fail(std::string(key) +
                   " cannot be given over the scene camera's fit (fit sets it); "
                   "give position to place this view's camera instead",
               key);
      }
    }
  }
  if (auto v = o.take("fit")) {
    // Fit computes these; a value given too would be silently replaced, so it is refused.
    for (std::string_view key :
         {"position", "view_matrix", "projection_matrix", "height", "near", "far"}) {
      if (o.has(key)) {
        o.fail(std::string(key) + " cannot be given with fit (fit places the camera and sets " +
                   "position, near, far and an orthographic height; target and up define its "
                   "orbit)",
               key);
      }
    }
    const bool target_given = o.has("target") || (base.fit && base.fit->target_given);
    c.fit = read_camera_fit(*v, base.fit.value_or(CameraFit{}));
    c.fit->target_given = target_given;
  }
  if (auto v = o.take("view_matrix")) {
    for (std::string_view key : {"position", "target", "up"}) {
      if (o.has(key)) {
        v->fail("give either view_matrix or position/target/up, not both (" + std::string(key) +
                " is given too)");
      }
    }
    c.view_matrix = read_mat4(*v);
  }
  if (auto v = o.take("position")) c.position = read_vec3(*v);
  if (auto v = o.take("target")) {
    c.target = read_vec3(*v);
    if (c.fit) c.fit->target_given = true;
  }
  if (auto v = o.take("up")) c.up = read_vec3(*v);

  if (auto v = o.take("projection_matrix")) {
    if (o.has("projection")) v->fail("give either projection or projection_matrix, not both");
    for (std::string_view key : {"fov_y", "height", "near", "far"}) {
      if (o.has(key)) {
        o.fail(std::string(key) + " does not apply with a projection_matrix (the matrix holds it)",
               key);
      }
    }
    c.projection = ProjectionKind::matrix;
    c.projection_matrix = read_mat4(*v);
  }
  if (auto v = o.take("projection")) {
    c.projection = v->enumeration<ProjectionKind>({{"perspective", ProjectionKind::perspective},
                                                   {"orthographic", ProjectionKind::orthographic}});
  }
  if (c.projection == ProjectionKind::orthographic && o.has("fov_y")) {
    o.fail("fov_y applies only to a perspective projection (orthographic uses height)", "fov_y");
  }
  if (c.projection == ProjectionKind::perspective && o.has("height")) {
    o.fail("height applies only to an orthographic projection (perspective uses fov_y)", "height");
  }
  if (c.projection == ProjectionKind::matrix && !o.has("projection_matrix")) {
    for (std::string_view key : {"fov_y", "height", "near", "far"}) {
      if (o.has(key)) {
        o.fail(std::string(key) +
                   " does not apply over the scene camera's projection_matrix (give projection)",
               key);
      }
    }
  }
  if (auto v = o.take("fov_y")) c.fov_y = v->to_float();
  if (auto v = o.take("height")) c.height = v->to_float();
  if (auto v = o.take("near")) c.near = v->to_float();
  if (auto v = o.take("far")) c.far = v->to_float();
  o.finish();

  if (c.fit) {
    // The position is fitted later: only up must give the orbit a frame (any nonzero vector).
    if (!(glm::length(c.up) > 0.0f)) o.fail("camera up vector is zero", "up");
    Camera projection_only = c;
    projection_only.view_matrix = glm::mat4(1.0f);
    if (auto problem = check_camera(projection_only)) {
      throw ApiException(invalid_scene(o.child_path(problem->field), problem->message));
    }
    return c;
  }
  if (auto problem = check_camera(c)) {
    throw ApiException(invalid_scene(o.child_path(problem->field), problem->message));
  }
  return c;
}

void check_image_size(const ImageSettings& im, const Limits& limits, const std::string& path) {
  // A width or height given was held to its limit as it was read; the default's (640x480) is
  // held to it here (a server may set the limits below it).
  for (const auto& [name, size, limit] : {std::tuple{"width", im.width, limits.max_width},
                                          std::tuple{"height", im.height, limits.max_height}}) {
    if (size > limit) {
      throw ApiException(too_large(path, std::string("the default image ") + name + " " +
                                             std::to_string(size) + " is over the limit of " +
                                             std::to_string(limit) + " (give image." + name + ")"));
    }
  }
  const size_t pixels = size_t(im.width) * size_t(im.height);
  if (pixels > limits.max_pixels) {
    throw ApiException(
        too_large(path, "image of " + std::to_string(im.width) + "x" + std::to_string(im.height) +
                            " = " + std::to_string(pixels) + " pixels is over the limit of " +
                            std::to_string(limits.max_pixels)));
  }
}

ImageSettings read_image(const JsonValue& value, const Limits& limits, const ImageSettings& base) {
  JsonObject o = value.object({"width", "height", "background", "samples", "region"});
  ImageSettings im = base;
  // A view that resizes its image does not inherit the scene's region (it may not fit).
  if (o.has("width") || o.has("height")) im.region.reset();
  if (auto v = o.take("width")) im.width = int(v->integer_up_to_limit(1, limits.max_width));
  if (auto v = o.take("height")) im.height = int(v->integer_up_to_limit(1, limits.max_height));
  check_image_size(im, limits, value.path());
  if (auto v = o.take("background")) im.background = read_color(*v);
  if (auto v = o.take("samples")) {
    im.samples = int(v->integer_up_to_limit(1, limits.max_samples));
  }
  if (auto v = o.take_non_null("region")) {
    const auto a = v->array_of_size({4}, "[x0, y0, x1, y1] (4 integers) or null");
    int64_t r[4];
    size_t i = 0;
    for (simdjson::dom::element e : a) {
      r[i] = v->element_at(e, i).integer(0, int64_t{1} << 53);
      ++i;
    }
    if (!(r[0] < r[2] && r[2] <= im.width && r[1] < r[3] && r[3] <= im.height)) {
      v->fail("region [" + std::to_string(r[0]) + ", " + std::to_string(r[1]) + ", " +
              std::to_string(r[2]) + ", " + std::to_string(r[3]) +
              "] must satisfy 0 <= x0 < x1 <= width (" + std::to_string(im.width) +
              ") and 0 <= y0 < y1 <= height (" + std::to_string(im.height) + ")");
    }
    im.region = Region{int(r[0]), int(r[1]), int(r[2]), int(r[3])};
  }
  o.finish();
  return im;
}

namespace {

// output.passes: a list of pass names, none twice (a name given twice most likely stands where
// another was meant).
std::vector<Pass> read_passes(const JsonValue& value) {
  if (!value.is_array()) value.expected("an array of pass names");
  std::vector<Pass> passes;
  size_t i = 0;
  for (simdjson::dom::element e : value.array()) {
    const JsonValue item = value.element_at(e, i++);
    const Pass p = item.enumeration<Pass>({{"color", Pass::color},
                                           {"depth", Pass::depth},
                                           {"distance", Pass::distance},
                                           {"normal", Pass::normal},
                                           {"object_id", Pass::object_id}});
    if (std::find(passes.begin(), passes.end(), p) != passes.end())
      item.fail(std::string(pass_name(p)) + " is listed twice");
    passes.push_back(p);
  }
  if (passes.empty()) value.fail("passes must list at least one pass");
  return passes;
}

ColorSpace read_color_space(const JsonValue& value) {
  return value.enumeration<ColorSpace>(
      {{"linear", ColorSpace::linear}, {"srgb", ColorSpace::srgb}});
}

}  // namespace

OutputSettings read_output(const JsonValue& value) {
  JsonObject o = value.object({"format", "bit_depth", "color_space", "quality", "passes",
                               "animated", "frame_delay_ms", "loops"});
  OutputSettings out;
  if (auto v = o.take("format")) {
    out.format = v->enumeration<ImageFormat>({{"png", ImageFormat::png},
                                              {"jpeg", ImageFormat::jpeg},
                                              {"tiff", ImageFormat::tiff},
                                              {"exr", ImageFormat::exr},
                                              {"webp", ImageFormat::webp}});
    out.format_given = true;
  }
  // exr is float: 16 = half, 32 = float (the default); the others are 8 or 16 bits an integer.
  out.bit_depth = out.format == ImageFormat::exr ? 32 : 8;
  if (auto v = o.take("bit_depth")) {
    const int64_t bits = v->integer(0, 1024);
    switch (out.format) {
      case ImageFormat::png:
      case ImageFormat::tiff:
        if (bits != 8 && bits != 16) {
          v->fail("bit_depth must be 8 or 16 for " +
                  std::string(out.format == ImageFormat::png ? "png" : "tiff") + ", got " +
                  std::to_string(bits));
        }
        break;
      case ImageFormat::jpeg:
      case ImageFormat::webp:
        if (bits != 8) {
          v->fail(std::string("bit_depth must be 8 for ") +
                  (out.format == ImageFormat::jpeg ? "jpeg" : "webp") + ", got " +
                  std::to_string(bits));
        }
        break;
      case ImageFormat::exr:
        if (bits != 16 && bits != 32) {
          v->fail("bit_depth must be 16 (half) or 32 (float) for exr, got " + std::to_string(bits));
        }
        break;
    }
    out.bit_depth = static_cast<int>(bits);
    out.bit_depth_given = true;
  }
  if (auto v = o.take("color_space")) {
    out.color_space = read_color_space(*v);
    // EXR holds linear values by convention (its readers and compositors take them so).
    if (out.format_given && out.format == ImageFormat::exr && out.color_space == ColorSpace::srgb)
      v->fail(
          "color_space srgb is not available for exr, which holds linear values; use png, "
          "webp, jpeg or tiff, or color_space linear");
  }
  // null is the default, as the canonical scene writes it (jpeg's 95, webp lossless).
  if (auto v = o.take("quality"); v && !v->is_null()) {
    // Only jpeg and webp have one; the lossless formats do without (no 422: the canonical
    // scene of a request without format says png, and must be accepted back with its quality).
    out.quality = static_cast<int>(v->integer(1, 100));
  }
  if (auto v = o.take("passes")) {
    out.passes = read_passes(*v);
    // The format known here; one taken from the CLI's file name is checked at render time.
    if (out.format_given) {
      if (auto problem = check_passes(out))
        throw ApiException(invalid_scene(problem->pointer, problem->message));
    }
  }
  // Several views as one animated PNG (api/apng_writer.h): fcTL holds the delay in 16 bits of
  // milliseconds, acTL the plays in 31.
  if (auto v = o.take("animated")) out.animated = v->boolean();
  if (auto v = o.take("frame_delay_ms")) out.frame_delay_ms = int(v->integer(0, 65535));
  if (auto v = o.take("loops")) out.loops = int(v->integer(0, (int64_t{1} << 31) - 1));
  o.finish();
  return out;
}

LightModel read_lighting(const JsonValue& value) {
  JsonObject o =
      value.object({"model", "ambient", "local_viewer", "two_side", "separate_specular"});
  LightModel m;
  if (auto v = o.take("model")) {
    m.model = v->enumeration<LightingModel>(
        {{"opengl", LightingModel::opengl}, {"lecture", LightingModel::lecture}});
  }
  if (auto v = o.take("ambient")) m.ambient = read_color(*v);
  if (auto v = o.take("local_viewer")) m.local_viewer = v->boolean();
  if (auto v = o.take("two_side")) m.two_side = v->boolean();
  if (auto v = o.take("separate_specular")) m.separate_specular = v->boolean();
  o.finish();
  return m;
}

namespace {

VertexField read_vertex_field(const JsonValue& value) {
  const std::string_view s = value.string();
  for (unsigned f = 0; f < kVertexFieldCount; ++f) {
    if (s == kVertexFieldNames[f]) return VertexField(f);
  }
  std::string list;
  for (std::string_view name : kVertexFieldNames)
    list += (list.empty() ? "" : ", ") + std::string(name);
  value.fail(value.label() + " must be one of " + list + ", got " + JsonValue::quote(s));
}

// A set, but written as a list: a name given twice is refused rather than ignored, since it
// most likely stands where another name was meant.
VertexFields read_vertex_fields(const JsonValue& value) {
  if (!value.is_array()) value.expected("an array of the answer's array names");
  VertexFields fields;
  size_t i = 0;
  for (simdjson::dom::element e : value.array()) {
    const JsonValue item = value.element_at(e, i++);
    const VertexField f = read_vertex_field(item);
    if (fields.has(f)) item.fail(std::string(vertex_field_name(f)) + " is listed twice");
    fields.add(f);
  }
  return fields;
}

}  // namespace

VertexOutput read_vertex_output(const JsonValue& value) {
  JsonObject o = value.object({"encoding", "fields", "color_space", "format"});
  VertexOutput out;
  if (auto v = o.take("format")) {
    out.format =
        v->enumeration<VertexFormat>({{"json", VertexFormat::json}, {"glb", VertexFormat::glb}});
  }
  if (auto v = o.take("encoding")) {
    out.encoding =
        v->enumeration<VertexEncoding>({{"json", VertexEncoding::json},
                                        {"base64-f32", VertexEncoding::base64_f32},
                                        {"base64-unorm8", VertexEncoding::base64_unorm8}});
  }
  if (auto v = o.take("fields")) out.fields = read_vertex_fields(*v);
  if (auto v = o.take("color_space")) out.color_space = read_color_space(*v);
  o.finish();
  return out;
}

Shading read_shading(const JsonValue& value) {
  return value.enumeration<Shading>(
      {{"flat", Shading::flat}, {"gouraud", Shading::gouraud}, {"phong", Shading::phong}});
}

Interpolation read_interpolation(const JsonValue& value) {
  return value.enumeration<Interpolation>(
      {{"perspective", Interpolation::perspective}, {"screen", Interpolation::screen}});
}

namespace {

enum class LightType { gl, directional, point, spot };

Attenuation read_attenuation(const JsonValue& value) {
  JsonObject o = value.object({"constant", "linear", "quadratic"});
  Attenuation a;
  if (auto v = o.take("constant")) a.constant = v->float_non_negative();
  if (auto v = o.take("linear")) a.linear = v->float_non_negative();
  if (auto v = o.take("quadratic")) a.quadratic = v->float_non_negative();
  o.finish();
  if (a.constant == 0.0f && a.linear == 0.0f && a.quadratic == 0.0f) {
    value.fail(
        "attenuation constant, linear and quadratic are all 0: the attenuation factor "
        "1 / (constant + linear*d + quadratic*d^2) would be infinite");
  }
  return a;
}

// A light's position: 4 numbers (x, y, z, w), or 3 meaning w = 1.
glm::vec4 read_position(const JsonValue& value) {
  const auto a = value.array_of_size({3, 4}, "[x, y, z] or [x, y, z, w]");
  glm::vec4 p{0.0f, 0.0f, 0.0f, 1.0f};
  size_t i = 0;
  for (simdjson::dom::element e : a) {
    p[int(i)] = value.element_at(e, i).to_float();
    ++i;
  }
  return p;
}

Light read_light(const JsonValue& value) {
  JsonObject o =
      value.object({"type", "position", "direction", "ambient", "diffuse", "specular",
                    "spot_direction", "spot_exponent", "spot_cutoff", "attenuation", "space"});
  Light l;
  LightType type = LightType::gl;
  if (auto v = o.take("type")) {
    type = v->enumeration<LightType>({{"directional", LightType::directional},
                                      {"point", LightType::point},
                                      {"spot", LightType::spot}});
  }
  const char* type_name = type == LightType::directional ? "directional"
                          : type == LightType::point     ? "point"
                                                         : "spot";

  if (type != LightType::directional && o.has("direction")) {
    o.fail("direction is only for \"type\": \"directional\" (or give position with w = 0)",
           "direction");
  }
  if (type == LightType::directional || type == LightType::point) {
    for (std::string_view key : {"spot_direction", "spot_exponent", "spot_cutoff"}) {
      if (o.has(key)) {
        o.fail(std::string(key) + " does not apply to a " + type_name +
                   " light (use \"type\": \"spot\")",
               key);
      }
    }
  }

  if (type == LightType::directional) {
    if (o.has("position")) {
      o.fail("position does not apply to a directional light (give direction, the way it travels)",
             "position");
    }
    glm::vec3 d{0.0f, 0.0f, -1.0f};  // GL_LIGHT0's default position (0, 0, 1, 0) as a direction
    if (auto v = o.take("direction")) {
      d = read_vec3(*v);
      if (d == glm::vec3(0.0f)) v->fail("direction must not be the zero vector");
    }
    l.position = glm::vec4(-d, 0.0f);
  } else if (auto v = o.take("position")) {
    l.position = read_position(*v);
    if (type != LightType::gl && l.position.w == 0.0f) {
      v->fail(std::string("a ") + type_name +
              " light's position needs w != 0 (w = 0 is a directional light)");
    }
  } else if (type != LightType::gl) {
    l.position.w = 1.0f;  // GL_LIGHT0's (0, 0, 1), made a point
  }

  if (auto v = o.take("ambient")) l.ambient = read_color(*v);
  if (auto v = o.take("diffuse")) l.diffuse = read_color(*v);
  if (auto v = o.take("specular")) l.specular = read_color(*v);
  std::optional<JsonValue> spot_direction = o.take("spot_direction");
  if (spot_direction) l.spot_direction = read_vec3(*spot_direction);
  if (auto v = o.take("spot_exponent")) l.spot_exponent = v->float_in(0, 128);
  if (type == LightType::spot) {
    // GL's default 180 means "not a spot": a spot light must say its cone.
    l.spot_cutoff = o.require("spot_cutoff").float_in(0, 90);
  } else if (auto v = o.take("spot_cutoff")) {
    const double c = v->number();
    if (!((c >= 0.0 && c <= 90.0) || c == 180.0)) {
      v->fail("spot_cutoff must be in 0..90 or exactly 180, got " + format_number(c));
    }
    l.spot_cutoff = static_cast<float>(c);
  }
  if (l.spot_cutoff != 180.0f && l.spot_direction == glm::vec3(0.0f)) {
    const std::string message = "spot_direction must not be the zero vector for a spot light";
    if (spot_direction) spot_direction->fail(message);
    o.fail(message, "spot_direction");
  }
  if (auto v = o.take("attenuation")) l.attenuation = read_attenuation(*v);
  if (auto v = o.take("space")) {
    l.space = v->enumeration<LightSpace>({{"world", LightSpace::world}, {"eye", LightSpace::eye}});
  }
  o.finish();
  return l;
}

}  // namespace

std::vector<Light> read_lights(const JsonValue& value, const Limits& limits) {
  const auto a = value.array();
  const size_t count = element_count(a);
  if (count > limits.max_lights) {
    value.fail_too_large(std::to_string(count) + " lights is over the limit of " +
                         std::to_string(limits.max_lights));
  }
  std::vector<Light> lights;
  lights.reserve(count);
  size_t i = 0;
  for (simdjson::dom::element e : a) lights.push_back(read_light(value.element_at(e, i++)));
  return lights;
}

std::map<std::string, Material> read_materials(const JsonValue& value) {
  simdjson::dom::object o;
  if (value.element().get_object().get(o) != simdjson::SUCCESS) value.expected("an object");
  std::map<std::string, Material> materials;
  for (const auto [key, element] : o) {
    JsonValue m(element, value.path() + "/" + pointer_escape(key), std::string(key));
    if (!materials.emplace(std::string(key), read_material(m)).second) {
      m.fail("material " + JsonValue::quote(key) + " is defined twice");
    }
  }
  return materials;
}

}  // namespace lightcast::api
