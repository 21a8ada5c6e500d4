// The renderer: per-vertex lighting once, an Embree BVH over the eye-space triangles, then image
// tiles in parallel: camera rays in packets, and each hit shaded flat, Gouraud or Phong.
#include "core/render.h"

#include <tbb/blocked_range2d.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/camera.h"
#include "core/cancellation.h"
#include "core/embree_device.h"
#include "core/lighting.h"
#include "core/lighting_batch.h"
#include "core/memory.h"
#include "core/object_bvh.h"
#include "core/render_objects.h"
#include "core/render_phong.h"
#include "core/sample_pattern.h"
#include "core/visibility.h"

namespace lightcast {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

constexpr int kTile = kRenderTile;

// The object's own shading, else the scene's.
Shading shading_of(const Scene& scene, const Object& object) {
  return object.shading.value_or(scene.shading);
}

using Hit = SampleHit;
static_assert(kMissedObject == RTC_INVALID_GEOMETRY_ID);

// The camera: a window position (GL window coordinates of the full frame, y up) to an eye-space
// ray from the near plane to the far plane, which is how GL's near/far clipping sees it.
struct RayMaker {
  RayMaker(const glm::mat4& inverse, float w, float h) : inv(inverse), width(w), height(h) {
    // glm's mat4 * vec4 is (m0 x + m1 y) + (m2 z + m3 w): the second half is constant on the
    // near (z = -1) and far (z = 1) planes.
    for (int k = 0; k < 4; ++k) {
      near_zw[k] = inv[2][k] * -1.0f + inv[3][k] * 1.0f;
      far_zw[k] = inv[2][k] * 1.0f + inv[3][k] * 1.0f;
    }
  }

  // The rays of N samples at window positions (wx, wy) into the packet. The same operations in
  // the same order as org = unproject(x, y, -1), dir = unproject(x, y, 1) - org with glm, lane by
  // lane in plain arrays so that the compiler vectorises it: the same rays, several at a time.
  // Sets tfar (1: the far plane) and returns whether every lane's ray is one Embree accepts.
  template <int N, class Ray>
  bool make(const float* wx, const float* wy, Ray& ray) const {
    bool usable = true;
    for (int l = 0; l < N; ++l) {
      const float x = 2.0f * wx[l] / width - 1.0f, y = 2.0f * wy[l] / height - 1.0f;
      float a[4], b[4];
      for (int k = 0; k < 4; ++k) {
        const float xy = inv[0][k] * x + inv[1][k] * y;
        a[k] = xy + near_zw[k];
        b[k] = xy + far_zw[k];
      }
      const float ox = a[0] / a[3], oy = a[1] / a[3], oz = a[2] / a[3];
      ray.org_x[l] = ox, ray.org_y[l] = oy, ray.org_z[l] = oz;
      ray.dir_x[l] = b[0] / b[3] - ox, ray.dir_y[l] = b[1] / b[3] - oy,
      ray.dir_z[l] = b[2] / b[3] - oz;
      ray.tfar[l] = 1.0f;
      usable &= embree_accepts(ray, l);
    }
    return usable;
  }

