// The vectorised form of light_sums() (lighting.cpp). Each light is one pass over the block with
// its kind fixed at compile time, so the loop body has no per-light branches; the body is written
// in 16-lane vectors (simd_math.h) and compiled for AVX-512, AVX2 and baseline x86-64
// (target_clones, chosen at run time). Inputs are finite (the parser rejects non-finite numbers)
// and the zero-length cases are handled by selects, not by inf/NaN.
#include "core/lighting_batch.h"

#include <cfloat>
#include <cmath>

#include "core/simd_math.h"

namespace lightcast {
namespace {

static_assert(kLightLanes == simd::kLanes);

template <bool kDirectional, bool kSpot, bool kLocalViewer, bool kLecture>
__attribute__((always_inline)) inline void light_pass(const EyeLight& light, float shininess,
                                                      const VertexBlock& b, float sign,
                                                      LightSumsBlock& o) {
  using simd::vf;
  const float kc = light.attenuation.constant, kl = light.attenuation.linear,
              kq = light.attenuation.quadratic;
  const float cos_cutoff = light.spot_cos_cutoff;
  // Fixed groups of kLanes: every vertex goes through the same vector code whatever its position
  // in the block (no scalar epilogue), so a result never depends on how vertices or pixels were
  // grouped -- images stay identical for any region or thread count.
  for (size_t i = 0; i < b.count; i += simd::kLanes) {
    const vf x = simd::load(b.px + i), y = simd::load(b.py + i), z = simd::load(b.pz + i);
    const vf nx = sign * simd::load(b.nx + i), ny = sign * simd::load(b.ny + i),
             nz = sign * simd::load(b.nz + i);

    vf lx, ly, lz, att;
    if constexpr (kDirectional) {
      lx = simd::splat(light.direction.x), ly = simd::splat(light.direction.y),
      lz = simd::splat(light.direction.z);
      att = simd::splat(1.0f);
    } else {
      const vf vx = light.position.x - x, vy = light.position.y - y, vz = light.position.z - z;
      const vf d2 = vx * vx + vy * vy + vz * vz;
      const vf r = simd::rsqrt(d2);
      const vf d = d2 * r;
      const vf inv = simd::select(d2 > 0.0f, r, simd::splat(0.0f));  // a light at the vertex: L = 0
      lx = vx * inv, ly = vy * inv, lz = vz * inv;
      const vf denom = kc + kl * d + kq * d2;
      att = simd::select(denom > 0.0f, 1.0f / denom, simd::splat(FLT_MAX));
    }

    vf spot = simd::splat(1.0f);
    if constexpr (kSpot) {
      const vf c = -(lx * light.spot_direction.x + ly * light.spot_direction.y +
                     lz * light.spot_direction.z);
      spot = simd::select(c >= cos_cutoff, simd::pow01(simd::max0(c), light.spot_exponent),
                          simd::splat(0.0f));
    }

    vf ex = simd::splat(0.0f), ey = simd::splat(0.0f), ez = simd::splat(1.0f);
    if constexpr (kLocalViewer) {
      const vf e2 = x * x + y * y + z * z;
      const vf inv = simd::select(e2 > 0.0f, simd::rsqrt(e2), simd::splat(0.0f));
      ex = -x * inv, ey = -y * inv, ez = -z * inv;
    }

    const vf n_dot_l = nx * lx + ny * ly + nz * lz;
    vf base;
    if constexpr (kLecture) {
      // Phong: the light reflected about n against the direction to the viewer.
      const vf two = 2.0f * n_dot_l;
      const vf rx = two * nx - lx, ry = two * ny - ly, rz = two * nz - lz;
      base = rx * ex + ry * ey + rz * ez;
    } else {
      // Blinn: n against the half vector.
      const vf hx = lx + ex, hy = ly + ey, hz = lz + ez;
      const vf h2 = hx * hx + hy * hy + hz * hz;
      const vf inv = simd::select(h2 > 0.0f, simd::rsqrt(h2), simd::splat(0.0f));
      base = (nx * hx + ny * hy + nz * hz) * inv;
    }
    const auto lit = n_dot_l > 0.0f;  // f_i: no highlight on the unlit side
    const vf specular =
        simd::select(lit, simd::pow01(simd::max0(base), shininess), simd::splat(0.0f));
    const vf diffuse = simd::max0(n_dot_l);

    const vf k = att * spot;
    const vf ka = kLecture ? simd::splat(1.0f) : k;
    const vf kd = k * diffuse;
    const vf ks = k * specular;
    const auto add = [i](float* out, vf v) { simd::store(out + i, simd::load(out + i) + v); };
    add(o.ar, ka * light.ambient.r);
    add(o.ag, ka * light.ambient.g);
    add(o.ab, ka * light.ambient.b);
    add(o.dr, kd * light.diffuse.r);
    add(o.dg, kd * light.diffuse.g);
    add(o.db, kd * light.diffuse.b);
    add(o.sr, ks * light.specular.r);
    add(o.sg, ks * light.specular.g);
    add(o.sb, ks * light.specular.b);
  }
}

template <bool kLocalViewer, bool kLecture>
__attribute__((always_inline)) inline void light_pass_for(const EyeLight& light, float shininess,
                                                          const VertexBlock& b, float sign,
                                                          LightSumsBlock& o) {
  if (light.directional) {
    if (light.spot) {
      light_pass<true, true, kLocalViewer, kLecture>(light, shininess, b, sign, o);
    } else {
      light_pass<true, false, kLocalViewer, kLecture>(light, shininess, b, sign, o);
    }
  } else if (light.spot) {
    light_pass<false, true, kLocalViewer, kLecture>(light, shininess, b, sign, o);
  } else {
    light_pass<false, false, kLocalViewer, kLecture>(light, shininess, b, sign, o);
  }
}

}  // namespace

__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void light_sums_block(
    const LightingContext& ctx, float shininess, const VertexBlock& block, float normal_sign,
    LightSumsBlock& out) {
  const size_t count = block.count < kLightBlock ? block.count : kLightBlock;
  const size_t n = padded_to_lanes(count);
  const VertexBlock b{block.px, block.py, block.pz, block.nx, block.ny, block.nz, n};
  for (size_t i = 0; i < n; ++i) {
    out.ar[i] = out.ag[i] = out.ab[i] = 0.0f;
    out.dr[i] = out.dg[i] = out.db[i] = 0.0f;
    out.sr[i] = out.sg[i] = out.sb[i] = 0.0f;
  }
  const bool local = ctx.model.local_viewer;
  const bool lecture = ctx.model.model == LightingModel::lecture;
  for (const EyeLight& light : ctx.lights) {
    if (local) {
      if (lecture) {
        light_pass_for<true, true>(light, shininess, b, normal_sign, out);
      } else {
        light_pass_for<true, false>(light, shininess, b, normal_sign, out);
      }
    } else if (lecture) {
      light_pass_for<false, true>(light, shininess, b, normal_sign, out);
    } else {
      light_pass_for<false, false>(light, shininess, b, normal_sign, out);
    }
  }
}

}  // namespace lightcast
