#include "api/requests.h"

#include <exception>
#include <new>
#include <variant>

#include "api/image_encoder.h"
#include "api/load_files.h"
#include "api/scene_parser.h"
#include "api/vertex_colors_answer.h"
#include "core/error.h"
#include "core/render.h"
#include "core/vertex_colors.h"

namespace lightcast::api {
namespace {

Answer error_answer(ApiError error) {
  Answer a;
  a.status = error.status;
  a.body = error_json(error);
  a.error = std::move(error);
  return a;
}

// The same mapping for every request: what core and the encoders throw, as an answer.
template <class F>
Answer guarded(F&& f) {
  try {
    return f();
  } catch (const SceneError& e) {
    return error_answer({422, "invalid_scene", e.what(), e.field()});
  } catch (const std::bad_alloc&) {
    return error_answer({413, "too_large", "the scene needs more memory than this server has", ""});
  } catch (const std::exception& e) {
    return error_answer({500, "internal_error", e.what(), ""});
  }
}

}  // namespace

std::variant<Scene, ApiError> prepare_scene(std::string_view body, const FileParts& parts,
                                            const Limits& limits) {
  auto parsed = parse_scene(body, limits);
  if (auto* scene = std::get_if<Scene>(&parsed)) {
    if (auto error = attach_parts(*scene, parts)) return std::move(*error);
    if (auto error = load_files(*scene, limits)) return std::move(*error);
  }
  return parsed;
}

Answer render_request(std::string_view body, const Limits& limits,
                      std::optional<ImageFormat> default_format, RenderStats* stats) {
  return render_request(body, FileParts{}, limits, default_format, stats);
}

Answer render_request(std::string_view body, const FileParts& parts, const Limits& limits,
                      std::optional<ImageFormat> default_format, RenderStats* stats) {
  return guarded([&] {
    auto parsed = prepare_scene(body, parts, limits);
    if (auto* error = std::get_if<ApiError>(&parsed)) return error_answer(std::move(*error));
    Scene& scene = std::get<Scene>(parsed);
    if (!scene.output.format_given && default_format) {
      scene.output.format = *default_format;
      if (scene.output.format == ImageFormat::exr && scene.output.bit_depth == 8)
        scene.output.bit_depth = 32;  // the parser's 8 is png's default, not an EXR depth
    }
    if (auto problem = check_output(scene.output))
      return error_answer({422, "invalid_scene", *problem, "/output/bit_depth"});
    const Image image = render(scene, stats);
    Answer a;
    a.content_type = content_type(scene.output.format);
    a.body = encode_image(image, scene.output);
    return a;
  });
}

Answer vertex_colors_request(std::string_view body, const Limits& limits) {
  return vertex_colors_request(body, FileParts{}, limits);
}

Answer vertex_colors_request(std::string_view body, const FileParts& parts, const Limits& limits) {
  return guarded([&] {
    auto parsed = prepare_scene(body, parts, limits);
    if (auto* error = std::get_if<ApiError>(&parsed)) return error_answer(std::move(*error));
    const Scene& scene = std::get<Scene>(parsed);
    const auto shaded = shade_vertices(scene);
    Answer a;
    a.body = vertex_colors_json(shaded, scene.vertex_encoding, scene.lighting.two_side);
    return a;
  });
}

}  // namespace lightcast::api
