#include "api/geometry_store.h"

#include <cstdint>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "api/base64.h"
#include "api/load_files.h"
#include "api/scene_parser.h"
#include "api/sha256.h"

namespace lightcast::api {
namespace {

static_assert(std::endian::native == std::endian::little, "ids hash arrays as they lie in memory");

// Errors of the one-object scene an upload is checked as, at the body's paths.
ApiError from_object(ApiError e) {
  const std::string prefix = "/objects/0";
  if (e.path.rfind(prefix, 0) == 0) e.path = e.path.substr(prefix.size());
  return e;
}

size_t mesh_bytes(const Mesh& m) {
  return 4 * (m.positions.size() + m.indices.size() + m.normals.size() + m.colors.size());
}

}  // namespace

std::string geometry_id(const Geometry& geometry) {
  Sha256 h;
  if (const auto* m = std::get_if<Mesh>(&geometry)) {
    h.item("lightcast mesh 1");
    h.array(m->positions), h.array(m->indices), h.array(m->normals), h.array(m->colors);
  } else if (const auto* f = std::get_if<FileGeometry>(&geometry)) {
    h.item("lightcast file 1");
    h.u64(uint64_t(f->format));
    h.item(f->data.view());
    h.u64(f->mtl_given ? 1 : 0);
    h.item(f->mtl.view());
    // glTF buffers from parts: by name (the URI that names them) and content. None: the id of
    // such a file is what it was before there were any.
    for (const auto& [name, bytes] : f->resources) h.item(name), h.item(bytes.view());
  } else {
    throw std::logic_error("primitives are not stored");
  }
  return h.hex();
}

bool is_geometry_id(std::string_view s) {
  if (s.size() != 64) return false;
  for (char c : s)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

bool GeometryStore::put(std::shared_ptr<const StoredGeometry> g) {
  const size_t bytes = g->bytes;
  const std::string k = key(g->id);  // before g is moved from (argument order is unspecified)
  return cache_.put(k, std::move(g), bytes);
}

std::variant<Upload, ApiError> upload_geometry(std::string_view body, bool padded,
                                               const FileParts& parts, const Limits& limits,
                                               GeometryStore& store) {
  auto parsed = parse_geometry_upload(body, limits, padded);
  if (auto* e = std::get_if<ApiError>(&parsed)) return std::move(*e);
  auto stored = std::make_shared<StoredGeometry>();
  if (auto* mesh = std::get_if<Mesh>(&std::get<Geometry>(parsed))) {
    stored->vertices = mesh->vertex_count();
    stored->triangles = mesh->triangle_count();
    stored->bytes = sizeof(StoredGeometry) + mesh_bytes(*mesh);
    stored->geometry = std::move(*mesh);
  } else {
    // As an object's file: its part attached, then loaded once with the default normals mode,
    // which checks it (the same errors as in a scene) and counts what it holds.
    Scene scene;
    scene.objects.emplace_back();
    scene.objects[0].geometry = std::move(std::get<FileGeometry>(std::get<Geometry>(parsed)));
    if (auto e = attach_parts(scene, parts)) return from_object(std::move(*e));
    FileGeometry file = std::get<FileGeometry>(scene.objects[0].geometry);
    if (auto e = load_files(scene, limits)) return from_object(std::move(*e));
    for (const Object& o : scene.objects) {
      const auto& loaded = std::get<FileGeometry>(o.geometry).loaded;
      if (!loaded) continue;
      stored->vertices += loaded->mesh.vertex_count();
      stored->triangles += loaded->mesh.triangle_count();
    }
    // What is kept: the file's own bytes, decoded once, whichever way they came, and copied
    // out of the request's body (which a part's bytes point into).
    if (file.part.empty() && looks_like_base64(file.data)) {
      std::vector<uint8_t> decoded;
      if (base64_decode(file.data, decoded))  // load_files decoded it above: cannot fail
        throw std::logic_error("base64 that loaded does not decode");
      file.data = SharedBytes(std::string(decoded.begin(), decoded.end()));
    } else {
      file.data = SharedBytes(std::string(file.data.view()));
    }
    file.mtl = SharedBytes(std::string(file.mtl.view()));
    size_t resource_bytes = 0;
    for (auto& [name, bytes] : file.resources) {
      bytes = SharedBytes(std::string(bytes.view()));
      resource_bytes += name.size() + bytes.size();
    }
    file.part.clear();
    file.mtl_part.clear();
    file.raw = true;
    stored->bytes = sizeof(StoredGeometry) + file.data.size() + file.mtl.size() + resource_bytes;
    stored->geometry = std::move(file);
  }
  stored->id = geometry_id(stored->geometry);
  if (auto existing = store.find(stored->id)) return Upload{std::move(existing), false};
  if (!store.put(stored)) {
    return too_large("", "the geometry (" + std::to_string(stored->bytes) +
                             " bytes) is larger than the whole geometry store (--store-bytes " +
                             std::to_string(store.cache().budget()) + ")");
  }
  return Upload{std::move(stored), true};
}

std::string stored_geometry_json(const StoredGeometry& g) {
  return nlohmann::json{
      {"id", g.id}, {"vertices", g.vertices}, {"triangles", g.triangles}, {"bytes", g.bytes}}
      .dump();
}

}  // namespace lightcast::api
