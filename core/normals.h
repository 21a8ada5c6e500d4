// Vertex normals of a triangle mesh, as the seed lecture and OpenGL users make them.
#pragma once

#include <cstddef>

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
// Polls for cancellation (core/cancellation.h) and takes O(n log n) at most: a vertex of any
// valence costs O(valence log valence) with crease_angle or smoothing_groups. The one exception
// is refused: a vertex whose many faces have normals spread so densely that the crease rule cannot
// be applied in that time throws SceneError (field "normals/crease_angle" or
// "normals/smoothing_groups").
ShadedMesh build_normals(const Mesh& mesh, const NormalsOptions& options);

// For cost estimates: with crease_angle or smoothing_groups, build_normals needs, besides its
// output and ~40 bytes per corner of its own, up to this many bytes per corner of its busiest
// vertex while it splits it, when that has more than 64 corners (a vertex has at most one
// corner per triangle with area; measured ~110-160 at a vertex of 10^6).
inline constexpr size_t kBusyVertexBytesPerCorner = 192;

namespace detail {
// build_normals with vertices of at most `pairwise_valence` corners split pair by pair (64 in
// build_normals) and busier ones by the bounded method: for tests that compare the two.
ShadedMesh build_normals(const Mesh& mesh, const NormalsOptions& options, size_t pairwise_valence);
}  // namespace detail

}  // namespace lightcast
