// What the renderer keeps per object: its lit vertices, which way each triangle faces the camera,
// and its Embree geometry.
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <vector>

#include "core/scene.h"
#include "core/vertex_colors.h"

namespace lightcast {

inline constexpr uint32_t kNoTriangle = 0xFFFFFFFFu;

// Two mesh triangles that share an edge, given to Embree as one quad (v0, v1, v2, v3), which it
// intersects as the triangles (v0, v1, v3) and (v2, v3, v1): `first` with its vertex list rotated
// by first_rotation is (v0, v1, v3), `second` rotated by second_rotation is (v2, v3, v1). A lone
// triangle (second = kNoTriangle) is the quad (a, b, c, c), as Embree documents for triangles.
struct QuadPair {
  uint32_t first, second;
  uint8_t first_rotation, second_rotation;
};

// What a camera ray hit: a triangle of the shaded mesh and the barycentric weights of its
// vertices 0, 1, 2.
struct MeshHit {
  uint32_t triangle;
  glm::vec3 weights;
};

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

  // With `quads`, Embree sees quads instead: pairs of neighbouring triangles (grid-like meshes),
  // half the primitives for the BVH build and for the ray traversal.
  bool quads = false;
  std::vector<uint32_t> quad_indices;  // v0 v1 v2 v3 per quad
  std::vector<QuadPair> quad_pairs;

  uint32_t triangle(uint32_t prim) const { return subset ? prim_to_triangle[prim] : prim; }

  // The mesh triangle and weights of Embree's hit (u, v) on primitive `prim`.
  MeshHit hit(uint32_t prim, float u, float v) const {
    if (!quads) return {triangle(prim), glm::vec3(1.0f - u - v, u, v)};
    const QuadPair& q = quad_pairs[prim];
    // Embree reports the quad's own parametrisation: (u, v) in the first triangle where
    // u + v <= 1, else (1 - u', 1 - v') of the second triangle's (u', v'). Along the shared
    // diagonal both readings give the same point.
    if (q.second == kNoTriangle || u + v <= 1.0f)
      return {q.first, unrotated(glm::vec3(1.0f - u - v, u, v), q.first_rotation)};
    const float u2 = 1.0f - u, v2 = 1.0f - v;
    return {q.second, unrotated(glm::vec3(1.0f - u2 - v2, u2, v2), q.second_rotation)};
  }

 private:
  // Weights of a triangle's vertices 0, 1, 2 from those of its vertex list rotated by r (vertex k
  // of the rotated list is vertex (k + r) % 3).
  static glm::vec3 unrotated(glm::vec3 w, int r) {
    return r == 0 ? w : r == 1 ? glm::vec3(w.z, w.x, w.y) : glm::vec3(w.y, w.z, w.x);
  }

 public:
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

// The object's Embree geometry (quads or triangles) on its shared buffers, not yet committed.
RTCGeometry new_embree_geometry(RTCDevice device, const RenderObject& ro);

// An Embree scene holding every object's triangles, geometry id = object index. Shares the
// vertex and index buffers of `objects` (which must outlive the scene).
RTCScene build_embree_scene(RTCDevice device, const std::vector<RenderObject>& objects);

}  // namespace lightcast
