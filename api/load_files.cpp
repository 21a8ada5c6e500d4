#include "api/load_files.h"

#include <algorithm>
#include <bit>
#include <new>
#include <string>
#include <variant>

#include "api/base64.h"
#include "api/stored_refs.h"
#include "core/cancellation.h"
#include "core/primitives.h"
#include "io/model.h"

namespace lightcast::api {
namespace {

static_assert(std::endian::native == std::endian::little,
              "binary STL and GLB are read as little-endian in place");

// What a loaded model holds, for the cache's budget.
size_t model_bytes(const io::Model& m) {
  size_t b = sizeof(io::Model);
  for (const io::ModelPiece& p : m.pieces) {
    const Mesh& mesh = p.mesh.mesh;
    b += sizeof(p) + p.label.size() +
         4 * (mesh.positions.size() + mesh.indices.size() + mesh.normals.size() +
              mesh.colors.size() + p.mesh.file_vertex.size() + p.mesh.smoothing_groups.size() +
              p.file_triangle.size());
  }
  return b;
}

std::string source_name(const FileGeometry& f) {
  return f.part.empty() ? std::string("inline data") : "part \"" + f.part + "\"";
}

io::Model load(const FileGeometry& f, std::string_view bytes, const io::LoadOptions& options) {
  switch (f.format) {
    case FileFormat::obj:
      return io::load_obj(bytes, options);
    case FileFormat::ply:
      return io::load_ply(bytes, options);
    case FileFormat::stl:
      return io::load_stl(bytes, options);
    case FileFormat::gltf:
      return io::load_gltf(bytes, false, options);
    case FileFormat::glb:
      return io::load_gltf(bytes, true, options);
  }
  return {};
}

// A light of the file, from the file's root space into world space by the object's transform,
// as glLight would carry it with the object's ModelView.
Light to_world(Light l, const glm::mat4& model) {
  l.position = model * l.position;
  const glm::vec3 d = glm::mat3(model) * l.spot_direction;
  const float length = glm::length(d);
  l.spot_direction = length > 0.0f ? d / length : l.spot_direction;
  return l;
}

struct Budget {
  size_t vertices = 0, triangles = 0;
  size_t bytes = 0;  // of memory_left, by the files loaded so far (at least)
};

// What the objects that are not files use of the limits (the parser counted them the same way).
Budget inline_budget(const Scene& scene) {
  Budget b;
  for (const Object& o : scene.objects) {
    if (const Mesh* m = mesh_of(o)) {
      b.vertices += m->vertex_count();
      b.triangles += m->triangle_count();
    } else if (const Primitive* p = std::get_if<Primitive>(&o.geometry)) {
      b.triangles += primitive_triangle_count(*p);
    } else if (const auto* f = std::get_if<FileGeometry>(&o.geometry); f && f->loaded) {
      b.vertices += f->loaded->mesh.vertex_count();
      b.triangles += f->loaded->mesh.triangle_count();
    }
  }
  return b;
}

size_t left(size_t limit, size_t used) {
  return used >= limit ? 0 : limit - used;
}

// The least a loaded vertex and a loaded triangle cost, loaded and then shaded: position and
// file vertex map (16 B), shaded position, normal, source and eye-space position and normal
// (52 B); indices loaded and shaded (24 B). Dividing what is left of the budget by these gives
// counts no request that fits could exceed.
constexpr size_t kLeastBytesPerVertex = 68;
constexpr size_t kLeastBytesPerTriangle = 24;

}  // namespace

std::optional<ApiError> load_files(Scene& scene, const Limits& limits, size_t memory_left,
                                   ByteBudgetCache* cache) {
  bool any = false;
  for (const Object& o : scene.objects) {
    const auto* f = std::get_if<FileGeometry>(&o.geometry);
    any = any || (f && !f->loaded);
  }
  if (!any) return std::nullopt;

  Budget used = inline_budget(scene);
  // A part named by several objects (with the same format, MTL and normals keying) is parsed
  // once: the later objects copy the first one's model, and are counted as loaded again, so
  // that thousands of them reach the limits at once instead of each re-parsing the part.
  struct Loaded {
    const FileGeometry* file;
    NormalsMode mode;
    bool object_smoothing_groups;
    io::Model model;
  };
  std::vector<Loaded> loaded_parts;
  auto same_load = [](const Loaded& l, const FileGeometry& f, const Object& o) {
    return !f.part.empty() && l.file->data.same_buffer(f.data) && l.file->format == f.format &&
           l.file->mtl.same_buffer(f.mtl) && l.file->mtl_given == f.mtl_given &&
           l.mode == o.normals.mode &&
           l.object_smoothing_groups == o.normals.smoothing_groups.has_value();
  };
  std::vector<Object> objects;
  objects.reserve(scene.objects.size());
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    Object& object = scene.objects[i];
    auto* file = std::get_if<FileGeometry>(&object.geometry);
    if (!file || file->loaded) {
      objects.push_back(std::move(object));
      continue;
    }
    const std::string at = "/objects/" + std::to_string(i);
    const std::string data_path = at + (file->part.empty() ? "/file/data" : "/file/part");
    const std::string source = source_name(*file);

    // Inline base64 is decoded here; a part's bytes are the file's bytes.
    std::vector<uint8_t> decoded;
    std::string_view bytes = file->data;
    if (file->part.empty() && !file->raw && looks_like_base64(bytes)) {
      if (auto error = base64_decode(bytes, decoded)) {
        return invalid_scene(data_path, "inline data: base64 at character " +
                                            std::to_string(error->offset) + ": " + error->message);
      }
      bytes = std::string_view(reinterpret_cast<const char*>(decoded.data()), decoded.size());
    }
    if (bytes.empty()) return invalid_scene(data_path, source + ": the file is empty");

    io::LoadOptions options;
    options.mode = object.normals.mode;
    options.object_smoothing_groups = object.normals.smoothing_groups.has_value();
    options.max_vertices = left(limits.max_vertices, used.vertices);
    options.max_triangles = left(limits.max_triangles, used.triangles);
    // What the memory budget leaves for this file's geometry: earlier files' counted, and the
    // decoded copy of inline base64, which lives while the file loads.
    const size_t memory = left(memory_left, used.bytes + decoded.size());
    const bool memory_bound = memory / kLeastBytesPerVertex < options.max_vertices ||
                              memory / kLeastBytesPerTriangle < options.max_triangles;
    options.max_vertices = std::min(options.max_vertices, memory / kLeastBytesPerVertex);
    options.max_triangles = std::min(options.max_triangles, memory / kLeastBytesPerTriangle);
    // The loader's own buffers, which it estimates from the counts before making them.
    options.max_memory = memory;
    // Objects this file may become: what the objects before and after it leave.
    options.max_pieces =
        std::min(options.max_pieces,
                 left(limits.max_objects, objects.size() + (scene.objects.size() - i - 1)));
    if (file->mtl_given) options.mtl = std::string_view(file->mtl);
    options.resources = &file->resources;

    io::Model model;
    const auto earlier = std::find_if(loaded_parts.begin(), loaded_parts.end(),
                                      [&](const Loaded& l) { return same_load(l, *file, object); });
    if (earlier != loaded_parts.end()) {
      if (earlier->model.vertices > options.max_vertices ||
          earlier->model.triangles > options.max_triangles) {
        return too_large(data_path,
                         source + ": named again, its " + std::to_string(earlier->model.vertices) +
                             " vertices and " + std::to_string(earlier->model.triangles) +
                             " triangles bring the scene over what the limits" +
                             (memory_bound ? " and the memory budget (max_request_memory)" : "") +
                             " leave");
      }
      model = earlier->model;
    } else
      try {
        if (cache && !object.geometry_key.empty()) {
          // Stored geometry: loaded once per load options, then copied from the cache, and
          // held to this request's limits as a fresh load is.
          const auto shared =
              cache->get_or_build<io::Model>(model_key(object.geometry_key, object.normals), [&] {
                auto m = std::make_shared<const io::Model>(load(*file, bytes, options));
                return std::pair{m, model_bytes(*m)};
              });
          if (shared->vertices > options.max_vertices ||
              shared->triangles > options.max_triangles) {
            return too_large(
                data_path,
                source + ": its " + std::to_string(shared->vertices) + " vertices and " +
                    std::to_string(shared->triangles) + " triangles are over what the limits" +
                    (memory_bound ? " and the memory budget (max_request_memory)" : "") + " leave");
          }
          model = *shared;
        } else {
          model = load(*file, bytes, options);
        }
        if (!file->part.empty()) {
          const bool named_again = std::any_of(scene.objects.begin() + std::ptrdiff_t(i) + 1,
                                               scene.objects.end(), [&](const Object& o) {
                                                 const auto* f =
                                                     std::get_if<FileGeometry>(&o.geometry);
                                                 return f && !f->loaded && f->part == file->part;
                                               });
          if (named_again) {
            loaded_parts.push_back(
                {file, object.normals.mode, object.normals.smoothing_groups.has_value(), model});
            // The kept copy is memory too.
            used.bytes +=
                model.vertices * kLeastBytesPerVertex + model.triangles * kLeastBytesPerTriangle;
          }
        }
      } catch (const io::FileError& e) {
        const std::string message = source + ": " + e.what() + e.where();
        if (e.too_large()) {
          return too_large(data_path, memory_bound
                                          ? message +
                                                " (the vertex and triangle limits here are "
                                                "what the request's memory budget, "
                                                "max_request_memory, leaves for this file)"
                                          : message);
        }
        return invalid_scene(data_path, message);
      } catch (const Cancelled&) {
        throw;  // not the file's fault: the request is being cancelled
      } catch (const std::bad_alloc&) {
        return too_large(data_path, source + ": the file needs more memory than this server has");
      } catch (const std::exception& e) {
        return invalid_scene(data_path, source + ": " + e.what());
      }
    // Loaders skip what they do not know (OBJ statements, glTF extensions), so garbage can load
    // as nothing; a file that gives no triangle and no light is refused rather than rendered
    // as an empty scene.
    if (model.triangles == 0 && model.lights.empty())
      return invalid_scene(data_path, source +
                                          ": no triangles found in it (is it a model file of "
                                          "the format it says?)");
    used.vertices += model.vertices;
    used.triangles += model.triangles;
    used.bytes += model.vertices * kLeastBytesPerVertex + model.triangles * kLeastBytesPerTriangle;

    if (object.normals.mode == NormalsMode::given) {
      for (const auto& piece : model.pieces) {
        if (piece.mesh.mesh.normals.empty() && piece.mesh.mesh.vertex_count() > 0) {
          return invalid_scene(at + "/normals/mode",
                               "mode 'given' needs the file's normals, and " + source +
                                   " has none" +
                                   (model.pieces.size() > 1 ? " in " + piece.label : ""));
        }
      }
    }
    if (object.normals.smoothing_groups &&
        object.normals.smoothing_groups->size() != model.triangles) {
      return invalid_scene(at + "/normals/smoothing_groups",
                           "smoothing_groups has " +
                               std::to_string(object.normals.smoothing_groups->size()) +
                               " entries; the file has " + std::to_string(model.triangles) +
                               " triangles (in file order) and needs one per triangle");
    }
    if (scene.lights.size() + model.lights.size() > limits.max_lights) {
      return too_large(data_path, source + ": its " + std::to_string(model.lights.size()) +
                                      " lights bring the scene over the limit of " +
                                      std::to_string(limits.max_lights) + " lights");
    }
    for (const Light& l : model.lights) scene.lights.push_back(to_world(l, object.model));

    // One object per piece, in the file object's place.
    const size_t pieces = model.pieces.size();
    if (objects.size() + pieces + (scene.objects.size() - i - 1) > limits.max_objects) {
      return too_large(data_path, source + ": its " + std::to_string(pieces) +
                                      " pieces bring the scene over the limit of " +
                                      std::to_string(limits.max_objects) + " objects");
    }
    for (size_t k = 0; k < pieces; ++k) {
      io::ModelPiece& piece = model.pieces[k];
      Object o;
      // A piece of stored geometry is named by the file's id and its place in the file.
      if (!object.geometry_key.empty())
        o.geometry_key = object.geometry_key + "#" + std::to_string(k);
      o.name = pieces == 1 ? object.name
                           : object.name + "/" + (piece.label.empty() ? "default" : piece.label);
      FileGeometry g;
      g.format = file->format;
      g.part = file->part;
      g.loaded = std::move(piece.mesh);
      o.model = object.model * piece.transform;
      o.material = piece.material.value_or(object.material);
      o.back_material = piece.material.value_or(object.back_material);
      o.normals = object.normals;
      if (object.normals.smoothing_groups) {
        // The object's masks are in the file's triangle order: each piece takes its own.
        const auto& all = *object.normals.smoothing_groups;
        const size_t n = g.loaded->mesh.triangle_count();
        std::vector<uint32_t> mine(n);
        for (size_t t = 0; t < n; ++t)
          mine[t] = all[piece.file_triangle.empty() ? t : piece.file_triangle[t]];
        o.normals.smoothing_groups = std::move(mine);
      }
      o.color_material = object.color_material;
      o.shading = object.shading;
      o.interpolation = object.interpolation;
      o.flat_color = object.flat_color;
      o.front_face = object.front_face;
      o.cull = object.cull;
      o.geometry = std::move(g);
      objects.push_back(std::move(o));
    }
  }
  scene.objects = std::move(objects);
  return std::nullopt;
}

}  // namespace lightcast::api
