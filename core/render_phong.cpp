#include "core/render_phong.h"

#include <algorithm>
#include <numeric>

#include "core/lighting_batch.h"

namespace lightcast {

void PhongSamples::reset(size_t capacity) {
  count_ = 0;
  one_key_ = true;
  // The kernel reads whole lane groups: a block at the end reads up to kLightLanes - 1 samples
  // past the last one, which must be finite (zeros here; earlier tiles' samples later on).
  const size_t n = capacity + kLightLanes;
  if (px_.size() >= n) return;
  key_.resize(n), slot_.resize(n), vertex_color_.resize(n);
  for (auto* a : {&px_, &py_, &pz_, &nx_, &ny_, &nz_}) a->assign(n, 0.0f);
}

void PhongSamples::shade(const LightingContext& ctx, const std::vector<RenderObject>& objects,
                         Color* colors) {
  if (count_ == 0) return;
  if (one_key_) {
    // The common case: the arrays already are the kernel's blocks.
    const RenderObject& ro = objects[key_[0] / 2];
    for (size_t i = 0; i < count_; i += kLightBlock) {
      const float* const p[6] = {&px_[i], &py_[i], &pz_[i], &nx_[i], &ny_[i], &nz_[i]};
      shade_block(ctx, ro, key_[0] & 1, &slot_[i], &vertex_color_[i], p,
                  std::min(kLightBlock, count_ - i), colors);
    }
    return;
  }
  // Several objects or sides (silhouettes, folds): gather each key's samples into blocks, in the
  // order they were traced.
  order_.resize(count_);
  std::iota(order_.begin(), order_.end(), 0u);
  std::stable_sort(order_.begin(), order_.end(),
                   [&](uint32_t a, uint32_t b) { return key_[a] < key_[b]; });
  alignas(64) float px[kLightBlock], py[kLightBlock], pz[kLightBlock], nx[kLightBlock],
      ny[kLightBlock], nz[kLightBlock];
  uint32_t slots[kLightBlock];
  Color vertex_colors[kLightBlock];
  size_t i = 0;
  while (i < count_) {
    const uint32_t key = key_[order_[i]];
    size_t count = 0;
    for (; i + count < count_ && count < kLightBlock && key_[order_[i + count]] == key; ++count) {
      const uint32_t s = order_[i + count];
      px[count] = px_[s], py[count] = py_[s], pz[count] = pz_[s];
      nx[count] = nx_[s], ny[count] = ny_[s], nz[count] = nz_[s];
      slots[count] = slot_[s], vertex_colors[count] = vertex_color_[s];
    }
    for (size_t j = count; j < padded_to_lanes(count); ++j)
      px[j] = py[j] = pz[j] = nx[j] = ny[j] = nz[j] = 0.0f;
    const float* const p[6] = {px, py, pz, nx, ny, nz};
    shade_block(ctx, objects[key / 2], key & 1, slots, vertex_colors, p, count, colors);
    i += count;
  }
}

void PhongSamples::shade_block(const LightingContext& ctx, const RenderObject& ro, bool back,
                               const uint32_t* slots, const Color* vertex_colors,
                               const float* const p[6], size_t count, Color* colors) {
  const Material& material = back ? ro.object->back_material : ro.object->material;
  LightSumsBlock sums;
  light_sums_block(ctx, material.shininess, {p[0], p[1], p[2], p[3], p[4], p[5], count},
                   back ? -1.0f : 1.0f, sums);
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

}  // namespace lightcast
