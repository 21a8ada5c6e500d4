// Turns an object's geometry into the shaded mesh that lighting and rendering use.
#pragma once

#include "core/scene.h"
#include "core/shaded_mesh.h"

namespace lightcast {

// Mesh: build_normals. Primitive: tessellate, then analytic normals (automatic/analytic) or
// build_normals for smooth/faceted ("given" is the primitive's own, analytic, normals). Generated
// vertices have source_vertex kNoSourceVertex. Throws SceneError for what cannot be built (file
// geometry, for now).
ShadedMesh shade_geometry(const Object& object);

}  // namespace lightcast
