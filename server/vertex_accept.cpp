#include "server/vertex_accept.h"

#include <vector>

#include "server/accept.h"

namespace lightcast::server {

VertexAccept vertex_accept(std::string_view accept) {
  // The same reading of the header as the render's (server/accept.h): an Accept without a valid
  // range counts as absent, and accept_weight then welcomes both.
  const std::vector<MediaRange> ranges = parse_accept(accept);
  const int json = accept_weight(ranges, "application/json");
  const int glb = accept_weight(ranges, "model/gltf-binary");
  VertexAccept result;
  if (glb > json) {
    result.format = VertexFormat::glb;
  } else if (json > glb) {
    result.format = VertexFormat::json;
  } else if (json == 0) {
    result.acceptable = false;
  }
  return result;
}

}  // namespace lightcast::server
