// Turns an object's geometry into the shaded mesh that lighting and rendering use.
#pragma once

#include "core/scene.h"
#include "core/shaded_mesh.h"

namespace lightcast {

// Mesh: build_normals. Primitive: tessellate, then analytic normals (automatic/analytic) or
// build_normals for smooth/faceted ("given" is the primitive's own, analytic, normals). Generated
// vertices have source_vertex kNoSourceVertex. File: the mesh loading made of it (FileGeometry::
// loaded), through build_normals like an inline mesh ("auto" is the file's own default, its `s`
// groups apply in smooth mode unless the object gives smoothing_groups), source_vertex mapped to
// the file's vertices. Throws SceneError for what cannot be built (a file that was not loaded).
ShadedMesh shade_geometry(const Object& object);

}  // namespace lightcast
