#include <string>

#include "io/model.h"

namespace lightcast::io {

void check_vertex_budget(size_t vertices, const LoadOptions& options) {
  if (vertices > options.max_vertices) {
    throw FileError("the file has " + std::to_string(vertices) +
                        " vertices, over what is left of the request's limit (" +
                        std::to_string(options.max_vertices) + ")",
                    {}, true);
  }
}

void check_triangle_budget(size_t triangles, const LoadOptions& options) {
  if (triangles > options.max_triangles) {
    throw FileError("the file has at least " + std::to_string(triangles) +
                        " triangles, over what is left of the request's limit (" +
                        std::to_string(options.max_triangles) + ")",
                    {}, true);
  }
}

void check_memory_budget(size_t bytes, const LoadOptions& options) {
  if (bytes > options.max_memory) {
    throw FileError("loading the file takes at least " + std::to_string(bytes >> 20) +
                        " MiB, over what is left of the request's memory limit (" +
                        std::to_string(options.max_memory >> 20) + " MiB)",
                    {}, true);
  }
}

void check_piece_budget(size_t pieces, const LoadOptions& options) {
  if (pieces > options.max_pieces) {
    throw FileError("the file makes " + std::to_string(pieces) +
                        " objects (glTF: a piece per node and primitive), over what is left of "
                        "the request's limit (" +
                        std::to_string(options.max_pieces) + ")",
                    {}, true);
  }
}

}  // namespace lightcast::io
