#include "core/render_objects.h"

#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace lightcast {

void prepare_render_object(RenderObject& ro, const glm::mat4& projection) {
  const ShadedMesh& mesh = ro.lit->mesh;
  const size_t n = mesh.vertex_count();
  const size_t t = mesh.triangle_count();
  const float* eye = ro.lit->eye_positions.data();
  ro.clip_xyw.resize(n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 8192), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const glm::vec4 c = projection * glm::vec4(eye[3 * i], eye[3 * i + 1], eye[3 * i + 2], 1.0f);
      ro.clip_xyw[i] = glm::vec3(c.x, c.y, c.w);
    }
  });
  // The sign of det[x y w] of the three clip-space vertices is the triangle's winding in window
  // space (homogeneous rasterisation, Olano & Greer 1997), defined even for triangles that cross
  // the eye plane and before clipping.
  const bool ccw_is_front = ro.object->front_face == FrontFace::ccw;
  ro.front.resize(t);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, t, 8192), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const uint32_t* v = &mesh.indices[3 * i];
      const float det = glm::determinant(glm::mat3(ro.clip_xyw[v[0]], ro.clip_xyw[v[1]],
                                                   ro.clip_xyw[v[2]]));
      ro.front[i] = (det > 0.0f) == ccw_is_front ? 1 : 0;
    }
  });
  const Cull cull = ro.object->cull;
  ro.prim_to_triangle.clear();
  ro.kept_indices.clear();
  if (cull != Cull::none) {
    // Culled faces are invisible to camera rays: they are left out of the BVH.
    for (size_t i = 0; i < t; ++i) {
      const bool culled = cull == Cull::back ? !ro.front[i] : ro.front[i];
      if (culled) continue;
      ro.prim_to_triangle.push_back(static_cast<uint32_t>(i));
      ro.kept_indices.insert(ro.kept_indices.end(), &mesh.indices[3 * i], &mesh.indices[3 * i + 3]);
    }
  }
}

RTCScene build_embree_scene(RTCDevice device, const std::vector<RenderObject>& objects) {
  RTCScene scene = rtcNewScene(device);
  if (!scene) throw std::runtime_error("cannot create an Embree scene");
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_LOW);
  // Robust (watertight) traversal and intersection: without it a ray through the exact shared
  // edge of two triangles can miss both -- visible as dotted background lines along mesh edges
  // that run through pixel centres (tests: Render.NoCracksAlongSharedEdges).
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  for (size_t id = 0; id < objects.size(); ++id) {
    const RenderObject& ro = objects[id];
    const ShadedMesh& mesh = ro.lit->mesh;
    const bool culled = ro.object->cull != Cull::none;
    const std::vector<uint32_t>& indices = culled ? ro.kept_indices : mesh.indices;
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    // One BVH per request, traced once: the cheapest build wins. Measured on a 1M-triangle mesh
    // (bench/render_bench): scene LOW alone builds in ~155 ms, with the geometry LOW too in ~42 ms,
    // for a trace ~10% slower.
    rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_LOW);
    // Empty geometry still takes its id, so that geometry id = object index.
    static const float kNoVertex[4] = {0, 0, 0, 0};
    static const uint32_t kNoIndex[3] = {0, 0, 0};
    const size_t vertices = mesh.vertex_count();
    const size_t triangles = indices.size() / 3;
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                               vertices ? ro.lit->eye_positions.data() : kNoVertex, 0,
                               3 * sizeof(float), vertices);
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                               triangles ? indices.data() : kNoIndex, 0, 3 * sizeof(uint32_t),
                               triangles);
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(scene, geom, static_cast<unsigned>(id));
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(scene);
  return scene;
}

}  // namespace lightcast
