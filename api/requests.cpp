#include "api/requests.h"

#include <exception>
#include <new>
#include <variant>

#include "api/image_encoder.h"
#include "api/scene_dump.h"
#include "api/scene_parser.h"
#include "api/vertex_colors_answer.h"
#include "core/cancellation.h"
#include "core/error.h"
#include "core/render.h"
#include "core/vertex_colors.h"

namespace lightcast::api {
namespace {

// The same mapping for every request: what core and the encoders throw, as an answer.
template <class F>
Answer guarded(F&& f) {
  try {
    return f();
  } catch (const Cancelled& e) {
    return error_answer({504, "deadline_exceeded", e.what(), ""});
  } catch (const SceneError& e) {
    return error_answer({422, "invalid_scene", e.what(), e.field()});
  } catch (const std::bad_alloc&) {
    return error_answer({413, "too_large", "the scene needs more memory than this server has", ""});
  } catch (const std::exception& e) {
    return error_answer({500, "internal_error", e.what(), ""});
  }
}

size_t input_triangles(const Scene& scene) {
  size_t n = 0;
  for (const auto& object : scene.objects)
    if (const auto* mesh = std::get_if<Mesh>(&object.geometry)) n += mesh->triangle_count();
  return n;
}

}  // namespace

Answer error_answer(ApiError error) {
  Answer a;
  a.status = error.status;
  a.body = error_json(error);
  a.error = std::move(error);
  return a;
}

std::variant<Scene, ApiError> parse_request(RequestBody body, const Limits& limits) {
  return parse_scene(body.bytes, limits, body.padded);
}

Answer render_scene(Scene& scene, std::optional<ImageFormat> default_format, RenderStats* stats) {
  return guarded([&] {
    if (!scene.output.format_given && default_format) {
      scene.output.format = *default_format;
      if (scene.output.format == ImageFormat::exr && scene.output.bit_depth == 8)
        scene.output.bit_depth = 32;  // the parser's 8 is png's default, not an EXR depth
    }
    if (auto problem = check_output(scene.output))
      return error_answer({422, "invalid_scene", *problem, "/output/bit_depth"});
    RenderStats local;
    if (!stats) stats = &local;
    const Image image = render(scene, stats);
    Answer a;
    a.content_type = content_type(scene.output.format);
    a.body = encode_image(image, scene.output);
    a.pixels = size_t(image.width) * size_t(image.height);
    a.samples = stats->rays;
    a.triangles = input_triangles(scene);
    return a;
  });
}

Answer vertex_colors_scene(const Scene& scene) {
  return guarded([&] {
    const auto shaded = shade_vertices(scene);
    Answer a;
    a.body = vertex_colors_json(shaded, scene.vertex_encoding, scene.lighting.two_side);
    for (const auto& object : shaded) {
      a.vertices += object.mesh.vertex_count();
      a.triangles += object.mesh.indices.size() / 3;
    }
    return a;
  });
}

Answer render_request(RequestBody body, const Limits& limits,
                      std::optional<ImageFormat> default_format, RenderStats* stats) {
  return guarded([&] {
    auto parsed = parse_request(body, limits);
    if (auto* error = std::get_if<ApiError>(&parsed)) return error_answer(std::move(*error));
    return render_scene(std::get<Scene>(parsed), default_format, stats);
  });
}

Answer vertex_colors_request(RequestBody body, const Limits& limits) {
  return guarded([&] {
    auto parsed = parse_request(body, limits);
    if (auto* error = std::get_if<ApiError>(&parsed)) return error_answer(std::move(*error));
    return vertex_colors_scene(std::get<Scene>(parsed));
  });
}

Answer validate_scene(const Scene& scene) {
  return guarded([&] {
    Answer a;
    a.body = validate_answer_json(scene);
    return a;
  });
}

Answer validate_request(RequestBody body, const Limits& limits) {
  return guarded([&] {
    auto parsed = parse_request(body, limits);
    if (auto* error = std::get_if<ApiError>(&parsed)) return error_answer(std::move(*error));
    return validate_scene(std::get<Scene>(parsed));
  });
}

}  // namespace lightcast::api