  // Lane l again for the rare rays the plain form above cannot give Embree: a far plane at float
  // infinity or beyond (far / near around 1e8 and more, or GL's infinite perspective matrix: the
  // far point's w rounds to 0 or below, so the far point is infinite) or coordinates beyond
  // Embree's range (1.8e19). The same segment from the near point A = a / a.w towards the far
  // point B = b / b.w, written without dividing by b.w: A + t (b.xyz - A b.w) for t in
  // [0, 1 / b.w], no far limit where b.w <= 0, the direction scaled by a power of two into range.
  // Returns false where no such ray exists (a non-finite near point): the lane sees nothing.
  template <class Ray>
  bool remake(float wxl, float wyl, Ray& ray, int l) const {
    const double x = 2.0 * wxl / width - 1.0, y = 2.0 * wyl / height - 1.0;
    double a[4], b[4];
    for (int k = 0; k < 4; ++k) {
      const double xy = double(inv[0][k]) * x + double(inv[1][k]) * y;
      a[k] = xy - double(inv[2][k]) + double(inv[3][k]);
      b[k] = xy + double(inv[2][k]) + double(inv[3][k]);
    }
    if (!(a[3] != 0.0)) return false;
    const glm::dvec3 org(a[0] / a[3], a[1] / a[3], a[2] / a[3]);
    glm::dvec3 dir = glm::dvec3(b[0], b[1], b[2]) - org * b[3];
    double tfar = b[3] > 0.0 ? 1.0 / b[3] : std::numeric_limits<double>::infinity();
    const double largest = std::max({std::abs(dir.x), std::abs(dir.y), std::abs(dir.z)});
    if (!std::isfinite(largest) || largest == 0.0) return false;
    const double scale = std::ldexp(1.0, -std::ilogb(largest));  // dir's largest to [1, 2)
    dir *= scale;
    tfar /= scale;
    ray.org_x[l] = float(org.x), ray.org_y[l] = float(org.y), ray.org_z[l] = float(org.z);
    ray.dir_x[l] = float(dir.x), ray.dir_y[l] = float(dir.y), ray.dir_z[l] = float(dir.z);
    ray.tfar[l] = tfar < 3.0e38 ? float(tfar) : std::numeric_limits<float>::infinity();
    return embree_accepts(ray, l);
  }

  // Embree's own check of a ray (its debug builds assert it: Debian's libembree3 aborts the
  // process on a ray outside it): finite coordinates within 1.844e18, tfar not NaN.
  template <class Ray>
  static bool embree_accepts(const Ray& ray, int l) {
    constexpr float kLarge = 1.844e18f;
    const auto in = [](float v) { return std::abs(v) <= kLarge; };  // false for NaN too
    // & rather than &&: no branches, so that make()'s loop over the lanes stays vectorisable.
    return in(ray.org_x[l]) & in(ray.org_y[l]) & in(ray.org_z[l]) & in(ray.dir_x[l]) &
           in(ray.dir_y[l]) & in(ray.dir_z[l]) & (ray.tfar[l] >= 0.0f);
  }

  glm::mat4 inv;
  float width, height;
  float near_zw[4], far_zw[4];
};

// Barycentrics of the window position q (NDC) in the triangle's window-space projection: the
// affine, scan-line interpolation. Falls back to `fallback` where the triangle is not in front of
// the eye (w <= 0) or degenerate in window space.
glm::vec3 screen_barycentrics(const RenderObject& ro, const uint32_t* v, glm::vec2 q,
                              glm::vec3 fallback) {
  const glm::vec3 c0 = ro.clip_xyw[v[0]], c1 = ro.clip_xyw[v[1]], c2 = ro.clip_xyw[v[2]];
  if (!(c0.z > 0.0f && c1.z > 0.0f && c2.z > 0.0f)) return fallback;
  const glm::vec2 a(c0.x / c0.z, c0.y / c0.z), b(c1.x / c1.z, c1.y / c1.z),
      c(c2.x / c2.z, c2.y / c2.z);
  const auto cross2 = [](glm::vec2 p, glm::vec2 r) { return p.x * r.y - p.y * r.x; };
  const float area = cross2(b - a, c - a);
  if (area == 0.0f) return fallback;
  const float l1 = cross2(q - a, c - a) / area;
  const float l2 = cross2(b - a, q - a) / area;
  return glm::vec3(1.0f - l1 - l2, l1, l2);
}

template <class T>
T lerp3(const T& a, const T& b, const T& c, glm::vec3 w) {
  return a * w.x + b * w.y + c * w.z;
}

template <class Floats>
glm::vec3 vec3_at(const Floats& a, uint32_t i) {
  return glm::vec3(a[3 * i], a[3 * i + 1], a[3 * i + 2]);
}
template <class Floats>
Color color_at(const Floats& a, uint32_t i) {
  return Color(a[4 * i], a[4 * i + 1], a[4 * i + 2], a[4 * i + 3]);
}

// Packet shapes (width x height pixels) for the packet sizes Embree runs natively.
template <int N>
struct PacketShape;
template <>
struct PacketShape<16> {
  using RayHit = RTCRayHit16;
  static constexpr int w = 4, h = 4;
  static void intersect(const int* valid, RTCScene s, RTCIntersectContext* c, RayHit* r) {
    rtcIntersect16(valid, s, c, r);
  }
};
template <>
struct PacketShape<8> {
  using RayHit = RTCRayHit8;
  static constexpr int w = 4, h = 2;
  static void intersect(const int* valid, RTCScene s, RTCIntersectContext* c, RayHit* r) {
    rtcIntersect8(valid, s, c, r);
  }
};
template <>
struct PacketShape<4> {
  using RayHit = RTCRayHit4;
  static constexpr int w = 2, h = 2;
  static void intersect(const int* valid, RTCScene s, RTCIntersectContext* c, RayHit* r) {
    rtcIntersect4(valid, s, c, r);
  }
};

class Renderer {
 public:
  // bvh null: shade the hits of `cached` (a Visibility of this frame) instead of tracing.
  // `keep`: trace into `keep`'s frame-wide hits (sized here) rather than per-tile buffers.
  Renderer(const Scene& scene, const std::vector<RenderObject>& objects, RTCScene bvh,
           const LightingContext& ctx, int packet_width, const Visibility* cached = nullptr,
           Visibility* keep = nullptr)
      : packet_(packet_width ? packet_width : native_packet_width()),
        cached_(cached),
        keep_(keep),
        scene_(scene),
        objects_(objects),
        bvh_(bvh),
        ctx_(ctx),
        rays_(glm::inverse(projection_matrix(
                  scene.camera, static_cast<float>(scene.image.width) / scene.image.height)),
              static_cast<float>(scene.image.width), static_cast<float>(scene.image.height)) {
    offsets_ = sample_offsets(scene.image.samples);
    for (const RenderObject& ro : objects) any_phong_ = any_phong_ || ro.shading == Shading::phong;
    region_ = scene.image.region.value_or(Region{0, 0, scene.image.width, scene.image.height});
  }

