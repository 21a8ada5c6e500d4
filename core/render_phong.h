// Phong shading of an image tile: the samples' interpolated eye-space positions and normals,
// collected structure-of-arrays as the tile is traced, then lit in blocks by the same vectorised
// kernel as the vertices (lighting_batch.h) and combined with the material in vector loops.
#pragma once

#include <cstdint>
#include <vector>

#include "core/lighting.h"
#include "core/render_objects.h"

namespace lightcast {

// A tile's Phong samples in the order they were traced. Sized once per thread (reset), so adding a
// sample is a few stores, with no per-sample record to sort in the common case of a tile that sees
// one object from one side.
class PhongSamples {
 public:
  // Room for `capacity` samples (plus the kernel's lane padding); forgets the previous tile's.
  void reset(size_t capacity);
  // `key` = object * 2 + back; `slot` = where the colour goes.
  void add(uint32_t key, uint32_t slot, glm::vec3 p, glm::vec3 n, const Color& vertex_color) {
    const size_t i = count_++;
    one_key_ = one_key_ && (i == 0 || key == key_[0]);
    key_[i] = key, slot_[i] = slot;
    px_[i] = p.x, py_[i] = p.y, pz_[i] = p.z, nx_[i] = n.x, ny_[i] = n.y, nz_[i] = n.z;
    vertex_color_[i] = vertex_color;
  }
  size_t size() const { return count_; }

  // Lights every sample with its object's (front or back) material and writes colors[slot].
  void shade(const LightingContext& ctx, const std::vector<RenderObject>& objects, Color* colors);

 private:
  void shade_block(const LightingContext& ctx, const RenderObject& ro, bool back,
                   const uint32_t* slots, const Color* vertex_colors, const float* const p[6],
                   size_t count, Color* colors);

  size_t count_ = 0;
  bool one_key_ = true;
  std::vector<uint32_t> key_, slot_;
  std::vector<float> px_, py_, pz_, nx_, ny_, nz_;
  std::vector<Color> vertex_color_;  // interpolated mesh colour, for color_material
  std::vector<uint32_t> order_;      // tiles with several keys: sample indices sorted by key
};

}  // namespace lightcast
