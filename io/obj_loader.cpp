// Wavefront OBJ (+ MTL) through tinyobjloader, which keeps each face's smoothing group id and
// material. Faces are read untriangulated (tinyobjloader's own triangulation skips faces with
// bad indices silently) and triangulated here after every index is checked.
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <unordered_map>

#include "core/shaded_mesh.h"
#include "io/fan.h"
#include "io/model.h"

namespace lightcast::io {
namespace {

// What tinyobjloader does not say about the text: where its statements are.
struct Statements {
  std::vector<std::pair<std::string, size_t>> mtllib;  // file name, line
  std::vector<std::pair<std::string, size_t>> usemtl;  // material name, line
  bool smoothing = false;                              // any `s` statement
};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

// Calls f(line_number, line) for every line (without its end).
template <class F>
void for_each_line(std::string_view text, F&& f) {
  size_t pos = 0, line = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    ++line;
    if (!f(line, trim(text.substr(pos, end - pos)))) return;
    pos = end + 1;
  }
}

bool starts_with_word(std::string_view line, std::string_view word) {
  return line.size() > word.size() && line.starts_with(word) &&
         (line[word.size()] == ' ' || line[word.size()] == '\t');
}

Statements scan(std::string_view text) {
  Statements s;
  for_each_line(text, [&](size_t line, std::string_view l) {
    if (l.empty()) return true;
    const char c = l[0];
    if (c == 'm' && starts_with_word(l, "mtllib")) {
      s.mtllib.emplace_back(std::string(trim(l.substr(6))), line);
    } else if (c == 'u' && starts_with_word(l, "usemtl")) {
      s.usemtl.emplace_back(std::string(trim(l.substr(6))), line);
    } else if (c == 's' && starts_with_word(l, "s")) {
      s.smoothing = true;
    }
    return true;
  });
  return s;
}

size_t word_count(std::string_view l) {
  size_t n = 0;
  for (size_t i = 0; i < l.size();) {
    while (i < l.size() && (l[i] == ' ' || l[i] == '\t')) ++i;
    if (i < l.size()) ++n;
    while (i < l.size() && l[i] != ' ' && l[i] != '\t') ++i;
  }
  return n;
}

// The line of the face-th `f` statement (0-based), or of the first `f` with a corner count that
// `bad` picks; only looked for when there is an error to report.
template <class Bad>
std::string face_line(std::string_view text, size_t face, Bad bad) {
  size_t seen = 0, found = 0;
  for_each_line(text, [&](size_t line, std::string_view l) {
    if (!starts_with_word(l, "f")) return true;
    if (seen++ == face || bad(word_count(l) - 1)) {
      found = line;
      return false;
    }
    return true;
  });
  return found ? at_line(found) : std::string();
}

// The given MTL, for whichever library the OBJ's mtllib names (loaded once).
class GivenMtl : public tinyobj::MaterialReader {
 public:
  explicit GivenMtl(const std::optional<std::string_view>& mtl) : mtl_(mtl) {}
  bool operator()(const std::string&, std::vector<tinyobj::material_t>* materials,
                  std::map<std::string, int>* map, std::string* warn, std::string* err) override {
    if (!mtl_) return false;
    if (loaded_) return true;
    loaded_ = true;
    std::istringstream in{std::string(*mtl_)};
    tinyobj::LoadMtl(map, materials, &in, warn, err);
    return true;
  }

 private:
  std::optional<std::string_view> mtl_;
  bool loaded_ = false;
};

Material to_material(const tinyobj::material_t& m) {
  Material out;
  out.ambient = Color(m.ambient[0], m.ambient[1], m.ambient[2], 1.0f);
  // d (dissolve) is the MTL's opacity: GL's alpha is the diffuse alpha.
  out.diffuse = Color(m.diffuse[0], m.diffuse[1], m.diffuse[2], m.dissolve);
  out.specular = Color(m.specular[0], m.specular[1], m.specular[2], 1.0f);
  out.emission = Color(m.emission[0], m.emission[1], m.emission[2], 1.0f);
  // Ns is the same Phong exponent as GL's shininess, whose range stops at 128.
  out.shininess = std::clamp(float(m.shininess), 0.0f, 128.0f);
  return out;
}

void check_finite(const std::vector<float>& values, const char* what) {
  for (size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw FileError(std::string(what) + " " + std::to_string(i / 3 + 1) +
                      " holds a non-finite number");
    }
  }
}

