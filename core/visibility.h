// What every camera sample of a frame saw: the renderer's trace, kept so that a request that
// changes only what shading reads (lights, materials, the lighting model, the shading mode)
// shades the same hits again instead of building a BVH and tracing (the relighting caches of
// issue 13, after Pixar's Lpics "deep framebuffer"). Shading a kept Visibility gives the same
// bytes as tracing again: it is the same hits, read by the same code.
#pragma once

#include <cstddef>
#include <cstdint>
#include <glm/glm.hpp>
#include <memory>
#include <vector>

#include "core/scene.h"

namespace lightcast {

// One camera sample's hit: object, triangle of its shaded mesh, its vertices and barycentric
// weights (carried so that shading does not look the triangle up again).
struct SampleHit {
  uint32_t object;  // kMissedObject: background
  uint32_t triangle;
  uint32_t v[3];
  glm::vec3 weights;  // hit point = weights.x v0 + weights.y v1 + weights.z v2
};
static_assert(sizeof(SampleHit) == 32);

inline constexpr uint32_t kMissedObject = 0xFFFFFFFFu;  // = RTC_INVALID_GEOMETRY_ID

// Side of the renderer's square tiles, in pixels; hits are kept tile by tile.
inline constexpr int kRenderTile = 16;

struct Visibility {
  // The frame it was traced for; shading checks them against its own scene.
  int width = 0, height = 0, samples = 0;
  Region region;
  int tiles_x = 0, tiles_y = 0;
  // Tile-major: tile (ty * tiles_x + tx) holds kRenderTile^2 * samples slots, slot
  // (ly * kRenderTile + lx) * samples + s; slots outside the image are not written.
  std::vector<SampleHit> hits;

  // What shading reads of each object besides its hits, camera-dependent too: facing per
  // triangle and clip-space (x, y, w) per vertex (core/render_objects.h), both always filled.
  struct PerObject {
    size_t vertices = 0, triangles = 0;  // of the shaded mesh it was traced on
    std::vector<uint8_t> front;
    std::vector<glm::vec3> clip_xyw;
  };
  std::vector<PerObject> objects;

  size_t slots_per_tile() const { return size_t(kRenderTile) * kRenderTile * size_t(samples); }
  size_t bytes() const {
    size_t b = sizeof(*this) + hits.size() * sizeof(SampleHit);
    for (const PerObject& o : objects)
      b += sizeof(o) + o.front.size() + o.clip_xyw.size() * sizeof(glm::vec3);
    return b;
  }
};

// What render() does with visibility: shade `cached` (traced for this scene's geometry,
// transforms, culling, camera and image; the caller keys it) instead of tracing, or, with
// `keep`, trace and hand the hits back in `made`.
struct VisibilityReuse {
  std::shared_ptr<const Visibility> cached;
  bool keep = false;
  std::shared_ptr<const Visibility> made;
};

}  // namespace lightcast
