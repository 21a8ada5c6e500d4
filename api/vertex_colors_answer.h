// The per-vertex colours answer of API.md, as JSON text.
#pragma once

#include <string>
#include <vector>

#include "core/scene.h"
#include "core/vertex_colors.h"

namespace lightcast::api {

// {"objects":[{"name","vertex_count","colors","back_colors"?,"positions"?,"normals"?,"indices"?,
// "source_vertex"?}]}. With VertexEncoding::base64_f32 every array is a base64 string of
// little-endian float32 (uint32 for indices and source_vertex) under the same key;
// base64_unorm8 writes colors and back_colors as base64 of RGBA8 bytes instead (each channel
// clamped to [0,1], then round(c * 255) with halves up; NaN is 0) and the rest as base64_f32.
// The geometry arrays are present only where shading changed the vertex set; source_vertex only
// where the shaded vertices came from input vertices (meshes and files, not primitives).
// back_colors is written for every object when `two_side` is set. Of those, only the arrays in
// `fields` are written; name and vertex_count always are. With ColorSpace::srgb the colours'
// R, G and B are encoded by the sRGB transfer function (api/srgb.h) before they are written in
// any encoding (before the RGBA8 rounding under base64_unorm8), alpha as it is.
std::string vertex_colors_json(const std::vector<ObjectVertexColors>& objects,
                               VertexEncoding encoding, bool two_side,
                               VertexFields fields = VertexFields::all(),
                               ColorSpace color_space = ColorSpace::linear);

}  // namespace lightcast::api
