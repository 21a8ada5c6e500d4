// STL, ASCII and binary. Written here (see ply.cpp for why not assimp): an STL is a list
// of facets with their own corners, so the file's vertex k is corner k % 3 of facet k / 3.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <string>

#include "core/cancellation.h"
#include "core/shaded_mesh.h"
#include "io/model.h"
#include "io/text.h"

namespace lightcast::io {
namespace {

constexpr size_t kHeader = 84, kFacet = 50;

// Binary unless it starts with "solid" and is not exactly the size its facet count says (a
// binary header may itself begin with "solid", as some exporters write it).
bool is_binary(std::string_view bytes) {
  size_t i = 0;
  while (i < bytes.size() && is_space(bytes[i])) ++i;
  if (bytes.substr(i, 5) != "solid") return true;
  if (bytes.size() < kHeader) return false;
  uint32_t n;
  std::memcpy(&n, bytes.data() + 80, 4);
  return bytes.size() == kHeader + kFacet * size_t(n);
}

struct Facets {
  std::vector<float> corners;  // 9 floats per facet
  std::vector<float> normals;  // 3 per facet
};

Facets read_binary(std::string_view bytes, const LoadOptions& options) {
  if (bytes.size() < kHeader) {
    throw FileError("a binary STL starts with an 84-byte header, and the file has only " +
                        std::to_string(bytes.size()) + " bytes",
                    at_byte(bytes.size()));
  }
  uint32_t n;
  std::memcpy(&n, bytes.data() + 80, 4);
  const size_t expected = kHeader + kFacet * size_t(n);
  if (bytes.size() != expected) {
    throw FileError("the header claims " + std::to_string(n) + " facets, which take " +
                        std::to_string(expected) + " bytes, but the file has " +
                        std::to_string(bytes.size()) +
                        (bytes.size() < expected ? " (truncated?)" : ""),
                    at_byte(80));
  }
  check_triangle_budget(n, options);
  check_vertex_budget(3 * size_t(n), options);
  check_memory_budget(48 * size_t(n), options);
  Facets f;
  f.corners.resize(9 * size_t(n));
  f.normals.resize(3 * size_t(n));
  CancelPoll poll;
  for (size_t t = 0; t < n; ++t) {
    poll.tick();
    const char* p = bytes.data() + kHeader + kFacet * t;
    std::memcpy(&f.normals[3 * t], p, 12);  // little-endian, as the host (checked in load_files)
    std::memcpy(&f.corners[9 * t], p + 12, 36);
    for (size_t k = 0; k < 12; ++k) {
      const float v = k < 3 ? f.normals[3 * t + k] : f.corners[9 * t + k - 3];
      if (!std::isfinite(v)) {
        throw FileError("facet " + std::to_string(t) + " holds a non-finite number",
                        at_byte(kHeader + kFacet * t + 4 * k));
      }
    }
  }
  return f;
}

// The ASCII form's words: `word`, or an error naming what is there instead.
void expect(Words& w, std::string_view word) {
  const std::string_view found = w.next();
  if (found != word) {
    throw FileError(
        "expected \"" + std::string(word) + "\", found " +
            (found.empty() ? "the end of the file (truncated?)" : "\"" + std::string(found) + "\""),
        at_line(w.line()));
  }
}

// A float, finite (one that overflows float is refused, not made infinite).
float number(Words& w) {
  const std::string_view word = w.next();
  float v;
  const auto r = std::from_chars(word.data(), word.data() + word.size(), v);
  if (word.empty() || r.ec != std::errc() || r.ptr != word.data() + word.size() ||
      !std::isfinite(v)) {
    throw FileError(
        "expected a finite number, found " +
            (word.empty() ? "the end of the file (truncated?)" : "\"" + std::string(word) + "\""),
        at_line(w.line()));
  }
  return v;
}

Facets read_ascii(std::string_view text, const LoadOptions& options) {
  Facets f;
  Words w(text);
  bool any_solid = false;
  CancelPoll poll;
  while (true) {
    const std::string_view word = w.next();
    if (word.empty()) break;
    if (word != "solid") {
      throw FileError("expected \"solid\", found \"" + std::string(word) + "\"", at_line(w.line()));
    }
    any_solid = true;
    w.skip_line();
    while (true) {
      const std::string_view k = w.next();
      if (k == "endsolid") {
        w.skip_line();
        break;
      }
      if (k != "facet") {
        throw FileError(
            "expected \"facet\" or \"endsolid\", found " +
                (k.empty() ? "the end of the file (truncated?)" : "\"" + std::string(k) + "\""),
            at_line(w.line()));
      }
      poll.tick();
      const size_t facets = f.normals.size() / 3 + 1;
      if (facets > options.max_triangles || 3 * facets > options.max_vertices ||
          48 * facets > options.max_memory) {
        check_triangle_budget(facets, options);
        check_vertex_budget(3 * facets, options);
        check_memory_budget(48 * facets, options);
      }
      expect(w, "normal");
      for (int i = 0; i < 3; ++i) f.normals.push_back(number(w));
      expect(w, "outer");
      expect(w, "loop");
      for (int c = 0; c < 3; ++c) {
        expect(w, "vertex");
        for (int i = 0; i < 3; ++i) f.corners.push_back(number(w));
      }
      expect(w, "endloop");
      expect(w, "endfacet");
    }
  }
  if (!any_solid) throw FileError("an ASCII STL begins with \"solid\"", at_line(1));
  return f;
}

// Smooth normals need shared vertices, which STL does not have: corners with equal positions
// are welded into one (the file's vertex is the first such corner; vertices are numbered in the
// order of their first corners). Found by sorting the corners by position, O(n log n) whatever
// the positions are (a hash table's chains can be made long on purpose).
void weld_corners(const Facets& f, LoadedFileMesh& out, CancelPoll& poll) {
  const size_t n = f.normals.size() / 3;
  Mesh& mesh = out.mesh;
  struct Key {
    uint64_t xy, z_corner;  // the position's bits (-0 as +0, the same point), then the corner
    bool operator<(const Key& o) const {
      return xy < o.xy || (xy == o.xy && z_corner < o.z_corner);
    }
  };
  std::vector<Key> keys(3 * n);
  for (size_t c = 0; c < 3 * n; ++c) {
    poll.tick();
    uint32_t b[3];
    std::memcpy(b, &f.corners[3 * c], 12);
    for (uint32_t& x : b)
      if (x == 0x80000000u) x = 0;  // -0 and +0 are the same point
    keys[c] = {uint64_t(b[0]) << 32 | b[1], uint64_t(b[2]) << 32 | c};
  }
  // In blocks, so that a cancelled request stops within one; then merged.
  constexpr size_t kBlock = size_t{1} << 16;
  for (size_t b = 0; b < keys.size(); b += kBlock) {
    throw_if_cancelled();
    std::sort(keys.begin() + b, keys.begin() + std::min(keys.size(), b + kBlock));
  }
  for (size_t width = kBlock; width < keys.size(); width *= 2) {
    for (size_t b = 0; b + width < keys.size(); b += 2 * width) {
      throw_if_cancelled();
      std::inplace_merge(keys.begin() + b, keys.begin() + b + width,
                         keys.begin() + std::min(keys.size(), b + 2 * width));
    }
  }
  // indices[c]: first the first corner of c's position; then, in corner order, its vertex.
  mesh.indices.resize(3 * n);
  for (size_t j = 0; j < keys.size(); ++j) {
    poll.tick();
    const bool same = j > 0 && keys[j].xy == keys[j - 1].xy &&
                      keys[j].z_corner >> 32 == keys[j - 1].z_corner >> 32;
    mesh.indices[uint32_t(keys[j].z_corner)] =
        same ? mesh.indices[uint32_t(keys[j - 1].z_corner)] : uint32_t(keys[j].z_corner);
  }
  std::vector<Key>().swap(keys);
  for (size_t c = 0; c < 3 * n; ++c) {
    poll.tick();
    if (mesh.indices[c] == c) {
      const float* p = &f.corners[3 * c];
      mesh.indices[c] = uint32_t(mesh.positions.size() / 3);
      mesh.positions.insert(mesh.positions.end(), p, p + 3);
      out.file_vertex.push_back(uint32_t(c));
    } else {
      mesh.indices[c] = mesh.indices[mesh.indices[c]];  // an earlier corner: its vertex
    }
  }
}

// Every corner its own vertex, as the file has them; with `facet_normals`, the facet's normal at
// each of its corners.
void separate_corners(const Facets& f, bool facet_normals, LoadedFileMesh& out, CancelPoll& poll) {
  const size_t n = f.normals.size() / 3;
  Mesh& mesh = out.mesh;
  mesh.positions = f.corners;
  out.file_vertex.resize(3 * n);
  for (size_t c = 0; c < 3 * n; ++c) {
    poll.tick();
    out.file_vertex[c] = uint32_t(c);
  }
  mesh.indices = out.file_vertex;
  if (facet_normals) {
    mesh.normals.resize(9 * n);
    for (size_t t = 0; t < n; ++t) {
      poll.tick();
      for (int c = 0; c < 3; ++c) std::memcpy(&mesh.normals[9 * t + 3 * c], &f.normals[3 * t], 12);
    }
  }
}

}  // namespace

Model load_stl(std::string_view bytes, const LoadOptions& options) {
  const Facets f = is_binary(bytes) ? read_binary(bytes, options) : read_ascii(bytes, options);
  const size_t n = f.normals.size() / 3;
  Model model;
  model.vertices = 3 * n;
  model.triangles = n;
  // The facets, and per corner: welding's sort keys, index, position and file number (smooth),
  // or the copies below.
  check_memory_budget(n * (48 + (options.mode == NormalsMode::smooth ? 108 : 96)), options);
  CancelPoll poll;
  ModelPiece piece;
  if (options.mode == NormalsMode::smooth) {
    weld_corners(f, piece.mesh, poll);
  } else {
    separate_corners(f, options.mode == NormalsMode::given, piece.mesh, poll);
  }
  // STL is faceted by nature: its facets share no vertices. "auto" is faceted (normals from the
  // corners' winding; the stored facet normals are often zero or stale, so only "given" uses them).
  piece.mesh.automatic = NormalsMode::faceted;
  model.pieces.push_back(std::move(piece));
  return model;
}

}  // namespace lightcast::io
