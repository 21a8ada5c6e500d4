#include "api/json_objects.h"

#include <glm/gtc/matrix_transform.hpp>

#include "api/geometry_store.h"
#include "api/json_geometry.h"
#include "api/json_settings.h"
#include "api/json_values.h"
#include "core/primitives.h"

namespace lightcast::api {

glm::mat4 read_transform(const JsonValue& value) {
  if (value.is_array()) return read_mat4(value);
  if (!value.is_object()) value.expected("16 numbers or {translate, rotate, scale}");
  JsonObject o = value.object({"translate", "rotate", "scale"});
  glm::mat4 t{1.0f}, r{1.0f}, s{1.0f};
  if (auto v = o.take("translate")) t = glm::translate(glm::mat4(1.0f), read_vec3(*v));
  if (auto v = o.take("rotate")) {
    const auto a = v->array_of_size({4}, "[angle, x, y, z] (angle in degrees, as glRotate)");
    float q[4];
    size_t i = 0;
    for (simdjson::dom::element e : a) {
      q[i] = v->element_at(e, i).to_float();
      ++i;
    }
    const glm::vec3 axis{q[1], q[2], q[3]};
    if (axis == glm::vec3(0.0f)) v->fail("rotate axis must not be the zero vector");
    // glm::rotate normalizes the axis, as glRotate does.
    r = glm::rotate(glm::mat4(1.0f), glm::radians(q[0]), axis);
  }
  // A zero scale is allowed: GL accepts a singular ModelView (the object collapses).
  if (auto v = o.take("scale")) s = glm::scale(glm::mat4(1.0f), read_vec3(*v));
  o.finish();
  return t * r * s;
}

namespace {

Material read_material_ref(const JsonValue& value,
                           const std::map<std::string, Material>& materials) {
  if (value.is_string()) {
    const auto it = materials.find(std::string(value.string()));
    if (it == materials.end()) {
      value.fail("unknown material " + JsonValue::quote(value.string()) +
                 (materials.empty() ? " (the scene defines no materials)"
                                    : " (not a key of the scene's materials)"));
    }
    return it->second;
  }
  if (!value.is_object()) value.expected("a material name or a material object");
  return read_material(value);
}

enum class GeometryKind { mesh, file, primitive, ref };

NormalsOptions read_normals(const JsonValue& value, GeometryKind kind, bool mesh_has_normals,
                            std::optional<size_t> triangles) {
  JsonObject o = value.object({"mode", "weighting", "crease_angle", "smoothing_groups"});
  NormalsOptions n;
  if (auto v = o.take("mode")) {
    n.mode = v->enumeration<NormalsMode>({{"auto", NormalsMode::automatic},
                                          {"given", NormalsMode::given},
                                          {"smooth", NormalsMode::smooth},
                                          {"faceted", NormalsMode::faceted},
                                          {"analytic", NormalsMode::analytic}});
    if (n.mode == NormalsMode::given && kind == GeometryKind::mesh && !mesh_has_normals) {
      v->fail("mode 'given' needs the mesh's normals (normals or normals_b64), and it has none");
    }
    // For a primitive, 'given' is its own (analytic) normals, as core/shade_geometry.h has it;
    // for a file, the loader knows whether the file has normals.
    if (n.mode == NormalsMode::analytic && kind != GeometryKind::primitive) {
      v->fail("mode 'analytic' is only for primitives (it needs a generating function)");
    }
  }
  if (auto v = o.take("weighting")) {
    n.weighting = v->enumeration<NormalWeighting>({{"uniform", NormalWeighting::uniform},
                                                   {"area", NormalWeighting::area},
                                                   {"angle", NormalWeighting::angle}});
  }
  if (auto v = o.take_non_null("crease_angle")) n.crease_angle = v->float_in(0, 180);
  if (auto v = o.take_non_null("smoothing_groups")) {
    const auto a = v->array();
    const size_t count = element_count(a);
    // For files the triangle count is known only once the file is loaded; its loader checks
    // (for stored geometry: resolve_refs, api/stored_refs.h).
    if (triangles && count != *triangles) {
      v->fail("smoothing_groups has " + std::to_string(count) +
              " entries; it needs one per triangle, " + std::to_string(*triangles));
    }
    n.smoothing_groups.emplace();
    read_uint32_array(*v, a, *n.smoothing_groups);
  }
  o.finish();
  return n;
}

Object read_object(const JsonValue& value, size_t index,
                   const std::map<std::string, Material>& materials, GeometryBudget& budget) {
  JsonObject o = value.object({"name", "mesh", "file", "primitive", "ref", "transform", "material",
                               "back_material", "normals", "color_material", "shading",
                               "interpolation", "flat_color", "front_face", "cull"});
  Object obj;
  obj.name = "object" + std::to_string(index);
  if (auto v = o.take("name")) obj.name = std::string(v->string());

  const int given =
      int(o.has("mesh")) + int(o.has("file")) + int(o.has("primitive")) + int(o.has("ref"));
  if (given != 1) {
    o.fail("object " + JsonValue::quote(obj.name) +
           (given == 0 ? " has no geometry: give one of mesh, file, primitive or ref"
                       : " has more than one of mesh, file, primitive and ref: give exactly one"));
  }
  GeometryKind kind;
  std::optional<size_t> triangles;
  bool mesh_has_normals = false;
  if (auto v = o.take("mesh")) {
    kind = GeometryKind::mesh;
    Mesh mesh = read_mesh(*v, budget);
    triangles = mesh.triangle_count();
    mesh_has_normals = !mesh.normals.empty() || mesh.positions.empty();  // empty: all it needs
    obj.geometry = std::move(mesh);
  } else if (auto v = o.take("file")) {
    kind = GeometryKind::file;
    obj.geometry = read_file_geometry(*v);
  } else if (auto v = o.take("ref")) {
    // Stored geometry (POST /v1/meshes), looked up once the scene is read (resolve_refs).
    kind = GeometryKind::ref;
    const std::string_view id = v->string();
    if (!is_geometry_id(id))
      v->fail("ref must be a geometry id (64 hex digits, as POST /v1/meshes answers), got " +
              JsonValue::quote(id));
    obj.geometry_key = std::string(id);
  } else {
    kind = GeometryKind::primitive;
    Primitive p = read_primitive(*o.take("primitive"), budget);
    triangles = primitive_triangle_count(p);
    obj.geometry = std::move(p);
  }

  if (auto v = o.take("transform")) obj.model = read_transform(*v);
  if (auto v = o.take("material")) obj.material = read_material_ref(*v, materials);
  obj.back_material = obj.material;
  if (auto v = o.take("back_material")) obj.back_material = read_material_ref(*v, materials);
  if (auto v = o.take("normals")) {
    obj.normals = read_normals(*v, kind, mesh_has_normals, triangles);
  }
  if (auto v = o.take("color_material")) {
    obj.color_material =
        v->enumeration<ColorMaterial>({{"none", ColorMaterial::none},
                                       {"ambient", ColorMaterial::ambient},
                                       {"diffuse", ColorMaterial::diffuse},
                                       {"ambient_and_diffuse", ColorMaterial::ambient_and_diffuse},
                                       {"specular", ColorMaterial::specular},
                                       {"emission", ColorMaterial::emission}});
  }
  if (auto v = o.take_non_null("shading")) obj.shading = read_shading(*v);
  if (auto v = o.take_non_null("interpolation")) obj.interpolation = read_interpolation(*v);
  if (auto v = o.take("flat_color")) {
    obj.flat_color = v->enumeration<FlatColor>(
        {{"average", FlatColor::average}, {"provoking", FlatColor::provoking}});
  }
  if (auto v = o.take("front_face")) {
    obj.front_face = v->enumeration<FrontFace>({{"ccw", FrontFace::ccw}, {"cw", FrontFace::cw}});
  }
  if (auto v = o.take("cull")) {
    obj.cull =
        v->enumeration<Cull>({{"none", Cull::none}, {"back", Cull::back}, {"front", Cull::front}});
  }
  o.finish();
  return obj;
}

}  // namespace

std::vector<Object> read_objects(const JsonValue& value,
                                 const std::map<std::string, Material>& materials,
                                 const Limits& limits) {
  const auto a = value.array();
  const size_t count = element_count(a);
  if (count > limits.max_objects) {
    value.fail_too_large(std::to_string(count) + " objects is over the limit of " +
                         std::to_string(limits.max_objects));
  }
  GeometryBudget budget{limits};
  std::vector<Object> objects;
  objects.reserve(count);
  size_t i = 0;
  for (simdjson::dom::element e : a) {
    objects.push_back(read_object(value.element_at(e, i), i, materials, budget));
    ++i;
  }
  return objects;
}

}  // namespace lightcast::api
