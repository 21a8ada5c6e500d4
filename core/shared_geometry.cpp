#include "core/shared_geometry.h"

#include <memory>
#include <string>

#include "core/camera.h"
#include "core/error.h"
#include "core/object_bvh.h"
#include "core/shade_geometry.h"
#include "core/shaded_mesh.h"

namespace lightcast {

void share_shaded_meshes(Scene& scene, StageTimes* times) {
  const StageClock clock(times, Stage::normals);
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    Object& o = scene.objects[i];
    if (o.shaded) continue;
    try {
      o.shaded = std::make_shared<const ShadedMesh>(shade_geometry(o));
    } catch (const SceneError& e) {
      throw SceneError(
          e.what(), "/objects/" + std::to_string(i) + (e.field().empty() ? "" : "/" + e.field()));
    }
  }
}

void share_object_bvhs(Scene& scene, const RenderOptions& options, StageTimes* times) {
  if (!options.object_bvh) return;
  const StageClock clock(times, Stage::bvh);
  const glm::mat4 view = view_matrix(scene.camera);
  for (Object& o : scene.objects) {
    if (!o.shaded || !instanceable(o, view * o.model)) continue;
    if (o.bvh && o.bvh->built_with(options.object_bvh_build, options.pair_quads)) continue;
    o.bvh =
        ObjectBvh::build(embree_device(), o.shaded, options.object_bvh_build, options.pair_quads);
  }
}

}  // namespace lightcast
