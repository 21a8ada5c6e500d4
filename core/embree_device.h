// The process's one Embree device (the only global state besides configuration), and owning
// handles for what is made on it.
#pragma once

#include <embree3/rtcore.h>

#include <utility>

namespace lightcast {

// Created on first use, thread-safe; lives until the process ends.
RTCDevice embree_device();

// The widest ray packet this CPU's Embree build runs natively: 16, 8, 4 or 1.
int native_packet_width();

// One reference to an Embree object, released when the handle goes: no release by hand on every
// path out (Embree objects are reference counted; a scene keeps its attached geometries).
template <class Handle, void (*Release)(Handle)>
class EmbreeHandle {
 public:
  EmbreeHandle() = default;
  explicit EmbreeHandle(Handle h) : h_(h) {}
  EmbreeHandle(EmbreeHandle&& o) noexcept : h_(std::exchange(o.h_, nullptr)) {}
  EmbreeHandle& operator=(EmbreeHandle&& o) noexcept {
    if (this != &o) {
      reset();
      h_ = std::exchange(o.h_, nullptr);
    }
    return *this;
  }
  EmbreeHandle(const EmbreeHandle&) = delete;
  EmbreeHandle& operator=(const EmbreeHandle&) = delete;
  ~EmbreeHandle() { reset(); }

  Handle get() const { return h_; }
  explicit operator bool() const { return h_ != nullptr; }
  void reset() {
    if (h_) Release(h_);
    h_ = nullptr;
  }

 private:
  Handle h_ = nullptr;
};

using EmbreeScene = EmbreeHandle<RTCScene, rtcReleaseScene>;
using EmbreeGeometry = EmbreeHandle<RTCGeometry, rtcReleaseGeometry>;

// How the BVH is built. The defaults are the renderer's; bench/render_bench compares the others.
// Embree 3 reads the geometry's quality only when the scene's is LOW: then it builds one BVH per
// geometry of that quality (Embree's default for a geometry: MEDIUM, an SAH build), and LOW for
// both takes the fast Morton builder.
struct BvhOptions {
  RTCBuildQuality scene_quality = RTC_BUILD_QUALITY_LOW;
  RTCBuildQuality geometry_quality = RTC_BUILD_QUALITY_LOW;
  // Watertight traversal and intersection: without it a ray through the exact shared edge of two
  // triangles can miss both (Render.NoCracksAlongSharedEdges).
  bool robust = true;
};

}  // namespace lightcast
