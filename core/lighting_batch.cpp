// The vectorised form of light_sums() (lighting.cpp). Each light is one pass over the block with
// its kind fixed at compile time, so the loop body has no per-light branches and GCC vectorises it;
// powf and sqrtf become glibc's libmvec vector calls (this file is built with -ffast-math, see
// core/CMakeLists.txt; inputs are finite because the parser rejects non-finite numbers, and the
// zero-length cases are handled by selects, not by relying on inf/NaN: fast-math assumes neither).
#include "core/lighting_batch.h"

#include <cfloat>
#include <cmath>

namespace lightcast {
namespace {

template <bool kDirectional, bool kSpot, bool kLocalViewer, bool kLecture>
__attribute__((always_inline)) inline void light_pass(const EyeLight& light, float shininess,
                                                      const VertexBlock& b, float sign,
                                                      LightSumsBlock& o) {
  const float lpx = light.position.x, lpy = light.position.y, lpz = light.position.z;
  const float ldx = light.direction.x, ldy = light.direction.y, ldz = light.direction.z;
  const float sdx = light.spot_direction.x, sdy = light.spot_direction.y,
              sdz = light.spot_direction.z;
  const float cos_cutoff = light.spot_cos_cutoff, spot_exponent = light.spot_exponent;
  const float kc = light.attenuation.constant, kl = light.attenuation.linear,
              kq = light.attenuation.quadratic;
  const float ar = light.ambient.r, ag = light.ambient.g, ab = light.ambient.b;
  const float dr = light.diffuse.r, dg = light.diffuse.g, db = light.diffuse.b;
  const float sr = light.specular.r, sg = light.specular.g, sb = light.specular.b;

  const size_t count = b.count;
  const float* __restrict px = b.px;
  const float* __restrict py = b.py;
  const float* __restrict pz = b.pz;
  const float* __restrict nxs = b.nx;
  const float* __restrict nys = b.ny;
  const float* __restrict nzs = b.nz;
  float* __restrict oar = o.ar;
  float* __restrict oag = o.ag;
  float* __restrict oab = o.ab;
  float* __restrict odr = o.dr;
  float* __restrict odg = o.dg;
  float* __restrict odb = o.db;
  float* __restrict osr = o.sr;
  float* __restrict osg = o.sg;
  float* __restrict osb = o.sb;

  // Fixed groups of kLightLanes: every vertex goes through the same vector code whatever its
  // position in the block (no scalar epilogue), so a result never depends on how vertices or
  // pixels were grouped -- images stay identical for any region or thread count.
  for (size_t base = 0; base < count; base += kLightLanes) {
#pragma omp simd
  for (size_t i = base; i < base + kLightLanes; ++i) {
    const float x = px[i], y = py[i], z = pz[i];
    const float nx = sign * nxs[i], ny = sign * nys[i], nz = sign * nzs[i];

    float lx, ly, lz, att;
    if constexpr (kDirectional) {
      lx = ldx, ly = ldy, lz = ldz;
      att = 1.0f;
    } else {
      const float vx = lpx - x, vy = lpy - y, vz = lpz - z;
      const float d2 = vx * vx + vy * vy + vz * vz;
      const float d = std::sqrt(d2);
      const float inv = d2 > 0.0f ? 1.0f / d : 0.0f;
      lx = vx * inv, ly = vy * inv, lz = vz * inv;
      const float denom = kc + kl * d + kq * d2;
      att = denom > 0.0f ? 1.0f / denom : FLT_MAX;
    }

    float spot = 1.0f;
    if constexpr (kSpot) {
      const float c = -(lx * sdx + ly * sdy + lz * sdz);
      spot = c >= cos_cutoff ? std::pow(c > 0.0f ? c : 0.0f, spot_exponent) : 0.0f;
    }

    float ex = 0.0f, ey = 0.0f, ez = 1.0f;
    if constexpr (kLocalViewer) {
      const float e2 = x * x + y * y + z * z;
      const float inv = e2 > 0.0f ? 1.0f / std::sqrt(e2) : 0.0f;
      ex = -x * inv, ey = -y * inv, ez = -z * inv;
    }

    const float n_dot_l = nx * lx + ny * ly + nz * lz;
    float base;
    if constexpr (kLecture) {
      // Phong: the light reflected about n against the direction to the viewer.
      const float two = 2.0f * n_dot_l;
      const float rx = two * nx - lx, ry = two * ny - ly, rz = two * nz - lz;
      base = rx * ex + ry * ey + rz * ez;
    } else {
      // Blinn: n against the half vector.
      const float hx = lx + ex, hy = ly + ey, hz = lz + ez;
      const float h2 = hx * hx + hy * hy + hz * hz;
      const float inv = h2 > 0.0f ? 1.0f / std::sqrt(h2) : 0.0f;
      base = (nx * hx + ny * hy + nz * hz) * inv;
    }
    base = base > 0.0f ? base : 0.0f;
    const float specular = n_dot_l > 0.0f ? std::pow(base, shininess) : 0.0f;
    const float diffuse = n_dot_l > 0.0f ? n_dot_l : 0.0f;

    const float k = att * spot;
    const float ka = kLecture ? 1.0f : k;
    const float kd = k * diffuse;
    const float ks = k * specular;
    oar[i] += ka * ar;
    oag[i] += ka * ag;
    oab[i] += ka * ab;
    odr[i] += kd * dr;
    odg[i] += kd * dg;
    odb[i] += kd * db;
    osr[i] += ks * sr;
    osg[i] += ks * sg;
    osb[i] += ks * sb;
  }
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
