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

}  // namespace lightcast::io
