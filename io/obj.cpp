// Wavefront OBJ (+ MTL) through tinyobjloader: its callback parser reads the numbers and faces,
// its LoadMtl the materials; one scan here adds what the callbacks do not carry (each face's
// smoothing group, statement lines for errors). tinyobjloader's LoadObj keeps smoothing group
// ids too, but costs several times the parse (per-face vectors copied as they grow;
// bench/model_files_bench) and silently skips faces with bad indices when triangulating; here
// every index is checked first, and faces are triangulated by ear clipping (io/triangulate.h).
//
// load_obj in stages: scan; check_mtl_given; parse (tinyobjloader, once the scan's counts are
// within the limits); check_parsed and check_faces (what tinyobjloader lets through); keying (how
// corners become vertices); build_pieces (one per material).
#include <tiny_obj_loader.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <istream>
#include <map>
#include <sstream>
#include <streambuf>
#include <string>
#include <tuple>

#include "core/cancellation.h"
#include "core/memory.h"
#include "core/shaded_mesh.h"
#include "io/model.h"
#include "io/text.h"
#include "io/triangulate.h"

namespace lightcast::io {
namespace {

// What tinyobjloader's callback parser does not say: where statements are, and each face's
// smoothing group (the `s` in force at its `f` line).
struct Statements {
  std::vector<std::pair<std::string, size_t>> mtllib;  // file name, line
  std::vector<std::pair<std::string, size_t>> usemtl;  // material name, line
  std::vector<uint32_t> face_line;                     // per `f` statement with corners
  std::vector<uint32_t> face_group;                    // its smoothing group, 0 = off
  bool smoothing = false;                              // any `s` statement
  size_t v = 0, vn = 0;                                // `v` and `vn` statements
};

// A line without the blanks around it. In front only spaces and tabs, which tinyobjloader skips
// (a '\r' there is part of the statement for it too).
std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

bool starts_with_word(std::string_view line, std::string_view word) {
  return line.size() > word.size() && line.starts_with(word) &&
         (line[word.size()] == ' ' || line[word.size()] == '\t');
}

// One pass over the lines, as tinyobjloader splits them (at '\n', a trailing '\r' dropped).
Statements scan(std::string_view text) {
  Statements s;
  uint32_t group = 0;
  Lines lines(text);
  std::string_view raw;
  CancelPoll poll;
  while (lines.next(raw)) {
    poll.tick();
    const size_t line = lines.number();
    const std::string_view l = trim(raw);
    if (l.size() < 2) continue;
    switch (l[0]) {
      case 'v':
        if (l[1] == ' ' || l[1] == '\t') {
          ++s.v;
        } else if (starts_with_word(l, "vn")) {
          ++s.vn;
        }
        break;
      case 'f':
        if (starts_with_word(l, "f")) {
          s.face_line.push_back(uint32_t(line));
          s.face_group.push_back(group);
        }
        break;
      case 's':
        if (starts_with_word(l, "s")) {
          s.smoothing = true;
          const std::string_view v = trim(l.substr(1));
          uint32_t id = 0;  // "off", "0", or anything that is not a group number: off
          const auto r = std::from_chars(v.data(), v.data() + v.size(), id);
          group = r.ec == std::errc() ? id : 0;
        }
        break;
      case 'm':
        if (starts_with_word(l, "mtllib"))
          s.mtllib.emplace_back(std::string(trim(l.substr(6))), line);
        break;
      case 'u':
        if (starts_with_word(l, "usemtl"))
          s.usemtl.emplace_back(std::string(trim(l.substr(6))), line);
        break;
      default:
        break;
    }
  }
  return s;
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

// What tinyobjloader's callbacks hand over, kept as flat arrays. Corners are resolved to 0-based
// indices as they come (relative ones need the count read so far): kMissing where an OBJ number
// is 0 (absent, or a word atoi read as 0), kBefore where a relative one points before the start.
constexpr uint32_t kMissing = 0xFFFFFFFFu, kBefore = 0xFFFFFFFEu;

struct Parsed {
  std::vector<float> positions, normals;
  std::vector<uint32_t> corner_v, corner_vn;
  std::vector<uint32_t> face_first;  // first corner of each face, plus the end
  std::vector<int32_t> face_material;
  std::vector<tinyobj::material_t> materials;
  std::vector<bool> illum_given;  // per material: the MTL has its `illum` (illum_given())
  int32_t material = -1;
  // tinyobjloader's parse loop knows nothing of cancellation; its callbacks poll (each a step),
  // and Cancelled passes through it to the caller.
  CancelPoll poll;

  static uint32_t resolve(int32_t raw, size_t seen) {
    if (raw > 0) return uint32_t(raw - 1);
    if (raw == 0) return kMissing;
    return int64_t(seen) + raw >= 0 ? uint32_t(int64_t(seen) + raw) : kBefore;
  }
  static void vertex(void* p, float x, float y, float z, float) {
    auto& d = *static_cast<Parsed*>(p);
    d.poll.tick();
    d.positions.insert(d.positions.end(), {x, y, z});
  }
  static void normal(void* p, float x, float y, float z) {
    auto& d = *static_cast<Parsed*>(p);
    d.poll.tick();
    d.normals.insert(d.normals.end(), {x, y, z});
  }
  static void face(void* p, tinyobj::index_t* idx, int n) {
    auto& d = *static_cast<Parsed*>(p);
    d.poll.tick(uint64_t(std::max(n, 1)));
    const size_t v = d.positions.size() / 3, vn = d.normals.size() / 3;
    for (int k = 0; k < n; ++k) {
      d.corner_v.push_back(resolve(idx[k].vertex_index, v));
      d.corner_vn.push_back(resolve(idx[k].normal_index, vn));
    }
    d.face_first.push_back(uint32_t(d.corner_v.size()));
    d.face_material.push_back(d.material);
  }
  static void usemtl(void* p, const char*, int id) {
    auto& d = *static_cast<Parsed*>(p);
    d.poll.tick();
    d.material = id;
  }
  static void mtllib(void* p, const tinyobj::material_t* m, int n) {
    static_cast<Parsed*>(p)->materials.assign(m, m + n);
  }
};

// The text as an input stream, without a copy (tinyobjloader reads std::istream).
class MemoryBuf : public std::streambuf {
 public:
  explicit MemoryBuf(std::string_view text) {
    char* p = const_cast<char*>(text.data());  // only read: get area, no put area
    setg(p, p, p + text.size());
  }
};

// Per material of the MTL, in tinyobjloader's order (each `newmtl` with a name, as LoadMtl
// pushes them): whether it has an `illum` statement. LoadMtl reads an absent one as 0, which
// is not "absent": a material without one keeps its colours as given.
std::vector<bool> illum_given(std::string_view mtl) {
  std::vector<bool> given;
  bool named = false, has = false;
  Lines lines(mtl);
  std::string_view l;
  CancelPoll poll;
  while (lines.next(l)) {
    poll.tick();
    l = trim(l);
    if (starts_with_word(l, "newmtl")) {
      if (named) given.push_back(has);
      named = !trim(l.substr(6)).empty();
      has = false;
    } else if (starts_with_word(l, "illum")) {
      has = true;
    }
  }
  if (named) given.push_back(has);
  return given;
}

// The MTL illumination models as far as fixed-function GL can express them (docs/API.md):
// 0 "colour on, ambient off" is the constant colour Kd, the emission, with no ambient, diffuse
// or specular (the diffuse alpha stays d: GL's alpha); 1 "colour on, ambient on" has no
// highlight (specular 0, whatever Ks says); 2 (highlight on) and the higher models (their
// reflection, refraction and ray tracing have no GL counterpart) are Phong as given, as is a
// material without `illum`.
Material to_material(const tinyobj::material_t& m, bool has_illum) {
  Material out;
  out.ambient = Color(m.ambient[0], m.ambient[1], m.ambient[2], 1.0f);
  // d (dissolve) is the MTL's opacity: GL's alpha is the diffuse alpha.
  out.diffuse = Color(m.diffuse[0], m.diffuse[1], m.diffuse[2], m.dissolve);
  out.specular = Color(m.specular[0], m.specular[1], m.specular[2], 1.0f);
  out.emission = Color(m.emission[0], m.emission[1], m.emission[2], 1.0f);
  // Ns is the same Phong exponent as GL's shininess, whose range stops at 128.
  out.shininess = std::clamp(float(m.shininess), 0.0f, 128.0f);
  if (has_illum && m.illum == 0) {
    out.emission = Color(m.diffuse[0], m.diffuse[1], m.diffuse[2], 1.0f);
    out.ambient = Color(0.0f, 0.0f, 0.0f, 1.0f);
    out.diffuse = Color(0.0f, 0.0f, 0.0f, m.dissolve);
    out.specular = Color(0.0f, 0.0f, 0.0f, 1.0f);
    out.shininess = 0.0f;
  } else if (has_illum && m.illum == 1) {
    out.specular = Color(0.0f, 0.0f, 0.0f, 1.0f);
    out.shininess = 0.0f;
  }
  return out;
}

// The mesh vertices made so far, keyed by (file vertex, piece, second) where second is the
// normal index or the smoothing group (0 when neither splits vertices). One table for all pieces
// (memory ~ file vertices + mesh vertices, however many materials the file has): chains from
// each file vertex, a handful long. A file vertex with more than kChain keys (one vertex in 10^5
// smoothing groups, or with 10^5 normals) moves to an ordered map, so that no lookup costs more
// than O(log n) whatever the file.
class VertexKeys {
 public:
  explicit VertexKeys(size_t file_vertices) : first_(file_vertices, kNoSourceVertex) {}
  uint32_t get(uint32_t v, uint32_t piece, uint32_t second, const float* positions,
               const float* normals, LoadedFileMesh& out) {
    size_t chain = 0;
    if (first_[v] == kInMap) {
      const auto it = busy_.find({v, piece, second});
      if (it != busy_.end()) return it->second;
    } else {
      for (uint32_t k = first_[v]; k != kNoSourceVertex; k = nodes_[k].next, ++chain)
        if (nodes_[k].piece == piece && nodes_[k].second == second) return nodes_[k].made;
    }
    const uint32_t made = uint32_t(out.file_vertex.size());
    out.file_vertex.push_back(v);
    out.mesh.positions.insert(out.mesh.positions.end(), positions + 3 * size_t(v),
                              positions + 3 * size_t(v) + 3);
    if (normals) {
      out.mesh.normals.insert(out.mesh.normals.end(), normals + 3 * size_t(second),
                              normals + 3 * size_t(second) + 3);
    }
    if (first_[v] == kInMap) {
      busy_.emplace(std::make_tuple(v, piece, second), made);
    } else if (chain < kChain) {
      nodes_.push_back({first_[v], piece, second, made});
      first_[v] = uint32_t(nodes_.size() - 1);
    } else {  // the chain's nodes stay where they are, unused
      for (uint32_t k = first_[v]; k != kNoSourceVertex; k = nodes_[k].next)
        busy_.emplace(std::make_tuple(v, nodes_[k].piece, nodes_[k].second), nodes_[k].made);
      busy_.emplace(std::make_tuple(v, piece, second), made);
      first_[v] = kInMap;
    }
    return made;
  }

 private:
  static constexpr size_t kChain = 16;
  static constexpr uint32_t kInMap = kNoSourceVertex - 1;  // nodes_ never gets this far
  struct Node {
    uint32_t next, piece, second, made;
  };
  std::vector<uint32_t> first_;
  std::vector<Node> nodes_;
  std::map<std::tuple<uint32_t, uint32_t, uint32_t>, uint32_t> busy_;
};

// ---------------------------------------------------------------------------------------------
// The stages of load_obj, in order

// An MTL is given exactly when the OBJ names one.
void check_mtl_given(const Statements& statements, const LoadOptions& options) {
  if (options.mtl && statements.mtllib.empty()) {
    throw FileError("an MTL was given, but the OBJ has no mtllib statement that uses it");
  }
  if (!options.mtl && !statements.mtllib.empty()) {
    throw FileError("the OBJ names the material library \"" + statements.mtllib[0].first +
                        "\", but no MTL was given (file.mtl or file.mtl_part), or remove the "
                        "mtllib line",
                    at_line(statements.mtllib[0].second));
  }
}

// tinyobjloader's callback parser: the same number and MTL parsing as its LoadObj, without
// LoadObj's per-face vectors. Buffers sized by the scan and faulted in at once
// (core/memory.h), once the scan's counts are within the limits: each `v` line is a vertex,
// each `f` line at least a triangle (or an error) with at least 3 corners.
void parse(std::string_view text, const Statements& statements, const LoadOptions& options,
           Parsed& d) {
  const size_t faces = statements.face_line.size();
  check_vertex_budget(statements.v, options);
  check_triangle_budget(faces, options);
  check_memory_budget(12 * (statements.v + statements.vn) + 32 * faces, options);
  reserve_prefaulted(d.positions, 3 * statements.v);
  reserve_prefaulted(d.normals, 3 * statements.vn);
  reserve_prefaulted(d.corner_v, 3 * faces);
  reserve_prefaulted(d.corner_vn, 3 * faces);
  reserve_prefaulted(d.face_first, faces + 1);
  reserve_prefaulted(d.face_material, faces);
  d.face_first.push_back(0);
  tinyobj::callback_t cb;
  cb.vertex_cb = Parsed::vertex;
  cb.normal_cb = Parsed::normal;
  cb.index_cb = Parsed::face;
  cb.usemtl_cb = Parsed::usemtl;
  cb.mtllib_cb = Parsed::mtllib;
  GivenMtl reader(options.mtl);
  std::string warn, err;
  MemoryBuf buf(text);
  std::istream in(&buf);
  if (!tinyobj::LoadObjWithCallback(in, cb, &d, &reader, &warn, &err) || !err.empty()) {
    throw FileError(err.empty() ? std::string("tinyobjloader could not read the OBJ")
                                : std::string(trim(err)));
  }
  if (options.mtl && !d.materials.empty()) d.illum_given = illum_given(*options.mtl);
}

// What the parse does not refuse: a usemtl of a material the MTL lacks, faces it did not read
// as the scan did, numbers that are not finite.
void check_parsed(const Parsed& d, const Statements& statements, CancelPoll& poll) {
  for (const auto& [name, line] : statements.usemtl) {
    bool known = false;
    for (const auto& m : d.materials) known = known || m.name == name;
    if (!known) {
      throw FileError("usemtl \"" + name + "\": the MTL defines no material of that name",
                      at_line(line));
    }
  }
  const size_t faces = statements.face_line.size();
  if (d.face_material.size() != faces) {
    throw FileError("tinyobjloader read " + std::to_string(d.face_material.size()) +
                    " faces where there are " + std::to_string(faces) + " f statements");
  }
  for (const std::vector<float>* values : {&d.positions, &d.normals}) {
    for (size_t i = 0; i < values->size(); ++i) {
      poll.tick();
      if (!std::isfinite((*values)[i])) {
        throw FileError(std::string(values == &d.positions ? "vertex " : "normal ") +
                        std::to_string(i / 3 + 1) + " holds a non-finite number");
      }
    }
  }
}

struct FaceCounts {
  size_t triangles = 0;
  bool all_normals = true;  // every corner names a normal
};

// Every corner's vertex and normal in range, and at least 3 corners per face.
FaceCounts check_faces(const Parsed& d, const Statements& statements, CancelPoll& poll) {
  const size_t faces = statements.face_line.size();
  const size_t file_vertices = d.positions.size() / 3;
  const size_t file_normals = d.normals.size() / 3;
  const auto number = [](uint32_t i) {
    return i == kMissing ? std::string("0 (or a word that is not a number)")
                         : (i == kBefore ? std::string("before the first") : std::to_string(i + 1));
  };
  FaceCounts counts;
  for (size_t f = 0; f < faces; ++f) {
    const uint32_t first = d.face_first[f], last = d.face_first[f + 1];
    poll.tick(last - first + 1);
    if (last - first < 3) {
      throw FileError("a face has fewer than 3 vertices", at_line(statements.face_line[f]));
    }
    for (uint32_t c = first; c < last; ++c) {
      if (d.corner_v[c] >= file_vertices) {
        throw FileError("face " + std::to_string(f + 1) + " uses vertex " + number(d.corner_v[c]) +
                            ", but the file has " + std::to_string(file_vertices) + " (v) vertices",
                        at_line(statements.face_line[f]));
      }
      const uint32_t vn = d.corner_vn[c];
      if (vn != kMissing && vn >= file_normals) {
        throw FileError("face " + std::to_string(f + 1) + " uses normal " + number(vn) +
                            ", but the file has " + std::to_string(file_normals) + " (vn) normals",
                        at_line(statements.face_line[f]));
      }
      counts.all_normals = counts.all_normals && vn != kMissing;
    }
    counts.triangles += last - first - 2;
  }
  return counts;
}

// How the pieces' vertices are keyed: by (v, vn) when the file's normals are used, by
// (v, smoothing group) when its groups are, else by v alone.
struct Keying {
  bool use_normals = false;
  bool use_groups = false;
};

Keying keying(const Parsed& d, const Statements& statements, bool all_normals,
              const LoadOptions& options) {
  Keying k;
  k.use_normals = d.normals.size() / 3 > 0 && all_normals &&
                  (options.mode == NormalsMode::automatic || options.mode == NormalsMode::given);
  // The file's smoothing groups split vertices: a corner is (v, group), and a face smooths with
  // the faces of its own group only (mask 1), or with none (s off / 0: mask 0, faceted). A file
  // with no `s` statement at all is smooth throughout, as OBJ readers take it.
  k.use_groups = !k.use_normals && statements.smoothing && !options.object_smoothing_groups &&
                 (options.mode == NormalsMode::automatic || options.mode == NormalsMode::smooth);
  return k;
}

// The piece of the faces of `material` (-1: none), new when it has none yet.
ModelPiece& piece_for(int material, const Parsed& d, bool use_normals, size_t triangles,
                      std::vector<int>& piece_of_material, Model& model) {
  const size_t slot = size_t(material + 1);
  if (piece_of_material[slot] < 0) {
    piece_of_material[slot] = int(model.pieces.size());
    ModelPiece piece;
    if (material >= 0) {
      piece.label = d.materials[size_t(material)].name;
      piece.material =
          to_material(d.materials[size_t(material)],
                      size_t(material) >= d.illum_given.size() || d.illum_given[size_t(material)]);
    }
    piece.mesh.automatic = use_normals ? NormalsMode::given : NormalsMode::smooth;
    if (d.materials.empty()) {  // one piece: its sizes are known
      const size_t file_vertices = d.positions.size() / 3;
      reserve_prefaulted(piece.mesh.mesh.indices, 3 * triangles);
      reserve_prefaulted(piece.mesh.mesh.positions, 3 * file_vertices);
      reserve_prefaulted(piece.mesh.file_vertex, file_vertices);
    }
    model.pieces.push_back(std::move(piece));
  }
  return model.pieces[size_t(piece_of_material[slot])];
}

// A piece per material, in the order of first use; each face's corners become the piece's
// vertices (shared through `keys`), its polygon triangles. model.triangles is already the
// file's count: a file without materials has one piece, reserved from it.
void build_pieces(const Parsed& d, const Statements& statements, Keying keying, Model& model,
                  const LoadOptions& options, CancelPoll& poll) {
  const size_t faces = statements.face_line.size();
  std::vector<int> piece_of_material(d.materials.size() + 1, -1);  // material id + 1 -> piece
  VertexKeys keys(d.positions.size() / 3);
  std::vector<uint32_t> local, made;
  const float* positions = d.positions.data();
  const float* normals = keying.use_normals ? d.normals.data() : nullptr;
  uint32_t file_triangle = 0;
  for (size_t f = 0; f < faces; ++f) {
    const uint32_t first = d.face_first[f], n = d.face_first[f + 1] - first;
    poll.tick(n);
    const int material = d.face_material[f];
    ModelPiece& piece =
        piece_for(material, d, keying.use_normals, model.triangles, piece_of_material, model);
    const uint32_t piece_index = uint32_t(piece_of_material[size_t(material + 1)]);
    const uint32_t group = statements.face_group[f];
    made.resize(n);
    for (uint32_t k = 0; k < n; ++k) {
      const uint32_t c = first + k;
      const uint32_t second = keying.use_normals ? d.corner_vn[c] : (keying.use_groups ? group : 0);
      made[k] = keys.get(d.corner_v[c], piece_index, second, positions, normals, piece.mesh);
    }
    if (n == 3) {
      piece.mesh.mesh.indices.insert(piece.mesh.mesh.indices.end(), made.begin(), made.end());
    } else {
      local.clear();
      triangulate_polygon(positions, &d.corner_v[first], n, local);
      for (uint32_t k : local) piece.mesh.mesh.indices.push_back(made[k]);
    }
    for (size_t t = 0; t < n - 2; ++t) {
      // The file's triangle order, kept only for the object's own smoothing_groups.
      if (options.object_smoothing_groups) piece.file_triangle.push_back(file_triangle++);
      if (keying.use_groups) piece.mesh.smoothing_groups.push_back(group != 0 ? 1u : 0u);
    }
  }
  if (model.pieces.empty()) {  // no faces: one empty object, so the answer still has it
    ModelPiece piece;
    piece.mesh.automatic = NormalsMode::smooth;
    model.pieces.push_back(std::move(piece));
  }
}

}  // namespace

Model load_obj(std::string_view text, const LoadOptions& options) {
  const Statements statements = scan(text);
  check_mtl_given(statements, options);
  Parsed d;
  parse(text, statements, options, d);
  CancelPoll poll;
  check_parsed(d, statements, poll);
  const size_t file_vertices = d.positions.size() / 3;
  check_vertex_budget(file_vertices, options);
  const FaceCounts counts = check_faces(d, statements, poll);
  check_triangle_budget(counts.triangles, options);
  // What the pieces take at least, the parse's buffers still held: the indices, and per file
  // vertex its position, key and file number (more where vertices are split).
  const size_t faces = statements.face_line.size();
  check_memory_budget(
      12 * (statements.v + statements.vn) + 32 * faces + 12 * counts.triangles + 36 * file_vertices,
      options);

  Model model;
  model.vertices = file_vertices;
  model.triangles = counts.triangles;
  build_pieces(d, statements, keying(d, statements, counts.all_normals, options), model, options,
               poll);
  return model;
}

}  // namespace lightcast::io
