// Renders a scene: Embree finds what every camera ray sees, the OpenGL lighting equation colours
// it.
#pragma once

#include "core/embree_device.h"
#include "core/image.h"
#include "core/render_passes.h"
#include "core/scene.h"
#include "core/stage_times.h"
#include "core/visibility.h"

namespace lightcast {

// Where the time went (milliseconds, wall clock; trace and shade are summed over threads).
struct RenderStats {
  double vertex_ms = 0;  // normals, eye space, per-vertex lighting
  double setup_ms = 0;   // facing, clip coordinates
  double build_ms = 0;   // Embree BVH
  double trace_ms = 0;   // primary rays, summed over threads
  double shade_ms = 0;   // interpolation / per-sample lighting, summed over threads
  double total_ms = 0;   // wall clock of render()
  size_t rays = 0;
  size_t instanced = 0;  // objects traced as instances of an object-space BVH (core/object_bvh.h)
  // The same time as pipeline stages (normals, bvh, trace, shade), each wall clock: what
  // Server-Timing and --stats report, and where a cache says it was used.
  StageTimes stages;
};

// How the renderer builds and traces. The defaults are what every request gets; the others are
// for bench/render_bench, to measure the choices on the product's own code path.
struct RenderOptions {
  BvhOptions bvh;
  int packet_width = 0;    // rays per Embree packet: 16, 8 or 4; 0 = native_packet_width()
  bool pair_quads = true;  // neighbouring triangles given to Embree as one quad
  // Objects traced as instances of an object-space BVH where they can be (core/object_bvh.h);
  // false: every object's triangles in eye space (benchmarks compare the two).
  bool object_bvh = true;
  // How object-space BVHs are built: for reuse (the store keeps them for every later camera),
  // so their geometry gets Embree's SAH build, whose trees trace ~20% faster than the Morton
  // builder's (bench/render_bench --embree=1) for ~60 ms more on 1M triangles.
  BvhOptions object_bvh_build{RTC_BUILD_QUALITY_LOW, RTC_BUILD_QUALITY_MEDIUM, true};
};

// The image of `scene` (its image.region, or the whole frame). Runs on the calling thread's TBB
// arena; the result does not depend on the number of threads. Throws SceneError for geometry
// that cannot be built. `reuse` (core/visibility.h): shade a cached trace of this frame instead
// of tracing (when it fits the scene's frame and meshes; else it traces), or keep the trace.
// `passes` (core/render_passes.h): fills the planes its `wanted` asks for from the same hits
// as the colour (the frame's hits are then kept for the length of the call).
Image render(const Scene& scene, RenderStats* stats = nullptr, const RenderOptions& options = {},
             VisibilityReuse* reuse = nullptr, PassImages* passes = nullptr);

}  // namespace lightcast