// Mesh vertices of one piece, keyed by (file vertex, second) where second is the normal index
// or the smoothing group (0 when neither splits vertices).
class VertexKeys {
 public:
  explicit VertexKeys(size_t file_vertices) : first_(file_vertices, kNoSourceVertex) {}
  uint32_t get(uint32_t v, uint32_t second, const float* positions, const float* normals,
               LoadedFileMesh& out) {
    for (uint32_t m = first_[v]; m != kNoSourceVertex; m = next_[m])
      if (second_[m] == second) return m;
    const uint32_t m = uint32_t(out.file_vertex.size());
    out.file_vertex.push_back(v);
    out.mesh.positions.insert(out.mesh.positions.end(), positions + 3 * size_t(v),
                              positions + 3 * size_t(v) + 3);
    if (normals) {
      out.mesh.normals.insert(out.mesh.normals.end(), normals + 3 * size_t(second),
                              normals + 3 * size_t(second) + 3);
    }
    second_.push_back(second);
    next_.push_back(first_[v]);
    first_[v] = m;
    return m;
  }

 private:
  std::vector<uint32_t> first_, next_, second_;
};

}  // namespace

Model load_obj(std::string_view text, const LoadOptions& options) {
  const Statements statements = scan(text);
  if (options.mtl && statements.mtllib.empty()) {
    throw FileError("an MTL was given, but the OBJ has no mtllib statement that uses it");
  }
  if (!options.mtl && !statements.mtllib.empty()) {
    throw FileError("the OBJ names the material library \"" + statements.mtllib[0].first +
                        "\", but no MTL was given (file.mtl or file.mtl_part), or remove the "
                        "mtllib line",
                    at_line(statements.mtllib[0].second));
  }
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn, err;
  GivenMtl reader(options.mtl);
  std::istringstream in{std::string(text)};
  if (!tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &in, &reader,
                        /*triangulate=*/false, /*default_vcols_fallback=*/false)) {
    throw FileError(err.empty() ? std::string("tinyobjloader could not read the OBJ")
                                : std::string(trim(err)));
  }
  if (!err.empty()) throw FileError(std::string(trim(err)));
  for (const auto& [name, line] : statements.usemtl) {
    bool known = false;
    for (const auto& m : materials) known = known || m.name == name;
    if (!known) {
      throw FileError("usemtl \"" + name + "\": the MTL defines no material of that name",
                      at_line(line));
    }
  }
  if (warn.find("Degenerated face") != std::string::npos) {
    throw FileError("a face has fewer than 3 vertices",
                    face_line(text, SIZE_MAX, [](size_t n) { return n < 3; }));
  }
  check_finite(attrib.vertices, "vertex");
  check_finite(attrib.normals, "normal");

  const size_t file_vertices = attrib.vertices.size() / 3;
  const size_t file_normals = attrib.normals.size() / 3;
  check_vertex_budget(file_vertices, options);

  // Check every face, count corners and triangles, and see whether all corners have normals.
  size_t faces = 0, triangles = 0;
  bool all_normals = true;
  for (const auto& shape : shapes) {
    const auto& m = shape.mesh;
    size_t corner = 0;
    for (size_t f = 0; f < m.num_face_vertices.size(); ++f, ++faces) {
      const size_t n = m.num_face_vertices[f];
      for (size_t k = 0; k < n && corner + k < m.indices.size(); ++k) {
        const tinyobj::index_t& i = m.indices[corner + k];
        if (i.vertex_index < 0 || size_t(i.vertex_index) >= file_vertices) {
          throw FileError("face " + std::to_string(faces + 1) + " uses vertex " +
                              std::to_string(i.vertex_index + 1) + ", but the file has " +
                              std::to_string(file_vertices) + " (v) vertices",
                          face_line(text, faces, [](size_t) { return false; }));
        }
        if (i.normal_index >= 0 && size_t(i.normal_index) >= file_normals) {
          throw FileError("face " + std::to_string(faces + 1) + " uses normal " +
                              std::to_string(i.normal_index + 1) + ", but the file has " +
                              std::to_string(file_normals) + " (vn) normals",
                          face_line(text, faces, [](size_t) { return false; }));
        }
        all_normals = all_normals && i.normal_index >= 0;
      }
      corner += n;
      triangles += n - 2;
    }
    // tinyobjloader stores a face's corner count in a byte: more than 255 corners wrap.
    if (corner != m.indices.size()) {
      throw FileError("a face has more than 255 vertices",
                      face_line(text, SIZE_MAX, [](size_t n) { return n > 255; }));
    }
  }
  check_triangle_budget(triangles, options);

  const bool use_normals =
      file_normals > 0 && all_normals &&
      (options.mode == NormalsMode::automatic || options.mode == NormalsMode::given);
  // The file's smoothing groups split vertices: a corner is (v, group), and a face smooths with
  // the faces of its own group only (mask 1), or with none (s off / 0: mask 0, faceted).
  const bool use_groups =
      !use_normals && statements.smoothing && !options.object_smoothing_groups &&
      (options.mode == NormalsMode::automatic || options.mode == NormalsMode::smooth);

  Model model;
  model.vertices = file_vertices;
  model.triangles = triangles;
  std::vector<int> piece_of_material;  // material id + 1 -> piece, -1 while none
  piece_of_material.assign(materials.size() + 1, -1);
  std::vector<VertexKeys> keys;
  std::vector<uint32_t> local;
  const float* positions = attrib.vertices.data();
  const float* normals = use_normals ? attrib.normals.data() : nullptr;
  uint32_t file_triangle = 0;
  for (const auto& shape : shapes) {
    const auto& m = shape.mesh;
    size_t corner = 0;
    for (size_t f = 0; f < m.num_face_vertices.size(); ++f) {
      const size_t n = m.num_face_vertices[f];
      const int material = m.material_ids[f];
      const size_t slot = size_t(material + 1);
      if (piece_of_material[slot] < 0) {
        piece_of_material[slot] = int(model.pieces.size());
        ModelPiece piece;
        if (material >= 0) {
          piece.label = materials[size_t(material)].name;
          piece.material = to_material(materials[size_t(material)]);
        }
        piece.mesh.automatic = use_normals ? NormalsMode::given : NormalsMode::smooth;
        model.pieces.push_back(std::move(piece));
        keys.emplace_back(file_vertices);
      }
      ModelPiece& piece = model.pieces[size_t(piece_of_material[slot])];
      VertexKeys& key = keys[size_t(piece_of_material[slot])];
      const uint32_t group = m.smoothing_group_ids[f];
      uint32_t made[256];
      uint32_t file_corner[256];
      for (size_t k = 0; k < n; ++k) {
        const tinyobj::index_t& i = m.indices[corner + k];
        const uint32_t second = use_normals ? uint32_t(i.normal_index) : (use_groups ? group : 0);
        file_corner[k] = uint32_t(i.vertex_index);
        made[k] = key.get(uint32_t(i.vertex_index), second, positions, normals, piece.mesh);
      }
      local.clear();
      triangulate_polygon(positions, file_corner, n, local);
      for (uint32_t k : local) piece.mesh.mesh.indices.push_back(made[k]);
      for (size_t t = 0; t < local.size() / 3; ++t) {
        piece.file_triangle.push_back(file_triangle++);
        if (use_groups) piece.mesh.smoothing_groups.push_back(group != 0 ? 1u : 0u);
      }
      corner += n;
    }
  }
  if (model.pieces.empty()) {  // no faces: one empty object, so the answer still has it
    ModelPiece piece;
    piece.mesh.automatic = NormalsMode::smooth;
    model.pieces.push_back(std::move(piece));
  }
  return model;
}

}  // namespace lightcast::io
