// PLY (ASCII, binary little- and big-endian): vertices with optional normals and colours, faces
// of any size. Written here rather than taken from assimp: assimp re-indexes vertices per face
// (the file's vertex numbers, which source_vertex reports, are lost) and sizes its buffers from
// the header's counts; this reader checks every count against the bytes there are first.
//
// load_ply in stages: read_header; check_counts (against the bytes); find_layout (what makes
// the mesh, or why nothing does); check_budgets (against the limits); read_body (element by
// element in file order); build_indices (faces into triangles). Nothing is allocated for a
// count the file claims before check_counts and check_budgets have passed it.
#include <algorithm>
#include <bit>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstring>
#include <string>

#include "core/cancellation.h"
#include "core/memory.h"
#include "io/model.h"
#include "io/text.h"
#include "io/triangulate.h"

namespace lightcast::io {
namespace {

enum class Type { i8, u8, i16, u16, i32, u32, f32, f64 };
enum class Format { ascii, little, big };

struct Property {
  std::string name;
  Type type = Type::f32;
  bool list = false;
  Type count_type = Type::u8;
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> properties;
};

size_t type_size(Type t) {
  switch (t) {
    case Type::i8:
    case Type::u8:
      return 1;
    case Type::i16:
    case Type::u16:
      return 2;
    case Type::i32:
    case Type::u32:
    case Type::f32:
      return 4;
    case Type::f64:
      return 8;
  }
  return 4;
}

// A vertex value the mesh can hold as a float: finite and within float's range (a double of
// 1e300 is finite, but inf as a float). False for NaN.
bool fits_float(double v) {
  return std::fabs(v) <= double(FLT_MAX);
}

// A list count or vertex index as a file may give it: a whole number in [0, 2^32 - 1] (a float
// type may hold 3.5, -1, 1e30 or NaN).
bool is_whole_count(double v) {
  return v >= 0.0 && v <= 4294967295.0 && v == std::floor(v);
}

// 1 for floats; else the largest value, which scales integer colours to [0,1].
double colour_scale(Type t) {
  switch (t) {
    case Type::i8:
    case Type::u8:
      return 255.0;
    case Type::i16:
    case Type::u16:
      return 65535.0;
    case Type::i32:
    case Type::u32:
      return 4294967295.0;
    default:
      return 1.0;
  }
}

bool parse_type(std::string_view s, Type& t) {
  static const std::pair<std::string_view, Type> names[] = {
      {"char", Type::i8},   {"int8", Type::i8},     {"uchar", Type::u8},   {"uint8", Type::u8},
      {"short", Type::i16}, {"int16", Type::i16},   {"ushort", Type::u16}, {"uint16", Type::u16},
      {"int", Type::i32},   {"int32", Type::i32},   {"uint", Type::u32},   {"uint32", Type::u32},
      {"float", Type::f32}, {"float32", Type::f32}, {"double", Type::f64}, {"float64", Type::f64}};
  for (const auto& [name, type] : names) {
    if (s == name) {
      t = type;
      return true;
    }
  }
  return false;
}

std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  Words w(line);
  for (std::string_view word = w.next(); !word.empty(); word = w.next()) out.push_back(word);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Stage 1: the header

struct Header {
  Format format = Format::ascii;
  std::vector<Element> elements;
  size_t body = 0;  // byte offset of the first byte after end_header's line
  size_t body_line = 0;
};

// The header's `property` line `w` (of the last element).
Property read_property(const std::vector<std::string_view>& w, const std::string& where) {
  Property p;
  bool ok;
  if (w.size() == 5 && w[1] == "list") {
    p.list = true;
    ok = parse_type(w[2], p.count_type) && parse_type(w[3], p.type);
    if (ok && (p.count_type == Type::f32 || p.count_type == Type::f64))
      throw FileError("a list's count must have an integer type", where);
    p.name = std::string(w[4]);
  } else if (w.size() == 3) {
    ok = parse_type(w[1], p.type);
    p.name = std::string(w[2]);
  } else {
    throw FileError("expected \"property <type> <name>\" or a list property", where);
  }
  if (!ok) throw FileError("unknown property type", where);
  return p;
}

Header read_header(std::string_view bytes) {
  if (!(bytes.starts_with("ply\n") || bytes.starts_with("ply\r\n"))) {
    throw FileError("not a PLY file: it must begin with the line \"ply\"", at_byte(0));
  }
  Header h;
  Lines lines(bytes);
  bool format_seen = false;
  CancelPoll poll;
  while (true) {
    poll.tick();
    std::string_view text;
    // The body may be binary: the header ends at a '\n' (the last line of a text need not).
    if (!lines.next(text) || !lines.ended())
      throw FileError("the header has no end_header line", at_line(lines.number()));
    const size_t line = lines.number();
    const auto w = words(text);
    const std::string where = at_line(line);
    if (line == 1 || w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") break;
    if (w[0] == "format") {
      if (w.size() != 3 || w[2] != "1.0") throw FileError("expected \"format <kind> 1.0\"", where);
      if (w[1] == "ascii") {
        h.format = Format::ascii;
      } else if (w[1] == "binary_little_endian") {
        h.format = Format::little;
      } else if (w[1] == "binary_big_endian") {
        h.format = Format::big;
      } else {
        throw FileError("unknown PLY format \"" + std::string(w[1]) + "\"", where);
      }
      format_seen = true;
    } else if (w[0] == "element") {
      if (w.size() != 3) throw FileError("expected \"element <name> <count>\"", where);
      Element e;
      e.name = std::string(w[1]);
      const auto r = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
      if (r.ec != std::errc() || r.ptr != w[2].data() + w[2].size())
        throw FileError("element count \"" + std::string(w[2]) + "\" is not a count", where);
      h.elements.push_back(std::move(e));
    } else if (w[0] == "property") {
      if (h.elements.empty()) throw FileError("a property before any element", where);
      h.elements.back().properties.push_back(read_property(w, where));
    } else {
      throw FileError("unknown header line \"" + std::string(w[0]) + "\"", where);
    }
  }
  if (!format_seen) throw FileError("the header has no format line", at_line(1));
  h.body = lines.pos();
  h.body_line = lines.number() + 1;
  return h;
}

// ---------------------------------------------------------------------------------------------
// Stages 2 to 4: the counts, the layout, the limits

// The face element's list of vertex indices (the last one so named), or -1.
int face_list_of(const Element& e) {
  int found = -1;
  for (size_t i = 0; i < e.properties.size(); ++i) {
    const Property& p = e.properties[i];
    if (p.list && (p.name == "vertex_indices" || p.name == "vertex_index")) found = int(i);
  }
  return found;
}

// Fewest bytes one row of the element can take: refuses counts the data cannot hold before
// anything is allocated for them. The face element's list holds at least 3 indices (fewer is an
// error).
size_t min_row_bytes(const Element& e, Format f, bool is_face = false) {
  const int face_list = is_face ? face_list_of(e) : -1;
  size_t n = 0;
  for (size_t i = 0; i < e.properties.size(); ++i) {
    const Property& p = e.properties[i];
    const size_t indices = int(i) == face_list ? 3 : 0;
    if (f == Format::ascii) {
      n += 2 * (1 + indices);  // a digit and a separator each
    } else {
      n += p.list ? type_size(p.count_type) + indices * type_size(p.type) : type_size(p.type);
    }
  }
  return n;
}

int find(const Element& e, std::string_view name) {
  for (size_t i = 0; i < e.properties.size(); ++i)
    if (!e.properties[i].list && e.properties[i].name == name) return int(i);
  return -1;
}

// The elements that make the mesh (the last of each name), each null when there is none.
struct MeshElements {
  const Element* vertex = nullptr;
  const Element* face = nullptr;
};

MeshElements find_mesh_elements(const Header& h) {
  MeshElements m;
  for (const Element& e : h.elements) {
    if (e.name == "vertex") m.vertex = &e;
    if (e.name == "face") m.face = &e;
  }
  return m;
}

// Every count against the bytes there are. (ASCII: the file's last value needs no separator
// after it.) An element without properties has rows of no bytes: any count of them is nothing
// to read, and read_body skips it, whatever its count.
void check_counts(const Header& h, size_t file_bytes, const Element* face) {
  size_t rest = file_bytes - h.body;
  const size_t slack = h.format == Format::ascii ? 1 : 0;
  for (const Element& e : h.elements) {
    const size_t row = min_row_bytes(e, h.format, &e == face);
    if (row > 0 && e.count > (rest + slack) / row) {
      throw FileError("element " + e.name + " claims " + std::to_string(e.count) +
                          " rows, but the " + std::to_string(rest) +
                          " bytes after the header can hold at most " +
                          std::to_string((rest + slack) / row),
                      at_byte(h.body));
    }
    rest -= std::min(rest, size_t(e.count) * row);
  }
}

// What the mesh is made of: the vertex element's properties used (by index in its rows, -1 when
// absent) and the face element's index list.
struct Layout {
  const Element* vertex = nullptr;
  const Element* face = nullptr;
  int face_list = -1;
  int px = -1, py = -1, pz = -1, nx = -1, ny = -1, nz = -1;
  int cr = -1, cg = -1, cb = -1, ca = -1;
  bool use_normals = false;  // the file's normals, when it has them and the mode takes them
  bool colours = false;
  size_t vertices = 0, faces = 0;
};

Layout find_layout(const MeshElements& m, const LoadOptions& options) {
  Layout l;
  if (!m.vertex) throw FileError("the file has no vertex element", {});
  const Element& vertex = *m.vertex;
  l.vertex = m.vertex;
  l.px = find(vertex, "x"), l.py = find(vertex, "y"), l.pz = find(vertex, "z");
  if (l.px < 0 || l.py < 0 || l.pz < 0)
    throw FileError("the vertex element needs properties x, y and z", {});
  l.nx = find(vertex, "nx"), l.ny = find(vertex, "ny"), l.nz = find(vertex, "nz");
  l.cr = find(vertex, "red"), l.cg = find(vertex, "green"), l.cb = find(vertex, "blue");
  l.ca = find(vertex, "alpha");
  const bool file_normals = l.nx >= 0 && l.ny >= 0 && l.nz >= 0;
  l.use_normals = file_normals &&
                  (options.mode == NormalsMode::automatic || options.mode == NormalsMode::given);
  l.colours = l.cr >= 0 && l.cg >= 0 && l.cb >= 0;
  if (m.face) {
    l.face_list = face_list_of(*m.face);
    if (l.face_list < 0) throw FileError("the face element has no vertex_indices list", {});
  }
  // A face has at least 3 corners (fewer is refused in read_body), so faces make triangles;
  // without any the vertices would be a mesh without indices, which reads as a triangle list.
  if (!m.face || m.face->count == 0) throw FileError("the file has no faces: nothing to light", {});
  l.face = m.face;
  l.vertices = size_t(vertex.count);
  l.faces = size_t(m.face->count);
  return l;
}

void check_budgets(const Layout& l, const LoadOptions& options) {
  check_vertex_budget(l.vertices, options);
  check_triangle_budget(l.faces, options);  // a face is >= 1 triangle
  // What is allocated from the counts: per vertex its position, normal, colour and file number;
  // per face its size and (at least) 3 corners.
  check_memory_budget(
      l.vertices * (16 + (l.use_normals ? 12 : 0) + (l.colours ? 16 : 0)) + 16 * l.faces, options);
}

// ---------------------------------------------------------------------------------------------
// Stage 5: the body

// A binary value at p (host order, or byte-swapped).
double load(Type t, const unsigned char* p, bool swap) {
  unsigned char b[8];
  const size_t n = type_size(t);
  std::memcpy(b, p, n);
  if (swap) std::reverse(b, b + n);
  switch (t) {
    case Type::i8:
      return double(int8_t(b[0]));
    case Type::u8:
      return double(b[0]);
    case Type::i16: {
      int16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case Type::u16: {
      uint16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case Type::i32: {
      int32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case Type::u32: {
      uint32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case Type::f32: {
      float v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case Type::f64: {
      double v;
      std::memcpy(&v, b, 8);
      return v;
    }
  }
  return 0.0;
}

// Reads values from the body: binary (bounds-checked, byte-swapped as needed) or ASCII words.
class Body {
 public:
  Body(std::string_view bytes, const Header& h)
      : bytes_(bytes), format_(h.format), cursor_(bytes, h.body, h.body_line) {}

  double value(Type t) {
    if (format_ == Format::ascii) return token();
    const size_t n = type_size(t);
    if (cursor_.remaining() < n) {
      throw FileError("the file ends in the middle of its data (truncated?)",
                      at_byte(cursor_.pos()));
    }
    const double v = load(t, here(), swapped());
    cursor_.advance(n);
    return v;
  }

  // A list count or index: an integer >= 0 (ASCII or binary).
  uint64_t count(Type t, const char* what) {
    const Mark at = mark();
    const double v = value(t);
    if (!is_whole_count(v))
      throw FileError(std::string(what) + " must be a whole number >= 0", where(at));
    return uint64_t(v);
  }

  // Where a value starts, kept cheaply; made into words only for an error.
  struct Mark {
    size_t byte, line;
  };
  Mark mark() const { return {cursor_.pos(), cursor_.line()}; }
  std::string where() const { return where(mark()); }
  std::string where(Mark m) const {
    return format_ == Format::ascii ? at_line(m.line) : at_byte(m.byte);
  }
  size_t remaining() const { return cursor_.remaining(); }
  // Binary fast paths: the bytes at the read position, and a move past them.
  const unsigned char* here() const {
    return reinterpret_cast<const unsigned char*>(cursor_.here());
  }
  void advance(size_t n) { cursor_.advance(n); }
  bool swapped() const {
    return (format_ == Format::big) == (std::endian::native == std::endian::little);
  }
  Format format() const { return format_; }
  // The file's bytes, and the byte of a pointer into them (for errors).
  const unsigned char* data() const {
    return reinterpret_cast<const unsigned char*>(bytes_.data());
  }
  size_t byte_of(const unsigned char* p) const { return size_t(p - data()); }

 private:
  double token() {
    if (!cursor_.skip_space())
      throw FileError("the file ends before all its elements were read (truncated?)", where());
    const char* first = cursor_.here();
    const char* last = cursor_.end();
    double v;
    const auto r = std::from_chars(first, last, v);
    if (r.ec != std::errc() || (r.ptr != last && !is_space(*r.ptr)))
      throw FileError("expected a number", where());
    cursor_.advance(size_t(r.ptr - first));
    return v;
  }

  std::string_view bytes_;
  Format format_;
  Words cursor_;  // ASCII: its words, lines counted; binary: only its position
};

// The corners of the faces read so far, one face after the other.
struct Faces {
  std::vector<uint32_t> corners;  // every face's vertex indices
  std::vector<uint32_t> size;     // corners per face

  // The triangles of the faces so far (n - 2 per face of n corners) against the limit, checked
  // as the faces come, so that a file of huge faces is refused before it is all read.
  void check_triangles(const LoadOptions& options) const {
    if (corners.size() - 2 * size.size() > options.max_triangles)
      check_triangle_budget(corners.size() - 2 * size.size(), options);
  }
};

// Vertex r of the mesh from its row: value(k) gives the row's property k, a float on the binary
// fast path and a double on the others. Colours are scaled from what it gives, and for 32-bit
// integer colours float and double give different results: each path keeps its type.
template <class Value>
void store_vertex(const Layout& l, size_t r, Mesh& mesh, Value&& value) {
  const std::vector<Property>& p = l.vertex->properties;
  float* pos = &mesh.positions[3 * r];
  pos[0] = float(value(l.px));
  pos[1] = float(value(l.py));
  pos[2] = float(value(l.pz));
  if (l.use_normals) {
    float* nrm = &mesh.normals[3 * r];
    nrm[0] = float(value(l.nx));
    nrm[1] = float(value(l.ny));
    nrm[2] = float(value(l.nz));
  }
  if (l.colours) {
    float* c = &mesh.colors[4 * r];
    c[0] = float(value(l.cr) / colour_scale(p[size_t(l.cr)].type));
    c[1] = float(value(l.cg) / colour_scale(p[size_t(l.cg)].type));
    c[2] = float(value(l.cb) / colour_scale(p[size_t(l.cb)].type));
    c[3] = l.ca >= 0 ? float(value(l.ca) / colour_scale(p[size_t(l.ca)].type)) : 1.0f;
  }
}

// Binary vertex rows of fixed size (no lists): each value read where it is, without a pass
// through Body per value.
void read_binary_vertices(Body& body, const Layout& l, Mesh& mesh, CancelPoll& poll) {
  const Element& e = *l.vertex;
  // All rows checked to be in the data here: check_counts counted the lists of the elements
  // before this one at their fewest entries.
  const size_t row_bytes = min_row_bytes(e, body.format());
  if (l.vertices > body.remaining() / row_bytes)
    throw FileError("the file ends in the middle of its data (truncated?)", body.where());
  std::vector<size_t> offset(e.properties.size());
  for (size_t k = 1; k < offset.size(); ++k)
    offset[k] = offset[k - 1] + type_size(e.properties[k - 1].type);
  const unsigned char* base = body.here();
  const bool swap = body.swapped();
  for (size_t r = 0; r < l.vertices; ++r) {
    poll.tick();
    store_vertex(l, r, mesh, [&](int k) {
      const unsigned char* at = base + r * row_bytes + offset[size_t(k)];
      const double v = load(e.properties[size_t(k)].type, at, swap);
      if (!fits_float(v)) {
        throw FileError(
            "vertex " + std::to_string(r) + " has a non-finite " + e.properties[size_t(k)].name,
            at_byte(body.byte_of(at)));
      }
      return float(v);
    });
  }
  body.advance(l.vertices * row_bytes);
}

// Binary faces of only the index list: counts and indices straight into the corner array; the
// range of every index checked in one pass at the end.
void read_binary_faces(Body& body, const Layout& l, Faces& faces, const LoadOptions& options,
                       CancelPoll& poll) {
  const Element& e = *l.face;
  const Property& p = e.properties[0];
  const size_t csize = type_size(p.count_type), isize = type_size(p.type);
  const bool swap = body.swapped();
  const bool raw = !swap && (p.type == Type::i32 || p.type == Type::u32);
  for (uint64_t r = 0; r < e.count; ++r) {
    poll.tick();
    if (body.remaining() < csize)
      throw FileError("the file ends in the middle of its data (truncated?)", body.where());
    const double count = load(p.count_type, body.here(), swap);
    const Body::Mark list_at = body.mark();
    // As Body::count reads them (the other paths): whole numbers first, then at least 3.
    if (!is_whole_count(count))
      throw FileError("a list's count must be a whole number >= 0", body.where(list_at));
    if (count < 3.0) {
      throw FileError("face " + std::to_string(r) + " has " + std::to_string(int64_t(count)) +
                          " vertices; a face needs at least 3",
                      body.where(list_at));
    }
    const size_t n = size_t(count);
    poll.tick(n);
    body.advance(csize);
    if (n > body.remaining() / isize) {
      throw FileError("face " + std::to_string(r) + " claims " + std::to_string(n) +
                          " vertices, more than the rest of the file holds (truncated?)",
                      body.where(list_at));
    }
    const size_t at = faces.corners.size();
    faces.corners.resize(at + n);
    if (raw) {
      std::memcpy(&faces.corners[at], body.here(), 4 * n);
    } else {
      for (size_t j = 0; j < n; ++j) {
        const double v = load(p.type, body.here() + j * isize, swap);
        if (!is_whole_count(v)) {
          throw FileError("a vertex index must be a whole number >= 0",
                          at_byte(body.byte_of(body.here() + j * isize)));
        }
        faces.corners[at + j] = uint32_t(v);
      }
    }
    body.advance(n * isize);
    faces.size.push_back(uint32_t(n));
    faces.check_triangles(options);
  }
}

// After read_binary_faces: refuses the first index past the vertices, with its face and byte.
void check_binary_face_indices(const Body& body, const Layout& l, const Faces& faces,
                               CancelPoll& poll) {
  const std::vector<uint32_t>& corners = faces.corners;
  uint32_t largest = 0;
  for (size_t b = 0; b < corners.size(); b += 4096) {
    poll.tick(4096);
    for (size_t i = b; i < std::min(corners.size(), b + 4096); ++i)
      largest = std::max(largest, corners[i]);
  }
  if (corners.empty() || largest < l.vertices) return;
  const Property& p = l.face->properties[0];
  const size_t csize = type_size(p.count_type), isize = type_size(p.type);
  // Back from the end of the face data to its start, then forward face by face.
  size_t first = 0;
  size_t byte = body.byte_of(body.here());
  for (size_t f = 0; f < faces.size.size(); ++f) {
    poll.tick();
    byte -= csize + isize * faces.size[f];
  }
  for (size_t f = 0; f < faces.size.size(); ++f) {
    poll.tick(faces.size[f]);
    for (size_t j = 0; j < faces.size[f]; ++j) {
      if (corners[first + j] >= l.vertices) {
        const double v = load(p.type, body.data() + byte + csize + j * isize, body.swapped());
        throw FileError("face " + std::to_string(f) + " uses vertex " + std::to_string(int64_t(v)) +
                            ", but the file has " + std::to_string(l.vertices) + " vertices",
                        at_byte(byte + csize + j * isize));
      }
    }
    first += faces.size[f];
    byte += csize + isize * faces.size[f];
  }
}

// The face element's index list of row r, at the read position.
void read_face_list(Body& body, const Property& p, uint64_t r, const Layout& l, bool ascii,
                    Faces& faces, const LoadOptions& options, CancelPoll& poll) {
  const Body::Mark list_at = body.mark();
  const uint64_t n = body.count(p.count_type, "a list's count");
  if (n < 3) {
    throw FileError("face " + std::to_string(r) + " has " + std::to_string(n) +
                        " vertices; a face needs at least 3",
                    body.where(list_at));
  }
  // Each index takes at least one byte (ASCII) or its size: a count the data cannot hold is
  // refused before the corners are stored.
  const size_t each = ascii ? 2 : type_size(p.type);
  if (n > body.remaining() / each)
    throw FileError("face " + std::to_string(r) + " claims " + std::to_string(n) +
                        " vertices, more than the rest of the file holds (truncated?)",
                    body.where(list_at));
  for (uint64_t j = 0; j < n; ++j) {
    poll.tick();
    const Body::Mark at = body.mark();
    const uint64_t index = body.count(p.type, "a vertex index");
    if (index >= l.vertices) {
      throw FileError("face " + std::to_string(r) + " uses vertex " + std::to_string(index) +
                          ", but the file has " + std::to_string(l.vertices) + " vertices",
                      body.where(at));
    }
    faces.corners.push_back(uint32_t(index));
  }
  faces.size.push_back(uint32_t(n));
  faces.check_triangles(options);
}

// Any element, ASCII or binary, one value at a time: the vertex element's values (each one a
// float can hold) into the mesh, the face element's index list into `faces`, the rest skipped.
void read_rows(Body& body, const Element& e, const Layout& l, bool ascii, Mesh& mesh, Faces& faces,
               const LoadOptions& options, CancelPoll& poll) {
  const bool is_vertex = &e == l.vertex, is_face = &e == l.face;
  std::vector<double> row(e.properties.size());
  for (uint64_t r = 0; r < e.count; ++r) {
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const Property& p = e.properties[k];
      poll.tick();
      if (!p.list) {
        const Body::Mark at = body.mark();
        row[k] = body.value(p.type);
        if (is_vertex && !fits_float(row[k])) {
          throw FileError("vertex " + std::to_string(r) + " has a non-finite " + p.name,
                          body.where(at));
        }
      } else if (is_face && int(k) == l.face_list) {
        read_face_list(body, p, r, l, ascii, faces, options, poll);
      } else {
        const uint64_t n = body.count(p.count_type, "a list's count");
        for (uint64_t j = 0; j < n; ++j) {  // a list we do not use
          poll.tick();
          body.value(p.type);
        }
      }
    }
    if (is_vertex) store_vertex(l, size_t(r), mesh, [&](int k) { return row[size_t(k)]; });
  }
}

// Every element in file order (faces may come before the vertices), each by the fastest path
// that can read it.
void read_body(std::string_view bytes, const Header& h, const Layout& l, Mesh& mesh, Faces& faces,
               const LoadOptions& options, CancelPoll& poll) {
  Body body(bytes, h);
  const bool binary = h.format != Format::ascii;
  for (const Element& e : h.elements) {
    if (e.properties.empty()) continue;  // rows of nothing: nothing to read, however many
    const bool is_vertex = &e == l.vertex, is_face = &e == l.face;
    if (is_face) {
      reserve_prefaulted(faces.size, size_t(e.count));
      reserve_prefaulted(faces.corners, 3 * size_t(e.count));
    }
    const bool fixed_row = std::none_of(e.properties.begin(), e.properties.end(),
                                        [](const Property& p) { return p.list; });
    if (binary && is_vertex && fixed_row) {
      read_binary_vertices(body, l, mesh, poll);
    } else if (binary && is_face && e.properties.size() == 1) {
      read_binary_faces(body, l, faces, options, poll);
      check_binary_face_indices(body, l, faces, poll);
    } else {
      read_rows(body, e, l, !binary, mesh, faces, options, poll);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Stage 6: triangles

// The faces as triangles, once every position is known. All triangles (the common case): the
// corners are the indices.
void build_indices(Faces& faces, Mesh& mesh, CancelPoll& poll) {
  const bool all_triangles = faces.corners.size() == 3 * faces.size.size();
  if (all_triangles) {
    mesh.indices = std::move(faces.corners);
    return;
  }
  reserve_prefaulted(mesh.indices, faces.corners.size() - 2 * faces.size.size());
  std::vector<uint32_t> local;
  size_t first = 0;
  for (uint32_t n : faces.size) {
    poll.tick(n);
    const uint32_t* c = &faces.corners[first];
    if (n == 3) {
      mesh.indices.insert(mesh.indices.end(), c, c + 3);
    } else {
      local.clear();
      triangulate_polygon(mesh.positions.data(), c, n, local);
      for (uint32_t k : local) mesh.indices.push_back(c[k]);
    }
    first += n;
  }
}

}  // namespace

Model load_ply(std::string_view bytes, const LoadOptions& options) {
  const Header h = read_header(bytes);
  const MeshElements elements = find_mesh_elements(h);
  check_counts(h, bytes.size(), elements.face);
  const Layout layout = find_layout(elements, options);
  check_budgets(layout, options);
  CancelPoll poll;

  Model model;
  const size_t vertices = layout.vertices;
  model.vertices = vertices;
  ModelPiece piece;
  Mesh& mesh = piece.mesh.mesh;
  // Written in full: faulted in at once (core/memory.h).
  reserve_prefaulted(mesh.positions, 3 * vertices);
  mesh.positions.resize(3 * vertices);
  if (layout.use_normals)
    reserve_prefaulted(mesh.normals, 3 * vertices), mesh.normals.resize(3 * vertices);
  if (layout.colours)
    reserve_prefaulted(mesh.colors, 4 * vertices), mesh.colors.resize(4 * vertices);
  Faces faces;
  read_body(bytes, h, layout, mesh, faces, options, poll);
  build_indices(faces, mesh, poll);
  model.triangles = mesh.indices.size() / 3;
  reserve_prefaulted(piece.mesh.file_vertex, vertices);
  piece.mesh.file_vertex.resize(vertices);
  for (size_t v = 0; v < vertices; ++v) {
    poll.tick();
    piece.mesh.file_vertex[v] = uint32_t(v);
  }
  piece.mesh.automatic = layout.use_normals ? NormalsMode::given : NormalsMode::smooth;
  model.pieces.push_back(std::move(piece));
  return model;
}

}  // namespace lightcast::io
