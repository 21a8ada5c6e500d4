// What a model file loader makes: the pieces that become objects, and the file's lights.
// Loaders read bytes and know nothing of JSON; api/load_files.h puts the result into the scene.
#pragma once

#include <cstddef>
#include <cstdint>
#include <glm/glm.hpp>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/scene.h"

namespace lightcast::io {

// One piece of a model: what becomes one object of the scene.
struct ModelPiece {
  std::string label;  // material (OBJ), node and primitive (glTF); names the object when split
  LoadedFileMesh mesh;
  std::optional<Material> material;  // the file's own material for these triangles, if any
  glm::mat4 transform{1.0f};         // piece to file root (glTF node transforms); else identity
  // Per triangle: its index in the file's triangle order; empty when that is the piece's order.
  std::vector<uint32_t> file_triangle;
};

struct Model {
  std::vector<ModelPiece> pieces;
  std::vector<Light> lights;  // glTF KHR_lights_punctual, in the file's root space
  size_t vertices = 0;        // the file's input vertices, counted against Limits::max_vertices
  size_t triangles = 0;       // all pieces' triangles
};

// What the loader may use of the request's limits, and how the object wants its normals (which
// decides how vertices are keyed: an OBJ corner is (v, vn) only when its normals are used).
struct LoadOptions {
  NormalsMode mode = NormalsMode::automatic;
  bool object_smoothing_groups = false;  // the object gives its own: the file's `s` are not used
  size_t max_vertices = SIZE_MAX;        // what is left of the request's limits
  size_t max_triangles = SIZE_MAX;
  // What is left of Limits::max_request_memory for the buffers the loader makes (estimated from
  // the counts before they are allocated).
  size_t max_memory = SIZE_MAX;
  // Pieces (objects) the file may make: what is left of Limits::max_objects. Even unset, no file
  // makes more than the largest max_objects a server accepts (glTF can name a mesh of many
  // primitives from many nodes, each (node, primitive) a piece, with no vertex of its own).
  size_t max_pieces = kMaxPieces;
  static constexpr size_t kMaxPieces = size_t{1} << 20;
  // OBJ: the MTL library's text when one was given.
  std::optional<std::string_view> mtl;
  // glTF / GLB: what a buffer's relative URI names, by the URI decoded (gltf_uri_name): the
  // request's multipart parts (FileGeometry::resources). Null: none.
  const std::map<std::string, SharedBytes, std::less<>>* resources = nullptr;
};

// A file that cannot be loaded. `where` is " (line 12)", " (byte 84)" or empty; too_large marks
// a file over the limits (413) rather than a broken one (422).
class FileError : public std::runtime_error {
 public:
  FileError(std::string message, std::string where = {}, bool too_large = false)
      : std::runtime_error(std::move(message)), where_(std::move(where)), too_large_(too_large) {}
  const std::string& where() const { return where_; }
  bool too_large() const { return too_large_; }

 private:
  std::string where_;
  bool too_large_;
};

inline std::string at_line(size_t line) {
  return " (line " + std::to_string(line) + ")";
}
inline std::string at_byte(size_t byte) {
  return " (byte " + std::to_string(byte) + ")";
}

// Each loader throws FileError; none allocates for a count the file claims before checking it
// against the bytes there are and against the limits. They poll for cancellation
// (core/cancellation.h) in every loop as long as the file, and let lightcast::Cancelled through:
// it is not a FileError. A glTF's JSON nested deeper than kMaxJsonDepth levels is refused
// before the glTF reader (which recurses per level) sees it.
Model load_obj(std::string_view text, const LoadOptions& options);
Model load_ply(std::string_view bytes, const LoadOptions& options);
Model load_stl(std::string_view bytes, const LoadOptions& options);
Model load_gltf(std::string_view bytes, bool binary, const LoadOptions& options);

inline constexpr size_t kMaxJsonDepth = 64;  // as the request's own JSON

// A glTF buffer that names its bytes by a URI other than a data: URI (an external file).
struct GltfExternalBuffer {
  size_t index;     // in `buffers`
  std::string uri;  // as the file writes it
};
// The glTF's (or the GLB's JSON chunk's) buffers with such a URI, read without recursion and
// without tinygltf; JSON that does not parse gives the ones before the error (tinygltf reports
// it when the file is loaded). Images are not listed: they are never read.
std::vector<GltfExternalBuffer> gltf_external_buffers(std::string_view bytes, bool binary);
// The part name a glTF URI names: an RFC 3986 relative reference (a relative path, as the glTF
// specification has it), percent-decoded. FileError (its message says why) for what is not a
// plain relative path: a scheme ("file:", "http:"), an absolute or network path ("/x", "//h"),
// "." or ".." segments (also percent-encoded), a query or fragment, a backslash, a control
// character (decoded too), bad percent-encoding, or nothing.
std::string gltf_uri_name(std::string_view uri);

// Checks claimed counts against the limits (413 FileError) before anything is allocated.
void check_vertex_budget(size_t vertices, const LoadOptions& options);
void check_triangle_budget(size_t triangles, const LoadOptions& options);
void check_memory_budget(size_t bytes, const LoadOptions& options);
void check_piece_budget(size_t pieces, const LoadOptions& options);

}  // namespace lightcast::io
