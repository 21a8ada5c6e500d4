// What every frame of one scene shares, made once for a request with several views: each
// object's shaded mesh (normals, tessellation) and its object-space BVH (core/object_bvh.h), both
// camera-independent. They are set on the objects (Object::shaded, Object::bvh) as the store's
// caches set them (api/stored_refs.h), so each render() then only lights the vertices in its eye
// space, builds its top level, traces and shades: the image is the one render() of that frame
// alone makes, bit for bit.
#pragma once

#include "core/render.h"
#include "core/scene.h"
#include "core/stage_times.h"

namespace lightcast {

// Sets Object::shaded of every object that has none (shade_geometry). Throws SceneError rooted at
// /objects/<i>, as shade_vertices() does. `times`: the normals stage.
void share_shaded_meshes(Scene& scene, StageTimes* times = nullptr);

// Sets Object::bvh of every object with a shaded mesh and no BVH that render() traces as an
// instance under the scene's current camera (instanceable), built as `options` asks. Call it
// before each frame's render(): an object that a camera cannot instance gets its BVH when a
// later one can. Throws Cancelled. `times`: the bvh stage.
void share_object_bvhs(Scene& scene, const RenderOptions& options = {},
                       StageTimes* times = nullptr);

}  // namespace lightcast
