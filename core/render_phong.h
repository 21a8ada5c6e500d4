// Phong shading of an image tile: the samples' interpolated eye-space positions and normals,
// collected structure-of-arrays as the tile is traced, then lit in blocks by the same vectorised
// kernel as the vertices (lighting_batch.h) and combined with the material in vector loops.
#pragma once

#include <cstdint>
#include <vector>

#include "core/lighting.h"
#include "core/render_objects.h"

namespace lightcast {

// A tile's Phong samples in the order they were traced: which vertices and weights each one
// interpolates. Sized once per thread (reset), so adding a sample is a few stores, with no
// per-sample record to sort in the common case of a tile that sees one object from one side. The
// interpolation of eye-space positions and normals happens later, a block at a time in vector
// loops, right before the block is lit.
class PhongSamples {
 public:
  // Room for `capacity` samples; forgets the previous tile's. (The lighting kernel's lane
  // padding is in the interpolated block, not here: see interpolate_eye_samples.)
  void reset(size_t capacity);
  // `key` = object * 2 + back; `slot` = where the colour goes; `v` the triangle's vertices and
  // `w` their weights. `vertex_color` (the interpolated mesh colour) is read only for objects
  // with color_material.
  void add(uint32_t key, uint32_t slot, const uint32_t* v, glm::vec3 w) {
    const size_t i = count_++;
    one_key_ = one_key_ && (i == 0 || key == key_[0]);
    key_[i] = key, slot_[i] = slot;
    i0_[i] = v[0], i1_[i] = v[1], i2_[i] = v[2];
    w0_[i] = w.x, w1_[i] = w.y, w2_[i] = w.z;
  }
  void set_vertex_color(const Color& c) { vertex_color_[count_ - 1] = c; }
  size_t size() const { return count_; }

  // Lights every sample with its object's (front or back) material and writes colors[slot].
  void shade(const LightingContext& ctx, const std::vector<RenderObject>& objects, Color* colors);

 private:
  // Samples from..from+count of the arrays (or, with `order`, the samples order[from..]).
  void shade_block(const LightingContext& ctx, const RenderObject& ro, bool back,
                   const uint32_t* order, size_t from, size_t count, Color* colors);

  size_t count_ = 0;
  bool one_key_ = true;
  std::vector<uint32_t> key_, slot_;
  std::vector<uint32_t> i0_, i1_, i2_;
  std::vector<float> w0_, w1_, w2_;
  std::vector<Color> vertex_color_;  // interpolated mesh colour, for color_material
  std::vector<uint32_t> order_;      // tiles with several keys: sample indices sorted by key
};

// Eye-space position and unit normal (zero stays zero, as GL_NORMALIZE) of `count` samples, each
// the weighted sum of three of the `vertices` vertices of `positions` and `normals` (xyz per
// vertex): the same operations in the same order as the scalar lerp, in vector loops. Writes
// padded_to_lanes(count) entries of each output (zeros past count).
void interpolate_eye_samples(const float* positions, const float* normals, size_t vertices,
                             const uint32_t* i0, const uint32_t* i1, const uint32_t* i2,
                             const float* w0, const float* w1, const float* w2, size_t count,
                             float* px, float* py, float* pz, float* nx, float* ny, float* nz);

}  // namespace lightcast
