// The per-vertex answer's format from an Accept header (RFC 9110, 12.5.1): JSON
// (application/json) or a GLB (model/gltf-binary), for POST /v1/vertex-colors when the scene's
// vertex_output.format is absent. A pure function of the header, testable without a socket.
#pragma once

#include <optional>
#include <string_view>

#include "core/scene.h"

namespace lightcast::server {

struct VertexAccept {
  // The format the client prefers; nullopt: no preference (no Accept, or both equally welcome,
  // which leaves the scene's default, JSON).
  std::optional<VertexFormat> format;
  bool acceptable = true;  // false: the header refuses both (q=0 or not listed): 406
};

// Each format's weight is accept_weight()'s (server/accept.h: the most specific range matching
// it; an Accept without a valid range welcomes both); the GLB is chosen only when its weight is
// the higher.
VertexAccept vertex_accept(std::string_view accept);

}  // namespace lightcast::server