  // The frame's visibility record: its size, and its hits' storage when this render keeps them.
  static void size_visibility(const Scene& scene, Visibility& v) {
    const Region region =
        scene.image.region.value_or(Region{0, 0, scene.image.width, scene.image.height});
    v.width = scene.image.width;
    v.height = scene.image.height;
    v.samples = static_cast<int>(sample_offsets(scene.image.samples).size());
    v.region = region;
    v.tiles_x = (region.x1 - region.x0 + kTile - 1) / kTile;
    v.tiles_y = (region.y1 - region.y0 + kTile - 1) / kTile;
  }

  Image run(RenderStats* stats) {
    Image image;
    image.width = region_.x1 - region_.x0;
    image.height = region_.y1 - region_.y0;
    // Faulted in with one system call: first-touching a fresh 1080p frame page by page costs
    // a large part of the frame (bench/render_bench).
    reserve_prefaulted(image.rgba, 4 * static_cast<size_t>(image.width) * image.height);
    image.rgba.resize(4 * static_cast<size_t>(image.width) * image.height);
    const int packet = packet_;
    if (keep_) {
      size_visibility(scene_, *keep_);
      const size_t slots = size_t(keep_->tiles_x) * keep_->tiles_y * keep_->slots_per_tile();
      // Written tile by tile like the per-tile buffers (slots outside the image never are).
      reserve_prefaulted(keep_->hits, slots);
      keep_->hits.resize(slots);
    }
    tbb::enumerable_thread_specific<TileBuffers> tile_buffers;
    tbb::parallel_for(
        tbb::blocked_range2d<int>(0, (image.height + kTile - 1) / kTile, 1, 0,
                                  (image.width + kTile - 1) / kTile, 1),
        [&](const tbb::blocked_range2d<int>& r) {
          // Per thread, kept across tiles: no allocation per tile (contents are reset per tile,
          // so results do not depend on which thread ran which tile).
          TileBuffers& buffers = tile_buffers.local();
          for (int ty = r.rows().begin(); ty != r.rows().end(); ++ty)
            for (int tx = r.cols().begin(); tx != r.cols().end(); ++tx) {
              if (cached_) {
                shade_cached_tile(image, tx, ty, buffers);
                continue;
              }
              switch (packet) {
                case 16:
                  tile<16>(image, tx, ty, buffers);
                  break;
                case 8:
                  tile<8>(image, tx, ty, buffers);
                  break;
                default:
                  tile<4>(image, tx, ty, buffers);
                  break;
              }
            }
        },
        tbb::simple_partitioner());
    throw_if_cancelled();
    if (stats) {
      stats->trace_ms = trace_ns_.load() * 1e-6;
      stats->shade_ms = shade_ns_.load() * 1e-6;
      stats->rays = cached_ ? 0 : static_cast<size_t>(image.width) * image.height * offsets_.size();
    }
    return image;
  }

