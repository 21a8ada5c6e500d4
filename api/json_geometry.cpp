#include "api/json_geometry.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <string>

#include "api/base64.h"
#include "api/json_values.h"
#include "core/primitives.h"

namespace lightcast::api {
namespace {

// One array of a mesh as it arrived: a JSON array of numbers, or (name_b64) the base64 of
// little-endian 4-byte values. Its length is known before anything is decoded.
struct MeshField {
  std::optional<JsonValue> value;
  bool base64 = false;
  size_t count = 0;  // numbers it holds
  simdjson::dom::array array;
  std::string_view text;

  explicit operator bool() const { return value.has_value(); }
  const std::string& path() const { return value->path(); }
  const std::string& label() const { return value->label(); }
};

MeshField take_field(JsonObject& o, const std::string& name) {
  MeshField f;
  auto json = o.take(name);
  auto b64 = o.take(name + "_b64");
  if (json && b64) b64->fail("give " + name + " or " + name + "_b64, not both");
  if (json) {
    f.value = json;
    f.array = json->array();
    f.count = element_count(f.array);
  } else if (b64) {
    f.value = b64;
    f.base64 = true;
    f.text = b64->string();
    const auto bytes = base64_decoded_size(f.text);
    if (!bytes) {
      b64->fail(b64->label() + ": base64 length " + std::to_string(f.text.size()) +
                " is not a multiple of 4 (standard base64 with '=' padding is expected)");
    }
    if (*bytes % 4 != 0) {
      b64->fail(b64->label() + " decodes to " + std::to_string(*bytes) +
                " bytes, not a whole number of 4-byte values");
    }
    f.count = *bytes / 4;
  }
  return f;
}

// Decodes a base64 field straight into the vector's storage (the wire and the host are both
// little-endian, checked in base64.cpp).
template <class T>
void decode_field(const MeshField& f, std::vector<T>& out) {
  static_assert(sizeof(T) == 4);
  out.resize(f.count);
  if (auto error = base64_decode(f.text, reinterpret_cast<uint8_t*>(out.data()))) {
    f.value->fail(f.label() + ": " + error->message);
  }
}

void read_floats(const MeshField& f, std::vector<float>& out) {
  if (!f.base64) {
    read_float_array(*f.value, f.array, out);  // simdjson saw to it that they are finite
    return;
  }
  decode_field(f, out);
  // An all-ones exponent is NaN or infinity. One branch-free pass the compiler vectorizes; the
  // position is only looked for when there is one.
  uint32_t non_finite = 0;
  for (float x : out) {
    uint32_t bits;
    std::memcpy(&bits, &x, 4);
    non_finite |= uint32_t((bits & 0x7F800000u) == 0x7F800000u);
  }
  if (!non_finite) return;
  for (size_t i = 0; i < out.size(); ++i) {
    if (!std::isfinite(out[i])) {
      f.value->fail(f.label() + " holds a non-finite float (NaN or infinity) at element " +
                    std::to_string(i));
    }
  }
}

void check_indices(const MeshField& f, const std::vector<uint32_t>& indices, size_t vertices) {
  uint32_t largest = 0;  // a vectorized pass; the first bad index is only looked for if needed
  for (uint32_t index : indices) largest = std::max(largest, index);
  if (indices.empty() || largest < vertices) return;
  for (size_t i = 0; i < indices.size(); ++i) {
    if (indices[i] >= vertices) {
      const std::string message = "index " + std::to_string(indices[i]) +
                                  " is out of range: the mesh has " + std::to_string(vertices) +
                                  " vertices";
      if (f.base64) f.value->fail(f.label() + "[" + std::to_string(i) + "]: " + message);
      throw ApiException(invalid_scene(f.value->element_path(i), message));
    }
  }
}

void check_triangle_budget(const JsonValue& where, GeometryBudget& budget, size_t triangles) {
  if (triangles > budget.limits.max_triangles - budget.triangles) {
    where.fail_too_large(std::to_string(triangles) + " triangles bring the request to " +
                         std::to_string(budget.triangles + triangles) + ", over the limit of " +
                         std::to_string(budget.limits.max_triangles));
  }
  budget.triangles += triangles;
}

}  // namespace

Mesh read_mesh(const JsonValue& value, GeometryBudget& budget) {
  JsonObject o = value.object({"positions", "positions_b64", "indices", "indices_b64", "normals",
                               "normals_b64", "colors", "colors_b64"});
  const MeshField positions = take_field(o, "positions");
  const MeshField indices = take_field(o, "indices");
  const MeshField normals = take_field(o, "normals");
  const MeshField colors = take_field(o, "colors");
  o.finish();
  if (!positions) o.fail("a mesh needs positions (or positions_b64)");

  // Every length is checked, against the others and against the limits, before any allocation.
  if (positions.count % 3 != 0) {
    positions.value->fail(positions.label() + " holds " + std::to_string(positions.count) +
                          " numbers, not a multiple of 3 (x, y, z per vertex)");
  }
  const size_t vertices = positions.count / 3;
  if (vertices > budget.limits.max_vertices - budget.vertices) {
    positions.value->fail_too_large(std::to_string(vertices) + " vertices bring the request to " +
                                    std::to_string(budget.vertices + vertices) +
                                    ", over the limit of " +
                                    std::to_string(budget.limits.max_vertices));
  }
  budget.vertices += vertices;
  size_t triangles;
  if (indices) {
    if (indices.count % 3 != 0) {
      indices.value->fail(indices.label() + " holds " + std::to_string(indices.count) +
                          " indices, not a multiple of 3 (3 per triangle)");
    }
    triangles = indices.count / 3;
    check_triangle_budget(*indices.value, budget, triangles);
  } else {
    if (vertices % 3 != 0) {
      positions.value->fail(
          "without indices, the vertices are taken three by three as "
          "triangles, but there are " +
          std::to_string(vertices) + ", not a multiple of 3");
    }
    triangles = vertices / 3;
    check_triangle_budget(*positions.value, budget, triangles);
  }
  if (normals && normals.count != positions.count) {
    normals.value->fail(normals.label() + " holds " + std::to_string(normals.count) +
                        " numbers; one normal per vertex needs " + std::to_string(positions.count));
  }
  if (colors && colors.count != 3 * vertices && colors.count != 4 * vertices) {
    colors.value->fail(colors.label() + " holds " + std::to_string(colors.count) +
                       " numbers; one RGB or RGBA colour per vertex needs " +
                       std::to_string(3 * vertices) + " or " + std::to_string(4 * vertices));
  }

  Mesh mesh;
  read_floats(positions, mesh.positions);
  if (indices) {
    if (indices.base64) {
      decode_field(indices, mesh.indices);
    } else {
      read_uint32_array(*indices.value, indices.array, mesh.indices);
    }
    check_indices(indices, mesh.indices, vertices);
  }
  if (normals) read_floats(normals, mesh.normals);
  if (colors) {
    read_floats(colors, mesh.colors);
    if (colors.count == 3 * vertices && vertices > 0) {
      // RGB -> RGBA with alpha 1, in place from the back so nothing is overwritten before read.
      mesh.colors.resize(4 * vertices);
      for (size_t v = vertices; v-- > 0;) {
        const float r = mesh.colors[3 * v], g = mesh.colors[3 * v + 1], b = mesh.colors[3 * v + 2];
        mesh.colors[4 * v] = r;
        mesh.colors[4 * v + 1] = g;
        mesh.colors[4 * v + 2] = b;
        mesh.colors[4 * v + 3] = 1.0f;
      }
    }
  }
  return mesh;
}

FileGeometry read_file_geometry(const JsonValue& value) {
  JsonObject o = value.object({"format", "data", "part", "mtl", "mtl_part"});
  FileGeometry file;
  const JsonValue format = o.require("format");
  file.format = format.enumeration<FileFormat>({{"obj", FileFormat::obj},
                                                {"ply", FileFormat::ply},
                                                {"stl", FileFormat::stl},
                                                {"gltf", FileFormat::gltf},
                                                {"glb", FileFormat::glb}});
  auto data = o.take("data");
  auto part = o.take("part");
  if (data && part) part->fail("give data or part, not both");
  if (!data && !part)
    o.fail("a file needs data (the file's text or base64) or part (a multipart part name)");
  // Stored as given: decoding (base64 for the binary formats) belongs to the file loader.
  if (data) file.data = std::string(data->string());
  if (part) {
    file.part = std::string(part->string());
    if (file.part.empty()) part->fail("part must name a multipart part, got an empty string");
  }
  // OBJ's material library: inline text, or another part.
  auto mtl = o.take("mtl");
  auto mtl_part = o.take("mtl_part");
  for (const auto* v : {&mtl, &mtl_part}) {
    if (*v && file.format != FileFormat::obj) {
      (*v)->fail((*v)->label() + " is only for OBJ files (the MTL of their mtllib), not " +
                 JsonValue::quote(format.string()));
    }
  }
  if (mtl && mtl_part) mtl_part->fail("give mtl or mtl_part, not both");
  if (mtl) file.mtl = std::string(mtl->string());
  if (mtl_part) {
    file.mtl_part = std::string(mtl_part->string());
    if (file.mtl_part.empty())
      mtl_part->fail("mtl_part must name a multipart part, got an empty string");
  }
  file.mtl_given = mtl || mtl_part;
  o.finish();
  return file;
}

namespace {

int read_count(JsonObject& o, std::string_view key, int minimum, int fallback) {
  auto v = o.take(key);
  // Past INT_MAX the count is far past any triangle limit: a 413 like the triangle count's.
  return v ? static_cast<int>(v->integer_up_to_limit(minimum, INT_MAX)) : fallback;
}

float read_positive(JsonObject& o, std::string_view key, float fallback) {
  auto v = o.take(key);
  return v ? v->float_positive() : fallback;
}

// [nx, ny], each >= 1.
glm::ivec2 read_resolution(JsonObject& o, glm::ivec2 fallback) {
  auto v = o.take("resolution");
  if (!v) return fallback;
  const auto a = v->array_of_size({2}, "[nx, ny] (2 integers)");
  glm::ivec2 r;
  int i = 0;
  for (simdjson::dom::element e : a) {
    r[i] = static_cast<int>(v->element_at(e, i).integer_up_to_limit(1, INT_MAX));
    ++i;
  }
  return r;
}

// A size whose every component must be > 0.
template <int N>
glm::vec<N, float> read_size(JsonObject& o, glm::vec<N, float> fallback) {
  auto v = o.take("size");
  if (!v) return fallback;
  const auto a = v->array_of_size({N}, N == 2 ? "[w, h] (2 numbers)" : "[x, y, z] (3 numbers)");
  glm::vec<N, float> s;
  int i = 0;
  for (simdjson::dom::element e : a) {
    s[i] = v->element_at(e, i).float_positive();
    ++i;
  }
  return s;
}

// [min, max] with min < max.
glm::vec2 read_range(JsonObject& o, std::string_view key, glm::vec2 fallback) {
  auto v = o.take(key);
  if (!v) return fallback;
  const glm::vec2 r = read_vec2(*v);
  if (!(r[0] < r[1])) {
    v->fail(std::string(key) + " must be [min, max] with min < max, got [" + format_number(r[0]) +
            ", " + format_number(r[1]) + "]");
  }
  return r;
}

// A lower bound of the triangles a primitive makes, computed in size_t: enough to refuse a huge
// request before primitive_triangle_count multiplies int fields.
size_t triangle_lower_bound(const Primitive& p) {
  struct Bound {
    size_t operator()(const Sphere& s) const { return size_t(s.segments) * size_t(s.rings); }
    size_t operator()(const Torus& t) const { return size_t(t.segments) * size_t(t.rings); }
    size_t operator()(const Cylinder& c) const { return size_t(c.segments); }
    size_t operator()(const Cone& c) const { return size_t(c.segments); }
    size_t operator()(const Plane& p) const {
      return size_t(p.resolution.x) * size_t(p.resolution.y);
    }
    size_t operator()(const Box&) const { return 12; }
    size_t operator()(const FunctionSurface& f) const {
      return size_t(f.resolution.x) * size_t(f.resolution.y);
    }
  };
  return std::visit(Bound{}, p);
}

}  // namespace

Primitive read_primitive(const JsonValue& value, GeometryBudget& budget) {
  JsonObject o =
      value.object({"type", "radius", "segments", "rings", "major_radius", "minor_radius", "height",
                    "caps", "size", "resolution", "z", "x", "y"});
  enum class Type { sphere, torus, cylinder, cone, plane, box, function };
  const JsonValue type_value = o.require("type");
  const Type type = type_value.enumeration<Type>({{"sphere", Type::sphere},
                                                  {"torus", Type::torus},
                                                  {"cylinder", Type::cylinder},
                                                  {"cone", Type::cone},
                                                  {"plane", Type::plane},
                                                  {"box", Type::box},
                                                  {"function", Type::function}});
  Primitive p;
  switch (type) {
    case Type::sphere: {
      Sphere s;
      s.radius = read_positive(o, "radius", s.radius);
      s.segments = read_count(o, "segments", 3, s.segments);
      s.rings = read_count(o, "rings", 2, s.rings);
      p = s;
      break;
    }
    case Type::torus: {
      Torus t;  // minor_radius >= major_radius is allowed: a self-intersecting (spindle) torus
      t.major_radius = read_positive(o, "major_radius", t.major_radius);
      t.minor_radius = read_positive(o, "minor_radius", t.minor_radius);
      t.segments = read_count(o, "segments", 3, t.segments);
      t.rings = read_count(o, "rings", 2, t.rings);
      p = t;
      break;
    }
    case Type::cylinder:
    case Type::cone: {
      // Same fields, same defaults.
      Cylinder c;
      c.radius = read_positive(o, "radius", c.radius);
      c.height = read_positive(o, "height", c.height);
      c.segments = read_count(o, "segments", 3, c.segments);
      if (auto v = o.take("caps")) c.caps = v->boolean();
      if (type == Type::cylinder) {
        p = c;
      } else {
        p = Cone{c.radius, c.height, c.segments, c.caps};
      }
      break;
    }
    case Type::plane: {
      Plane pl;
      pl.size = read_size<2>(o, pl.size);
      pl.resolution = read_resolution(o, pl.resolution);
      p = pl;
      break;
    }
    case Type::box: {
      Box b;
      b.size = read_size<3>(o, b.size);
      p = b;
      break;
    }
    case Type::function: {
      FunctionSurface f;
      if (auto v = o.take("z")) {
        f.z = std::string(v->string());
        if (auto error = function_expression_error(f.z)) v->fail("z: " + *error);
      }
      f.x_range = read_range(o, "x", f.x_range);
      f.y_range = read_range(o, "y", f.y_range);
      f.resolution = read_resolution(o, f.resolution);
      p = f;
      break;
    }
  }
  o.finish(" for a primitive of type " + JsonValue::quote(type_value.string()));

  if (triangle_lower_bound(p) > budget.limits.max_triangles - budget.triangles) {
    value.fail_too_large("this primitive makes at least " +
                         std::to_string(triangle_lower_bound(p)) +
                         " triangles, over what is left of the limit of " +
                         std::to_string(budget.limits.max_triangles));
  }
  check_triangle_budget(value, budget, primitive_triangle_count(p));
  return p;
}

}  // namespace lightcast::api
