// Vertex normals of a triangle mesh, as the seed lecture and OpenGL users make them.
#pragma once

#include "core/scene.h"
#include "core/shaded_mesh.h"

namespace lightcast {

// The shaded mesh of `mesh` under `options` (mode given, smooth or faceted; automatic means given
// when the mesh has normals, else smooth). Zero-area triangles add nothing to a vertex normal;
// a vertex with no usable face gets a zero normal, never NaN. Given normals are normalized.
// Vertices are never welded: equal positions under different indices stay apart (the mesh's
// connectivity is the user's). With crease_angle, smoothing_groups or faceted the vertices are
// made from the triangles' corners (source_vertex says from which), so unused ones are dropped.
// Throws SceneError for inconsistent arrays (index out of range, wrong normal/colour/mask count).
ShadedMesh build_normals(const Mesh& mesh, const NormalsOptions& options);

}  // namespace lightcast