 private:
  struct TileBuffers {
    std::vector<Hit> hits;
    std::vector<Color> colors;
    PhongSamples phong;
  };

  // Tile (tx, ty) of the output image: trace every sample, shade, resolve.
  template <int N>
  void tile(Image& image, int tx, int ty, TileBuffers& buf) {
    using Shape = PacketShape<N>;
    const auto t0 = Clock::now();
    const int x0 = tx * kTile, y0 = ty * kTile;
    const int w = std::min(kTile, image.width - x0), h = std::min(kTile, image.height - y0);
    const int samples = static_cast<int>(offsets_.size());
    // Not cleared: the trace below writes every slot of the tile's w x h pixels, hit or miss,
    // and nothing else is read (clearing the whole buffer per tile cost more than the writes).
    const size_t tile_slots = static_cast<size_t>(kTile) * kTile * samples;
    Hit* hits;
    if (keep_) {
      hits = keep_->hits.data() + (size_t(ty) * keep_->tiles_x + tx) * tile_slots;
    } else {
      buf.hits.resize(tile_slots);
      hits = buf.hits.data();
    }
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) typename Shape::RayHit rh;
    alignas(64) int valid[N];
    alignas(64) float wx[N], wy[N];
    // What Embree does not write back stays as set here for the whole tile.
    for (int lane = 0; lane < N; ++lane) {
      rh.ray.tnear[lane] = 0.0f;
      rh.ray.time[lane] = 0.0f;
      rh.ray.mask[lane] = 0xFFFFFFFFu;
      rh.ray.id[lane] = 0;
      rh.ray.flags[lane] = 0;
    }
    for (int s = 0; s < samples; ++s) {
      const glm::vec2 off = offsets_[s];
      for (int py = 0; py < h; py += Shape::h)
        for (int px = 0; px < w; px += Shape::w) {
          for (int lane = 0; lane < N; ++lane) {
            const int lx = px + lane % Shape::w, ly = py + lane / Shape::w;
            valid[lane] = lx < w && ly < h ? -1 : 0;
            // Full-frame GL window coordinates of the sample (y up from the bottom row).
            wx[lane] = static_cast<float>(region_.x0 + x0 + lx) + off.x;
            wy[lane] = static_cast<float>(scene_.image.height - (region_.y0 + y0 + ly) - 1) +
                       (1.0f - off.y);
            rh.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
          }
          if (!rays_.make<N>(wx, wy, rh.ray)) {
            for (int lane = 0; lane < N; ++lane)
              if (valid[lane] && !RayMaker::embree_accepts(rh.ray, lane) &&
                  !rays_.remake(wx[lane], wy[lane], rh.ray, lane)) {
                // No ray: the sample sees the background. The lane is not traced, so its slot
                // (inside the tile: the lane was valid) is written here.
                valid[lane] = 0;
                const int lx = px + lane % Shape::w, ly = py + lane / Shape::w;
                hits[(static_cast<size_t>(ly) * kTile + lx) * samples + s].object =
                    RTC_INVALID_GEOMETRY_ID;
              }
          }
          Shape::intersect(valid, bvh_, &context, &rh);
          for (int lane = 0; lane < N; ++lane) {
            if (!valid[lane]) continue;
            const int lx = px + lane % Shape::w, ly = py + lane / Shape::w;
            Hit& hit = hits[(static_cast<size_t>(ly) * kTile + lx) * samples + s];
            // An instance's id is the object's; the geometry's inside it is 0.
            const uint32_t inst = rh.hit.instID[0][lane];
            const uint32_t g = inst != RTC_INVALID_GEOMETRY_ID ? inst : rh.hit.geomID[lane];
            hit.object = g;
            if (g == RTC_INVALID_GEOMETRY_ID) continue;
            const RenderObject& ro = objects_[g];
            const uint32_t prim = rh.hit.primID[lane];
            const MeshHit m = ro.instanced ? ro.instanced->hit(prim, rh.hit.u[lane], rh.hit.v[lane])
                                           : ro.hit(prim, rh.hit.u[lane], rh.hit.v[lane]);
            hit = Hit{g, m.triangle, {m.v[0], m.v[1], m.v[2]}, m.weights};
          }
        }
    }
    const auto t1 = Clock::now();
    shade_tile(image, x0, y0, w, h, hits, tile_slots, buf);
    trace_ns_ += std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count();
    shade_ns_ += std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t1).count();
  }

  // Tile (tx, ty) from the cached visibility's hits: shading only.
  void shade_cached_tile(Image& image, int tx, int ty, TileBuffers& buf) {
    const auto t0 = Clock::now();
    const int x0 = tx * kTile, y0 = ty * kTile;
    const int w = std::min(kTile, image.width - x0), h = std::min(kTile, image.height - y0);
    const size_t tile_slots = cached_->slots_per_tile();
    shade_tile(image, x0, y0, w, h,
               cached_->hits.data() + (size_t(ty) * cached_->tiles_x + tx) * tile_slots, tile_slots,
               buf);
    shade_ns_ += std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count();
  }

  void shade_tile(Image& image, int x0, int y0, int w, int h, const Hit* hits, size_t slots,
                  TileBuffers& buf) {
    const int samples = static_cast<int>(offsets_.size());
    if (samples == 1 && !any_phong_) {
      shade_tile_single(image, x0, y0, w, h, hits);
      return;
    }
    buf.colors.assign(slots, scene_.image.background);
    buf.phong.reset(slots);
    for (int ly = 0; ly < h; ++ly)
      for (int lx = 0; lx < w; ++lx)
        for (int s = 0; s < samples; ++s) {
          const uint32_t slot = (static_cast<uint32_t>(ly) * kTile + lx) * samples + s;
          const Hit& hit = hits[slot];
          if (hit.object == RTC_INVALID_GEOMETRY_ID) continue;
          shade_sample(hit, slot, region_.x0 + x0 + lx, region_.y0 + y0 + ly, offsets_[s], buf);
        }
    buf.phong.shade(ctx_, objects_, buf.colors.data());
    // Resolve: box filter, alpha coverage-weighted, written unassociated.
    const float inv = 1.0f / samples;
    for (int ly = 0; ly < h; ++ly)
      for (int lx = 0; lx < w; ++lx) {
        glm::vec3 premultiplied(0.0f);
        float alpha = 0.0f;
        const size_t base = (static_cast<size_t>(ly) * kTile + lx) * samples;
        for (int s = 0; s < samples; ++s) {
          const Color& c = buf.colors[base + s];
          premultiplied += glm::vec3(c) * c.a;
          alpha += c.a;
        }
        float* out = image.pixel(x0 + lx, y0 + ly);
        // Unassociated colour: the alpha-weighted mean; where every sample has alpha 0 the colour
        // still counts (a transparent background keeps its RGB): the plain mean.
        // x / 1 is x: opaque pixels (the common case) skip the three divisions.
        glm::vec3 rgb = alpha == 1.0f ? premultiplied : premultiplied / alpha;
        if (!(alpha > 0.0f)) {
          rgb = glm::vec3(0.0f);
          for (int s = 0; s < samples; ++s) rgb += glm::vec3(buf.colors[base + s]);
          rgb *= inv;
        }
        out[0] = rgb.r, out[1] = rgb.g, out[2] = rgb.b, out[3] = alpha * inv;
      }
  }

  // One sample per pixel and no Phong object: each sample's colour straight into the image,
  // resolved as shade_tile() resolves one sample (the same arithmetic, so the same bits).
  void shade_tile_single(Image& image, int x0, int y0, int w, int h, const Hit* hits) const {
    const float inv = 1.0f / 1;
    for (int ly = 0; ly < h; ++ly) {
      float* out = image.pixel(x0, y0 + ly);
      for (int lx = 0; lx < w; ++lx, out += 4) {
        const Hit& hit = hits[static_cast<size_t>(ly) * kTile + lx];
        const Color c = hit.object == RTC_INVALID_GEOMETRY_ID
                            ? scene_.image.background
                            : vertex_shaded(objects_[hit.object], hit, region_.x0 + x0 + lx,
                                            region_.y0 + y0 + ly, offsets_[0]);
        const glm::vec3 premultiplied = glm::vec3(0.0f) + glm::vec3(c) * c.a;
        const float alpha = 0.0f + c.a;
        glm::vec3 rgb = alpha == 1.0f ? premultiplied : premultiplied / alpha;
        if (!(alpha > 0.0f)) rgb = (glm::vec3(0.0f) + glm::vec3(c)) * inv;
        out[0] = rgb.r, out[1] = rgb.g, out[2] = rgb.b, out[3] = alpha * inv;
      }
    }
  }

  // Which side a hit sees and its barycentric weights for shading (perspective-correct, or
  // window-space for screen interpolation).
  struct SampleSide {
    bool back;
    glm::vec3 bary;
  };
  SampleSide sample_side(const RenderObject& ro, const Hit& hit, int image_x, int image_y,
                         glm::vec2 off) const {
    // Which colour set: GL lights back faces with the back material only under two-sided lighting.
    const bool back = scene_.lighting.two_side && !ro.is_front(hit.triangle);
    glm::vec3 bary = hit.weights;
    if (ro.interpolation == Interpolation::screen && ro.shading != Shading::flat) {
      const float wx = image_x + off.x, wy = scene_.image.height - image_y - 1 + (1.0f - off.y);
      const glm::vec2 q(2.0f * wx / scene_.image.width - 1.0f,
                        2.0f * wy / scene_.image.height - 1.0f);
      bary = screen_barycentrics(ro, hit.v, q, bary);
    }
    return {back, bary};
  }

  // The colour of a flat or Gouraud sample: from the lit vertex colours.
  Color vertex_shaded(const RenderObject& ro, const Hit& hit, int image_x, int image_y,
                      glm::vec2 off) const {
    const ObjectVertexColors& lit = *ro.lit;
    const uint32_t* v = hit.v;
    const SampleSide side = sample_side(ro, hit, image_x, image_y, off);
    const bool back = side.back;
    const Buffer<float>& colors = back ? lit.back_colors : lit.colors;
    if (ro.shading == Shading::flat) {
      if (ro.object->flat_color == FlatColor::provoking)
        return color_at(colors, v[2]);  // GL's provoking vertex: the last
      return (color_at(colors, v[0]) + color_at(colors, v[1]) + color_at(colors, v[2])) / 3.0f;
    }
    if (scene_.lighting.separate_specular) {
      // GL's colour sum happens per fragment: the two colours are interpolated apart.
      const auto& pri = back ? lit.back_primary : lit.primary;
      const auto& sec = back ? lit.back_secondary : lit.secondary;
      return color_sum(
          {lerp3(color_at(pri, v[0]), color_at(pri, v[1]), color_at(pri, v[2]), side.bary),
           lerp3(vec3_at(sec, v[0]), vec3_at(sec, v[1]), vec3_at(sec, v[2]), side.bary)});
    }
    return lerp3(color_at(colors, v[0]), color_at(colors, v[1]), color_at(colors, v[2]), side.bary);
  }

  void shade_sample(const Hit& hit, uint32_t slot, int image_x, int image_y, glm::vec2 off,
                    TileBuffers& buf) {
    const RenderObject& ro = objects_[hit.object];
    if (ro.shading != Shading::phong) {
      buf.colors[slot] = vertex_shaded(ro, hit, image_x, image_y, off);
      return;
    }
    // Positions and normals are interpolated later, a block at a time (render_phong.h); the
    // back side's -n is applied by the batch (normal_sign). The mesh colour only matters where
    // color_material tracks it.
    const SampleSide side = sample_side(ro, hit, image_x, image_y, off);
    const uint32_t* v = hit.v;
    buf.phong.add(hit.object * 2 + (side.back ? 1 : 0), slot, v, side.bary);
    const auto& mc = ro.lit->mesh->colors;
    if (ro.object->color_material != ColorMaterial::none)
      buf.phong.set_vertex_color(mc.empty() ? Color(1.0f)
                                            : lerp3(color_at(mc, v[0]), color_at(mc, v[1]),
                                                    color_at(mc, v[2]), side.bary));
  }

  int packet_;
  const Visibility* cached_;
  Visibility* keep_;
  const Scene& scene_;
  const std::vector<RenderObject>& objects_;
  RTCScene bvh_;
  const LightingContext& ctx_;
  RayMaker rays_;
  std::vector<glm::vec2> offsets_;
  bool any_phong_ = false;
  Region region_;
  std::atomic<int64_t> trace_ns_{0}, shade_ns_{0};
};

