// What the renderer keeps per object: its lit vertices, which way each triangle faces the camera,
// and its Embree geometry.
#pragma once

#include <cstdint>
#include <vector>

#include <embree3/rtcore.h>

#include "core/scene.h"
#include "core/vertex_colors.h"

namespace lightcast {

struct RenderObject {
  const Object* object = nullptr;
  const ObjectVertexColors* lit = nullptr;  // shaded mesh, eye-space vertices, vertex colours
  Shading shading = Shading::gouraud;
  Interpolation interpolation = Interpolation::perspective;
  // Per triangle: 1 when it is front-facing in window space (glFrontFace), else 0.
  std::vector<uint8_t> front;
  // Clip-space (x, y, w) per vertex, for window-space ("screen") interpolation.
  std::vector<glm::vec3> clip_xyw;
  // Embree primitive id -> triangle of the shaded mesh, when culling removed triangles
  // (empty: the identity).
  std::vector<uint32_t> prim_to_triangle;
  std::vector<uint32_t> kept_indices;  // the index buffer Embree sees when culling is on

  uint32_t triangle(uint32_t prim) const {
    return prim_to_triangle.empty() ? prim : prim_to_triangle[prim];
  }
};

// Facing and clip coordinates of every triangle under `projection`; the culled index subset.
void prepare_render_object(RenderObject& ro, const glm::mat4& projection);

// An Embree scene holding every object's triangles, geometry id = object index. Shares the
// vertex and index buffers of `objects` (which must outlive the scene).
RTCScene build_embree_scene(RTCDevice device, const std::vector<RenderObject>& objects);

}  // namespace lightcast
