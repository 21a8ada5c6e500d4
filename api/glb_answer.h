// The per-vertex answer as a glTF 2.0 binary (GLB): the lit colours baked into COLOR_0, for
// viewers (three.js, <model-viewer>, Blender) to show as they are. docs/API.md describes the
// layout; api/request_cost.h bounds its size (glb_object_bytes).
#pragma once

#include <string>
#include <vector>

#include "core/scene.h"
#include "core/vertex_colors.h"

namespace lightcast::api {

inline constexpr const char* kGlbContentType = "model/gltf-binary";

// `objects` are shade_vertices(scene)'s, one per scene object and in its order, with colours
// (and back colours under two_side) and the shaded meshes' object-space normals. Per object one
// node (its model matrix, or the identity with the transform baked into the vertices when the
// matrix is not translation x rotation x scale) and one mesh, for each object with triangles
// (the others have nothing to show and are left out); a glTF camera for a perspective
// or orthographic camera whose view is rigid. Never writes NaN: colours are clamped to [0,1]
// (NaN is 0), undefined (zero) normals become (0,0,1).
std::string vertex_colors_glb(const Scene& scene, const std::vector<ObjectVertexColors>& objects);

}  // namespace lightcast::api
