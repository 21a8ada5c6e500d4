#include "api/requests.h"

#include <exception>
#include <new>
#include <stdexcept>
#include <variant>
#include <vector>

#include "api/apng_writer.h"
#include "api/glb_answer.h"
#include "api/image_encoder.h"
#include "api/load_files.h"
#include "api/multipart_mixed.h"
#include "api/pass_encoder.h"
#include "api/request_cost.h"
#include "api/scene_dump.h"
#include "api/scene_parser.h"
#include "api/stored_refs.h"
#include "api/vertex_colors_answer.h"
#include "core/camera_fit.h"
#include "core/cancellation.h"
#include "core/error.h"
#include "core/render.h"
#include "core/shared_geometry.h"
#include "core/turntable.h"
#include "core/vertex_colors.h"

namespace lightcast::api {
namespace {

// The same mapping for every request: what core and the encoders throw, as an answer. Nothing
// internal reaches the client: a 500 says only that it is internal (the text is kept for the
// log in internal_detail).
template <class F>
Answer guarded(F&& f) {
  try {
    return f();
  } catch (const Cancelled& e) {
    return error_answer({504, "deadline_exceeded", e.what(), ""});
  } catch (const SceneError& e) {
    return error_answer({422, "invalid_scene", e.what(), e.field()});
  } catch (const ApiException& e) {
    return error_answer(e.error());
  } catch (const std::bad_alloc&) {
    // Admission (request_cost.h) refuses what would not fit the per-request budget, so this is
    // a request the process could not find the memory for after all.
    return error_answer(
        {413, "too_large", "the request needs more memory than the server could allocate", ""});
  } catch (const std::length_error&) {
    return error_answer({413, "too_large", "the request makes a buffer larger than can exist", ""});
  } catch (const std::exception& e) {
    Answer a =
        error_answer({500, "internal_error", "internal error while computing the answer", ""});
    a.internal_detail = e.what();
    return a;
  } catch (...) {
    Answer a =
        error_answer({500, "internal_error", "internal error while computing the answer", ""});
    a.internal_detail = "an exception that is not a std::exception";
    return a;
  }
}

// The output an image is encoded to: the scene's, or `default_format` when it gives none.
OutputSettings effective_output(OutputSettings output, std::optional<ImageFormat> default_format) {
  return default_format ? with_default_format(std::move(output), *default_format) : output;
}

bool has_unloaded_files(const Scene& scene) {
  for (const Object& o : scene.objects) {
    const auto* f = std::get_if<FileGeometry>(&o.geometry);
    if (f && !f->loaded) return true;
  }
  return false;
}

// camera.fit, once every object's geometry is there (files loaded, refs resolved): the scene
// then holds the fitted camera, which is what is rendered, hashed (ETag, visibility key) and
// written by /v1/validate.
std::optional<ApiError> apply_camera_fit(Scene& scene) {
  bool views_fit = false;
  for (const View& v : scene.views) views_fit = views_fit || v.camera.fit;
  if (!scene.camera.fit && !views_fit && !scene.turntable) return std::nullopt;
  try {
    std::optional<BoundingSphere> sphere;
    if (scene.camera.fit || views_fit) sphere = scene_bounds(scene);
    if (scene.turntable && scene.views.empty()) {
      // Each frame fitted (or orbiting) as the scene camera is, before it is fitted itself.
      const float aspect = float(scene.image.width) / float(scene.image.height);
      for (Camera& c : turntable_cameras(scene.camera, *scene.turntable, sphere, aspect))
        scene.views.push_back(View{std::move(c), scene.image});
    }
    for (size_t i = 0; i < scene.views.size(); ++i) {
      View& v = scene.views[i];
      if (!v.camera.fit) continue;
      const std::string at = "/views/" + std::to_string(i);
      if (!sphere) {
        return invalid_scene(at + "/camera/fit",
                             "camera.fit needs geometry to frame, and the scene's objects have "
                             "no vertices");
      }
      try {
        v.camera = fitted_camera(v.camera, *sphere, float(v.image.width) / float(v.image.height));
      } catch (const SceneError& e) {
        return invalid_scene(at + e.field(), e.what());  // e.field() is /camera/...
      }
    }
    if (!scene.camera.fit) return std::nullopt;
    if (!sphere) {
      return invalid_scene("/camera/fit",
                           "camera.fit needs geometry to frame, and the scene's objects have no "
                           "vertices (give objects, or a camera position instead of fit)");
    }
    const float aspect = float(scene.image.width) / float(scene.image.height);
    scene.camera = fitted_camera(scene.camera, *sphere, aspect);
  } catch (const SceneError& e) {
    return invalid_scene(e.field(), e.what());
  }
  return std::nullopt;
}

size_t input_triangles(const Scene& scene) {
  size_t n = 0;
  for (const auto& object : scene.objects)
    if (const Mesh* mesh = mesh_of(object)) n += mesh->triangle_count();
  return n;
}

}  // namespace

OutputSettings with_default_format(OutputSettings output, ImageFormat format) {
  if (!output.format_given) {
    output.format = format;
    // The parser's 8 is png's default, not an EXR depth.
    if (!output.bit_depth_given) output.bit_depth = format == ImageFormat::exr ? 32 : 8;
  }
  return output;
}

Answer error_answer(ApiError error) {
  Answer a;
  a.status = error.status;
  a.body = error_json(error);
  a.error = std::move(error);
  return a;
}

namespace {

const FileParts kNoParts;

// parse_request, with the output format render_request will default to (for the estimate).
std::variant<Scene, ApiError> parse_for(RequestBody body, const Limits& limits,
                                        std::optional<ImageFormat> default_format,
                                        StageTimes* times) {
  StageClock clock(times, Stage::parse);
  size_t parse_bytes = 0;
  auto parsed = parse_scene(body.bytes, limits, body.padded, &parse_bytes);
  Scene* scene = std::get_if<Scene>(&parsed);
  if (!scene) return parsed;
  if (!scene->vertex_format_given && body.vertex_format) scene->vertex_format = *body.vertex_format;
  if (auto error = attach_parts(*scene, body.parts ? *body.parts : kNoParts))
    return std::move(*error);
  if (auto error = resolve_refs(*scene, body.store)) return std::move(*error);
  CostInputs cost;
  cost.work = body.work;
  cost.parse_bytes = parse_bytes;
  cost.output = effective_output(scene->output, default_format);
  // Before the files are loaded: primitives, meshes, image and answer as parsed.
  if (auto error = check_request_cost(*scene, cost, limits)) return std::move(*error);
  if (has_unloaded_files(*scene)) {
    clock.next(Stage::load);
    // The loaders may use only what the rest of the request leaves of the budget.
    const size_t used = estimate_request(*scene, cost).bytes;
    const size_t left = used < limits.max_request_memory ? limits.max_request_memory - used : 0;
    if (auto error = load_files(*scene, limits, left, body.store ? &body.store->cache() : nullptr))
      return std::move(*error);
    // With what the files really hold.
    if (auto error = check_request_cost(*scene, cost, limits)) return std::move(*error);
  }
  if (auto error = apply_camera_fit(*scene)) return std::move(*error);
  return parsed;
}

}  // namespace

std::variant<Scene, ApiError> parse_request(RequestBody body, const Limits& limits,
                                            StageTimes* times) {
  try {
    return parse_for(body, limits, std::nullopt, times);
  } catch (const Cancelled& e) {
    // (The server answers its own 504 from the task group's status; this is for the others.)
    return ApiError{504, "deadline_exceeded", e.what(), ""};
  } catch (const std::bad_alloc&) {
    return too_large("", "the request needs more memory than the server could allocate");
  } catch (...) {
    return ApiError{500, "internal_error", "internal error while reading the request", ""};
  }
}

std::variant<Scene, ApiError> prepare_scene(std::string_view body, const FileParts& parts,
                                            const Limits& limits) {
  return parse_request(RequestBody{body, false, &parts}, limits);
}

namespace {

// render(), through the store's caches when there is one.
Image render_cached(Scene& scene, RenderStats* stats, GeometryStore* store, StageTimes* times,
                    PassImages* passes) {
  if (!store) return render(scene, stats, {}, nullptr, passes);
  attach_shaded_meshes(scene, store->cache(), times);
  attach_object_bvhs(scene, store->cache(), times);
  const std::string key = visibility_key(scene);
  if (key.empty()) return render(scene, stats, {}, nullptr, passes);
  // The first request for this frame traces and keeps its hits; one arriving meanwhile waits
  // for them rather than tracing too; later ones shade them.
  std::optional<Image> traced;
  const auto visibility = store->cache().get_or_build<Visibility>(key, [&] {
    VisibilityReuse reuse;
    reuse.keep = true;
    traced = render(scene, stats, {}, &reuse, passes);
    const size_t bytes = reuse.made->bytes();
    return std::pair{reuse.made, bytes};
  });
  if (traced) return std::move(*traced);
  VisibilityReuse reuse;
  reuse.cached = visibility;
  return render(scene, stats, {}, &reuse, passes);
}

// One frame's file: rendered (through the store's caches when there is one) with the passes
// the output asks for, its stages added to `times` (also when it fails: how far it got), then
// encoded.
struct Frame {
  std::string file;
  size_t pixels = 0;
};
Frame render_frame(Scene& scene, RenderStats& stats, GeometryStore* store, StageTimes* times) {
  PassImages passes;
  passes.wanted = pass_set(scene.output.passes);
  Image image;
  try {
    image = render_cached(scene, &stats, store, times, &passes);
  } catch (...) {
    if (times) times->add(stats.stages);
    throw;
  }
  if (times) times->add(stats.stages);
  const StageClock clock(times, Stage::encode);
  return {encode_passes(image, passes, scene.output), size_t(image.width) * size_t(image.height)};
}

// Every view of the scene, one after the other from the one prepared scene: the shaded meshes
// and object-space BVHs made once (core/shared_geometry.h), each view's render then lighting its
// vertices, building its top level, tracing and shading. The answer: multipart/mixed, one image
// per view, or one animated PNG.
Answer render_views(Scene& scene, RenderStats* stats, GeometryStore* store, StageTimes* times) {
  const Camera scene_camera = scene.camera;
  const ImageSettings scene_image = scene.image;
  if (store) attach_shaded_meshes(scene, store->cache(), times);
  share_shaded_meshes(scene, times);
  Answer a;
  std::vector<MixedPart> parts;
  parts.reserve(scene.views.size());
  const std::string type = content_type(scene.output.format);
  const std::string ext = type.substr(type.find('/') + 1);
  for (size_t i = 0; i < scene.views.size(); ++i) {
    throw_if_cancelled();
    scene.camera = scene.views[i].camera;
    scene.image = scene.views[i].image;
    if (store) attach_object_bvhs(scene, store->cache(), times);
    share_object_bvhs(scene, {}, times);
    Frame frame = render_frame(scene, *stats, store, times);
    parts.push_back({type, "view-" + std::to_string(i) + "." + ext, std::move(frame.file)});
    a.pixels += frame.pixels;
    a.samples += stats->rays;
  }
  scene.camera = scene_camera;
  scene.image = scene_image;
  a.triangles = input_triangles(scene);
  const StageClock clock(times, Stage::encode);
  if (scene.output.animated) {
    std::vector<std::string> frames;
    frames.reserve(parts.size());
    for (MixedPart& p : parts) frames.push_back(std::move(p.body));
    parts.clear();
    a.content_type = "image/apng";
    a.body = write_apng(frames, scene.output.frame_delay_ms, scene.output.loops);
    return a;
  }
  std::string boundary;
  a.body = multipart_mixed(parts, boundary);
  a.content_type = "multipart/mixed; boundary=" + boundary;
  return a;
}

}  // namespace

Answer render_scene(Scene& scene, std::optional<ImageFormat> default_format, RenderStats* stats,
                    GeometryStore* store, StageTimes* times) {
  return guarded([&] {
    scene.output = effective_output(scene.output, default_format);
    if (auto problem = output_problem(scene.output, scene.image))
      return error_answer({422, "invalid_scene", problem->message, problem->pointer});
    for (size_t i = 0; i < scene.views.size(); ++i) {
      if (auto problem = output_problem(scene.output, scene.views[i].image))
        return error_answer({422, "invalid_scene", problem->message,
                             "/views/" + std::to_string(i) + problem->pointer});
    }
    if (auto problem = check_passes(scene.output, scene.objects.size()))
      return error_answer({problem->status, "invalid_scene", problem->message, problem->pointer});
    if (scene.output.animated && scene.output.format != ImageFormat::png) {
      return error_answer({422, "invalid_scene",
                           "an animation is an animated PNG: the output format must be png",
                           "/output/format"});
    }
    if (scene.output.animated && !colour_only(scene.output)) {
      return error_answer({422, "invalid_scene",
                           "an animation carries the color pass only (give passes as separate "
                           "views, without animated, or one pass as png)",
                           "/output/passes"});
    }
    RenderStats local;
    if (!stats) stats = &local;
    if (!scene.views.empty()) return render_views(scene, stats, store, times);
    Frame frame = render_frame(scene, *stats, store, times);
    Answer a;
    a.content_type = content_type(scene.output.format);
    a.body = std::move(frame.file);
    a.pixels = frame.pixels;
    a.samples = stats->rays;
    a.triangles = input_triangles(scene);
    return a;
  });
}

Answer vertex_colors_scene(Scene& scene, GeometryStore* store, StageTimes* times) {
  return guarded([&] {
    if (!scene.views.empty() || scene.turntable) {
      return error_answer({422, "invalid_scene",
                           "views and turntable are for /v1/render (per-vertex colours depend on "
                           "one camera: send one request per camera)",
                           scene.turntable ? "/turntable" : "/views"});
    }
    if (store) attach_shaded_meshes(scene, store->cache(), times);
    // The answer's normals are the eye-space ones; its positions are the mesh's own. The GLB
    // has every colour and the object-space normals; encoding and fields shape JSON only.
    const bool glb = scene.vertex_format == VertexFormat::glb;
    VertexOutputs outputs;
    outputs.colors = glb || scene.vertex_fields.has(VertexField::colors) ||
                     scene.vertex_fields.has(VertexField::back_colors);
    outputs.eye_positions = false;
    outputs.eye_normals = !glb && scene.vertex_fields.has(VertexField::normals);
    const auto shaded =
        shade_vertices(scene, std::vector<VertexOutputs>(scene.objects.size(), outputs), times);
    Answer a;
    const StageClock clock(times, Stage::encode);
    if (glb) {
      // COLOR_0 is linear, as glTF requires: vertex_output.color_space shapes the JSON answer.
      a.content_type = kGlbContentType;
      a.body = vertex_colors_glb(scene, shaded);
    } else {
      a.body = vertex_colors_json(shaded, scene.vertex_encoding, scene.lighting.two_side,
                                  scene.vertex_fields, scene.vertex_color_space);
    }
    for (const auto& object : shaded) {
      a.vertices += object.mesh->vertex_count();
      a.triangles += object.mesh->indices.size() / 3;
    }
    return a;
  });
}

Answer render_request(RequestBody body, const Limits& limits,
                      std::optional<ImageFormat> default_format, RenderStats* stats,
                      StageTimes* times) {
  return guarded([&] {
    body.work = Work::render;
    auto parsed = parse_for(body, limits, default_format, times);
    if (auto* error = std::get_if<ApiError>(&parsed)) return error_answer(std::move(*error));
    return render_scene(std::get<Scene>(parsed), default_format, stats, body.store, times);
  });
}

Answer vertex_colors_request(RequestBody body, const Limits& limits, StageTimes* times) {
  return guarded([&] {
    body.work = Work::vertex_colors;
    auto parsed = parse_for(body, limits, std::nullopt, times);
    if (auto* error = std::get_if<ApiError>(&parsed)) return error_answer(std::move(*error));
    return vertex_colors_scene(std::get<Scene>(parsed), body.store, times);
  });
}

Answer validate_scene(const Scene& scene) {
  return guarded([&] {
    Answer a;
    a.body = validate_answer_json(scene);
    return a;
  });
}

Answer validate_request(RequestBody body, const Limits& limits, StageTimes* times) {
  return guarded([&] {
    // The scene document as the client wrote it, every default filled in. Model files are not
    // loaded (their contents are checked by render and vertex-colors) unless camera.fit needs
    // them; with a multipart body, every part a file names must be there.
    std::optional<StageClock> clock(std::in_place, times, Stage::parse);
    size_t parse_bytes = 0;
    auto parsed = parse_scene(body.bytes, limits, body.padded, &parse_bytes);
    if (auto* error = std::get_if<ApiError>(&parsed)) return error_answer(std::move(*error));
    Scene& scene = std::get<Scene>(parsed);
    if (body.parts)
      if (auto error = attach_parts(scene, *body.parts)) return error_answer(std::move(*error));
    // Refs are checked (a client learns of an unknown one here too), not expanded: the
    // canonical scene keeps them.
    if (auto error = resolve_refs(scene, body.store, false)) return error_answer(std::move(*error));
    // The canonical scene's answer (files' text escaped, meshes as base64) before it is written.
    CostInputs cost;
    cost.work = Work::validate;
    cost.parse_bytes = parse_bytes;
    if (auto error = check_request_cost(scene, cost, limits))
      return error_answer(std::move(*error));
    bool views_fit = false;
    for (const View& v : scene.views) views_fit = views_fit || v.camera.fit;
    if (scene.camera.fit || views_fit) {
      // The fit needs every object's geometry: the request is read once more as a render reads
      // it (refs expanded, files loaded, admitted as a render), and its fitted camera is the
      // one the canonical scene shows.
      clock.reset();  // parse_for times its own stages
      RequestBody render_body = body;
      render_body.work = Work::render;
      auto loaded = parse_for(render_body, limits, std::nullopt, times);
      if (auto* error = std::get_if<ApiError>(&loaded)) return error_answer(std::move(*error));
      scene.camera = std::get<Scene>(loaded).camera;
      scene.views = std::get<Scene>(loaded).views;
      clock.emplace(times, Stage::encode);
    } else {
      // A turntable without a fit needs no geometry: its frames are shown as they will render.
      if (auto error = apply_camera_fit(scene)) return error_answer(std::move(*error));
      clock->next(Stage::encode);
    }
    return validate_scene(scene);
  });
}

}  // namespace lightcast::api