// Tracing and per-sample shading alternate tile by tile on every thread, so neither has a wall
// time of its own: the tiles' wall time `wall_ms` is split between them in the proportion of
// their sums over threads.
void add_trace_and_shade(RenderStats& st, double wall_ms) {
  const double summed = st.trace_ms + st.shade_ms;
  const double trace_share = summed > 0 ? st.trace_ms / summed : 1.0;
  st.stages.add(Stage::trace, wall_ms * trace_share);
  st.stages.add(Stage::shade, wall_ms * (1.0 - trace_share));
}

}  // namespace

namespace {

// Whether `v` was traced for this frame and these shaded meshes (the caller's key says so; this
// is the check that a stale or mismatched entry cannot be shaded into garbage).
bool visibility_fits(const Visibility& v, const Scene& scene,
                     const std::vector<ObjectVertexColors>& lit) {
  Visibility frame;
  Renderer::size_visibility(scene, frame);
  if (v.width != frame.width || v.height != frame.height || v.samples != frame.samples ||
      v.region.x0 != frame.region.x0 || v.region.y0 != frame.region.y0 ||
      v.region.x1 != frame.region.x1 || v.region.y1 != frame.region.y1 ||
      v.tiles_x != frame.tiles_x || v.tiles_y != frame.tiles_y ||
      v.hits.size() != size_t(v.tiles_x) * v.tiles_y * v.slots_per_tile() ||
      v.objects.size() != lit.size())
    return false;
  for (size_t i = 0; i < lit.size(); ++i) {
    const Visibility::PerObject& o = v.objects[i];
    if (o.vertices != lit[i].mesh->vertex_count() || o.triangles != lit[i].mesh->triangle_count() ||
        o.front.size() != o.triangles || o.clip_xyw.size() != o.vertices)
      return false;
  }
  return true;
}

}  // namespace

