#include "core/render_phong.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

#include "core/lighting_batch.h"

namespace lightcast {

void PhongSamples::reset(size_t capacity) {
  count_ = 0;
  one_key_ = true;
  if (key_.size() >= capacity) return;
  for (auto* a : {&key_, &slot_, &i0_, &i1_, &i2_}) a->resize(capacity);
  for (auto* a : {&w0_, &w1_, &w2_}) a->resize(capacity);
  vertex_color_.resize(capacity);
}

void PhongSamples::shade(const LightingContext& ctx, const std::vector<RenderObject>& objects,
                         Color* colors) {
  if (count_ == 0) return;
  if (one_key_) {
    // The common case: consecutive samples are the blocks, no gather.
    const RenderObject& ro = objects[key_[0] / 2];
    for (size_t i = 0; i < count_; i += kLightBlock)
      shade_block(ctx, ro, key_[0] & 1, nullptr, i, std::min(kLightBlock, count_ - i), colors);
    return;
  }
  // Several objects or sides (silhouettes, folds): each key's samples in blocks, in the order
  // they were traced.
  order_.resize(count_);
  std::iota(order_.begin(), order_.end(), 0u);
  std::stable_sort(order_.begin(), order_.end(),
                   [&](uint32_t a, uint32_t b) { return key_[a] < key_[b]; });
  size_t i = 0;
  while (i < count_) {
    const uint32_t key = key_[order_[i]];
    size_t count = 0;
    while (i + count < count_ && count < kLightBlock && key_[order_[i + count]] == key) ++count;
    shade_block(ctx, objects[key / 2], key & 1, order_.data(), i, count, colors);
    i += count;
  }
}

void PhongSamples::shade_block(const LightingContext& ctx, const RenderObject& ro, bool back,
                               const uint32_t* order, size_t from, size_t count, Color* colors) {
  const uint32_t *i0 = &i0_[from], *i1 = &i1_[from], *i2 = &i2_[from], *slots = &slot_[from];
  const float *w0 = &w0_[from], *w1 = &w1_[from], *w2 = &w2_[from];
  const Color* vertex_colors = &vertex_color_[from];
  alignas(64) uint32_t gi0[kLightBlock], gi1[kLightBlock], gi2[kLightBlock], gslots[kLightBlock];
  alignas(64) float gw0[kLightBlock], gw1[kLightBlock], gw2[kLightBlock];
  Color gcolors[kLightBlock];
  if (order) {
    const bool color_material = ro.object->color_material != ColorMaterial::none;
    for (size_t j = 0; j < count; ++j) {
      const uint32_t s = order[from + j];
      gi0[j] = i0_[s], gi1[j] = i1_[s], gi2[j] = i2_[s], gslots[j] = slot_[s];
      gw0[j] = w0_[s], gw1[j] = w1_[s], gw2[j] = w2_[s];
      if (color_material) gcolors[j] = vertex_color_[s];
    }
    i0 = gi0, i1 = gi1, i2 = gi2, slots = gslots, w0 = gw0, w1 = gw1, w2 = gw2;
    vertex_colors = gcolors;
  }
  alignas(64) float px[kLightBlock], py[kLightBlock], pz[kLightBlock], nx[kLightBlock],
      ny[kLightBlock], nz[kLightBlock];
  interpolate_eye_samples(ro.lit->eye_positions.data(), ro.lit->eye_normals.data(),
                          ro.lit->mesh->vertex_count(), i0, i1, i2, w0, w1, w2, count, px, py, pz,
                          nx, ny, nz);
  const Material& material = back ? ro.object->back_material : ro.object->material;
  LightSumsBlock sums;
  light_sums_block(ctx, material.shininess, {px, py, pz, nx, ny, nz, count}, back ? -1.0f : 1.0f,
                   sums);
  if (ro.object->color_material != ColorMaterial::none) {
    // The material differs per sample: combine() one by one.
    for (size_t j = 0; j < count; ++j) {
      const LightSums ls{{sums.ar[j], sums.ag[j], sums.ab[j]},
                         {sums.dr[j], sums.dg[j], sums.db[j]},
                         {sums.sr[j], sums.sg[j], sums.sb[j]}};
      colors[slots[j]] =
          combine(ctx.model,
                  apply_color_material(material, ro.object->color_material, vertex_colors[j]), ls);
    }
    return;
  }
  // combine() (lighting.h) for a block of one material, channel by channel over the block so that
  // the loops vectorise; the same operations in the same order, so the same colours.
  const glm::vec3 e(material.emission), a(material.ambient), d(material.diffuse),
      s(material.specular);
  const glm::vec3 base = e + a * glm::vec3(ctx.model.ambient);
  const float alpha = std::clamp(material.diffuse.a, 0.0f, 1.0f);
  const bool separate = ctx.model.separate_specular;
  const auto clamp01 = [](float x) { return std::min(std::max(x, 0.0f), 1.0f); };
  alignas(64) float out[3][kLightBlock];
  const float* amb[3] = {sums.ar, sums.ag, sums.ab};
  const float* dif[3] = {sums.dr, sums.dg, sums.db};
  const float* spe[3] = {sums.sr, sums.sg, sums.sb};
  for (int c = 0; c < 3; ++c) {
    const float* A = amb[c];
    const float* D = dif[c];
    const float* S = spe[c];
    float* o = out[c];
    if (separate) {
      for (size_t j = 0; j < count; ++j)
        o[j] = clamp01(clamp01(base[c] + a[c] * A[j] + d[c] * D[j]) + clamp01(s[c] * S[j]));
    } else {
      // GL_SINGLE_COLOR: the specular terms are part of the primary colour.
      for (size_t j = 0; j < count; ++j)
        o[j] = clamp01(base[c] + a[c] * A[j] + d[c] * D[j] + s[c] * S[j]);
    }
  }
  for (size_t j = 0; j < count; ++j)
    colors[slots[j]] = Color(out[0][j], out[1][j], out[2][j], alpha);
}

namespace {

// The body of interpolate_eye_samples() for an offset type: 32-bit offsets let the loop vectorise
// (GCC 12 does not vectorise it with 64-bit ones); meshes of 2^32 / 3 vertices or more take
// 64-bit ones.
template <class Offset>
[[gnu::always_inline]] inline void interpolate(
    const float* __restrict positions, const float* __restrict normals,
    const uint32_t* __restrict i0, const uint32_t* __restrict i1, const uint32_t* __restrict i2,
    const float* __restrict w0, const float* __restrict w1, const float* __restrict w2,
    size_t count, float* __restrict px, float* __restrict py, float* __restrict pz,
    float* __restrict nx, float* __restrict ny, float* __restrict nz) {
  for (size_t j = 0; j < count; ++j) {
    const Offset a = 3 * Offset(i0[j]), b = 3 * Offset(i1[j]), c = 3 * Offset(i2[j]);
    const float u = w0[j], v = w1[j], w = w2[j];
    px[j] = positions[a] * u + positions[b] * v + positions[c] * w;
    py[j] = positions[a + 1] * u + positions[b + 1] * v + positions[c + 1] * w;
    pz[j] = positions[a + 2] * u + positions[b + 2] * v + positions[c + 2] * w;
    const float x = normals[a] * u + normals[b] * v + normals[c] * w;
    const float y = normals[a + 1] * u + normals[b + 1] * v + normals[c + 1] * w;
    const float z = normals[a + 2] * u + normals[b + 2] * v + normals[c + 2] * w;
    const float len2 = x * x + y * y + z * z;
    const float len = std::sqrt(len2);
    const bool unit = len2 > 0.0f;
    nx[j] = unit ? x / len : 0.0f;
    ny[j] = unit ? y / len : 0.0f;
    nz[j] = unit ? z / len : 0.0f;
  }
  for (size_t j = count; j < padded_to_lanes(count); ++j)
    px[j] = py[j] = pz[j] = nx[j] = ny[j] = nz[j] = 0.0f;
}

}  // namespace

// Compiled for AVX-512, AVX2 and baseline x86-64 like the lighting kernel. Not under TSan: built
// with clang 16's -fsanitize=thread, the dispatcher chose the x86-64-v4 clone on a CPU without
// AVX-512 (SIGILL), so the tsan preset has the baseline only.
#if defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define LIGHTCAST_NO_TARGET_CLONES
#endif
#endif
#if !defined(LIGHTCAST_NO_TARGET_CLONES)
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
void interpolate_eye_samples(const float* positions, const float* normals, size_t vertices,
                        const uint32_t* i0, const uint32_t* i1, const uint32_t* i2, const float* w0,
                        const float* w1, const float* w2, size_t count, float* px, float* py,
                        float* pz, float* nx, float* ny, float* nz) {
  if (vertices <= UINT32_MAX / 3)
    interpolate<uint32_t>(positions, normals, i0, i1, i2, w0, w1, w2, count, px, py, pz, nx, ny,
                          nz);
  else
    interpolate<size_t>(positions, normals, i0, i1, i2, w0, w1, w2, count, px, py, pz, nx, ny, nz);
}

}  // namespace lightcast
