// The wire names of the per-vertex answer's arrays and encodings: one table for the parser, the
// canonical dump and the answer writer, so that the three can never spell one differently.
#pragma once

#include <array>
#include <string_view>

#include "core/scene.h"

namespace lightcast::api {

// Indexed by VertexField: the key of the array in the answer and its name in vertex_output.fields.
inline constexpr std::array<std::string_view, kVertexFieldCount> kVertexFieldNames = {
    "colors", "back_colors", "positions", "normals", "indices", "source_vertex"};

inline constexpr std::string_view vertex_field_name(VertexField f) {
  return kVertexFieldNames[unsigned(f)];
}

inline constexpr std::string_view vertex_encoding_name(VertexEncoding e) {
  switch (e) {
    case VertexEncoding::json:
      return "json";
    case VertexEncoding::base64_f32:
      return "base64-f32";
    case VertexEncoding::base64_unorm8:
      return "base64-unorm8";
  }
  return "json";
}

}  // namespace lightcast::api