Image render(const Scene& scene, RenderStats* stats, const RenderOptions& options,
             VisibilityReuse* reuse, PassImages* passes) {
  const auto start = Clock::now();
  RenderStats local;
  RenderStats& st = stats ? *stats : local;
  st.stages = {};  // this render's, as the other fields are

  auto t = Clock::now();
  // Phong shading lights every sample: its objects need eye-space vertices, not colours. A
  // frame shaded from cached visibility traces nothing: only Phong reads eye space there.
  const bool shade_cached = reuse && reuse->cached;
  // The passes read every object's eye-space positions and normals.
  const bool want_passes = passes && passes->wanted.any();
  std::vector<VertexOutputs> outputs(scene.objects.size());
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const bool phong = shading_of(scene, scene.objects[i]) == Shading::phong;
    outputs[i].colors = !phong;
    outputs[i].eye_positions = phong || !shade_cached || want_passes;
    outputs[i].eye_normals = phong || want_passes;
  }
  std::vector<ObjectVertexColors> lit = shade_vertices(scene, outputs, &st.stages);
  st.vertex_ms = ms_since(t);

  const LightingContext ctx =
      prepare_lighting(scene.lighting, scene.lights, view_matrix(scene.camera));
  std::vector<RenderObject> objects(scene.objects.size());
  for (size_t i = 0; i < objects.size(); ++i) {
    RenderObject& ro = objects[i];
    ro.object = &scene.objects[i];
    ro.lit = &lit[i];
    ro.shading = shading_of(scene, *ro.object);
    ro.interpolation = ro.object->interpolation.value_or(scene.interpolation);
  }

  if (reuse && reuse->cached && visibility_fits(*reuse->cached, scene, lit)) {
    // What was traced for this camera and geometry: no BVH, no ray. Shading reads the facing
    // and clip coordinates the trace computed.
    t = Clock::now();
    for (size_t i = 0; i < objects.size(); ++i) {
      objects[i].front = reuse->cached->objects[i].front;
      objects[i].clip_xyw = reuse->cached->objects[i].clip_xyw;
    }
    st.setup_ms = ms_since(t);
    Renderer renderer(scene, objects, nullptr, ctx, options.packet_width, reuse->cached.get());
    t = Clock::now();
    Image image = renderer.run(&st);
    if (want_passes) fill_passes(scene, objects, *reuse->cached, *passes);
    st.stages.add(Stage::shade, ms_since(t));
    // No ray traced: the stage is there to say where its result came from.
    st.stages.add(Stage::trace, st.setup_ms);
    st.stages[Stage::trace].cache = CacheUse::hit;
    st.total_ms = ms_since(start);
    return image;
  }
  if (shade_cached) add_eye_space(scene, lit);  // it did not fit: traced after all

  t = Clock::now();
  const bool keep = reuse && reuse->keep;
  const glm::mat4 projection =
      projection_matrix(scene.camera, static_cast<float>(scene.image.width) / scene.image.height);
  const bool frustum_cull = frustum_cull_valid(projection);
  const glm::mat4 view = view_matrix(scene.camera);
  // Objects that can be traced as instances of their object-space BVH are, whether it comes
  // from the cache or is built here, so that every frame of a scene traces the same way.
  // (Whether a given one came from a cache is the caller's to say: api/stored_refs.h.)
  double object_bvh_ms = 0.0;
  for (size_t i = 0; i < objects.size(); ++i) {
    RenderObject& ro = objects[i];
    const Object& object = scene.objects[i];
    ro.model_view = view * object.model;
    if (!options.object_bvh || !instanceable(object, ro.model_view)) continue;
    std::shared_ptr<const ObjectBvh> b = object.bvh;
    if (!b || !b->built_with(options.object_bvh_build, options.pair_quads)) {
      const auto b0 = Clock::now();
      b = ObjectBvh::build(embree_device(), ro.lit->mesh, options.object_bvh_build,
                           options.pair_quads);
      object_bvh_ms += ms_since(b0);
    }
    if (b->traceable_under(ro.model_view)) {
      ro.instanced = std::move(b);
      ++st.instanced;
    }
  }
  for (RenderObject& ro : objects) {
    RenderNeeds needs;
    // Kept visibility serves later requests with two-sided lighting or screen interpolation
    // too, so it always has both (computing them changes no hit and no colour).
    needs.facing = scene.lighting.two_side || keep;  // which colour set a hit takes
    needs.clip = keep || (ro.interpolation == Interpolation::screen && ro.shading != Shading::flat);
    needs.pair_quads = options.pair_quads;
    needs.primitives = !ro.instanced;
    prepare_render_object(ro, projection, needs, frustum_cull && !ro.instanced);
  }
  st.setup_ms = ms_since(t) - object_bvh_ms;

  t = Clock::now();
  const EmbreeScene bvh = build_embree_scene(embree_device(), objects, options.bvh);
  st.build_ms = ms_since(t) + object_bvh_ms;
  st.stages.add(Stage::bvh, st.setup_ms + st.build_ms);

  // Passes are made from the frame's hits after the colour: traced into a frame-wide record as
  // a kept trace is (the same hits, the same colours).
  auto kept = keep || want_passes ? std::make_shared<Visibility>() : nullptr;
  Renderer renderer(scene, objects, bvh.get(), ctx, options.packet_width, nullptr, kept.get());
  t = Clock::now();
  Image image = renderer.run(&st);
  if (want_passes) fill_passes(scene, objects, *kept, *passes);
  add_trace_and_shade(st, ms_since(t));
  if (keep) {
    kept->objects.resize(objects.size());
    for (size_t i = 0; i < objects.size(); ++i) {
      Visibility::PerObject& o = kept->objects[i];
      o.vertices = lit[i].mesh->vertex_count();
      o.triangles = lit[i].mesh->triangle_count();
      o.front = std::move(objects[i].front);
      o.clip_xyw = std::move(objects[i].clip_xyw);
    }
    reuse->made = std::move(kept);
    st.stages[Stage::trace].cache = CacheUse::miss;  // traced, and kept for the next request
  }
  st.total_ms = ms_since(start);
  return image;
}

}  // namespace lightcast
