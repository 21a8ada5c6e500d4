#include "api/requests.h"

#include <exception>
#include <new>
#include <variant>

#include "api/scene_parser.h"
#include "api/vertex_colors_answer.h"
#include "core/error.h"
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

}  // namespace

Answer vertex_colors_request(std::string_view body, const Limits& limits) {
  try {
    auto parsed = parse_scene(body, limits);
    if (auto* error = std::get_if<ApiError>(&parsed)) return error_answer(std::move(*error));
    const Scene& scene = std::get<Scene>(parsed);
    const auto shaded = shade_vertices(scene);
    Answer a;
    a.body = vertex_colors_json(shaded, scene.vertex_encoding, scene.lighting.two_side);
    return a;
  } catch (const SceneError& e) {
    return error_answer({422, "invalid_scene", e.what(), e.field()});
  } catch (const std::bad_alloc&) {
    return error_answer({413, "too_large", "the scene needs more memory than this server has", ""});
  } catch (const std::exception& e) {
    return error_answer({500, "internal", e.what(), ""});
  }
}

}  // namespace lightcast::api
