// What the renderer keeps per object: its lit vertices, which way each triangle faces the camera,
// and its Embree geometry.
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <vector>

#include "core/scene.h"
#include "core/vertex_colors.h"

namespace lightcast {

struct RenderObject {
  const Object* object = nullptr;
  const ObjectVertexColors* lit = nullptr;  // shaded mesh, eye-space vertices, vertex colours
  Shading shading = Shading::gouraud;
  Interpolation interpolation = Interpolation::perspective;
  // Per triangle: 1 when it is front-facing in window space (glFrontFace), else 0. Computed only
  // where something reads it (two-sided lighting, face culling): empty otherwise.
  std::vector<uint8_t> front;
  // Clip-space (x, y, w) per vertex, for window-space ("screen") interpolation and facing; empty
  // when neither is needed.
  std::vector<glm::vec3> clip_xyw;
  // Embree primitive id -> triangle of the shaded mesh, when culling (by face or by the view
  // frustum) removed triangles; Embree then reads `kept_indices` instead of the mesh's indices.
  bool subset = false;
  std::vector<uint32_t> prim_to_triangle;
  std::vector<uint32_t> kept_indices;

  uint32_t triangle(uint32_t prim) const { return subset ? prim_to_triangle[prim] : prim; }
  // Whether the triangle is front-facing; only meaningful where `front` was computed.
  bool is_front(uint32_t triangle) const { return front.empty() || front[triangle] != 0; }
};

// What prepare_render_object() computes for an object.
struct RenderNeeds {
  bool facing = false;  // `front`: two-sided lighting or face culling
  bool clip = false;    // `clip_xyw`: screen interpolation (facing implies it)
};

// Facing and clip coordinates of the triangles under `projection` as `needs` asks (cull != none
// always computes facing); the subset of triangles camera rays can hit: not culled by face and
// not entirely outside the view frustum. `frustum_cull` false keeps every triangle the face test
// keeps (for projections where the frustum test is not valid, see frustum_cull_valid()).
void prepare_render_object(RenderObject& ro, const glm::mat4& projection, RenderNeeds needs,
                           bool frustum_cull);

// Whether every camera ray of the frame lies in the clip-space frustum -w <= x, y, z <= w with
// w > 0 along it, so that a triangle outside one frustum plane cannot be hit: true for any
// projection whose unprojected near and far frame corners have w > 0 (every perspective and
// orthographic camera GL users build).
bool frustum_cull_valid(const glm::mat4& projection);

// An Embree scene holding every object's triangles, geometry id = object index. Shares the
// vertex and index buffers of `objects` (which must outlive the scene).
RTCScene build_embree_scene(RTCDevice device, const std::vector<RenderObject>& objects);

}  // namespace lightcast
