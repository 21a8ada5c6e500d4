// Where a request's time went, stage by stage, and whether a stage's result came from a cache:
// filled along the pipeline (api/requests.cpp, render(), shade_vertices()), read by the server's
// Server-Timing header (server/server_timing.h) and the CLI's --stats. Plain data, no HTTP.
#pragma once

#include <array>
#include <chrono>
#include <cstddef>

namespace lightcast {

// In the order a request runs them. Not every caller runs every stage: the server has no
// `write` (its answer is sent after the header that reports the times), the CLI no `queue`.
enum class Stage {
  read,     // the request's bytes: the scene file and parts (CLI), the body arriving (server)
  queue,    // waiting for a worker (server)
  parse,    // JSON to a validated scene, parts attached, its cost checked
  load,     // model files to meshes
  normals,  // the shaded meshes: tessellation, faceting or splitting, normals
  bvh,      // what Embree is given (facing, clip coordinates, quads) and its BVH
  trace,    // camera rays
  shade,    // lighting: eye space and per-vertex colours, and per-sample shading of a render
  encode,   // the answer's bytes: image file or JSON
  write,    // the answer written out (CLI)
  total,    // the whole: from the first stage to the last, and what no stage names
};
inline constexpr size_t kStageCount = static_cast<size_t>(Stage::total) + 1;

// The name the Server-Timing header and --stats give a stage (a token: letters only).
constexpr const char* stage_name(Stage stage) {
  constexpr const char* kNames[kStageCount] = {"read",    "queue", "parse", "load",
                                               "normals", "bvh",   "trace", "shade",
                                               "encode",  "write", "total"};
  return kNames[static_cast<size_t>(stage)];
}

// What a stage made of a cache: none (no cache for it, or none consulted), its result found
// (hit) or made and kept (miss).
enum class CacheUse { none, hit, miss };

struct StageTime {
  bool ran = false;  // stages that did not run are left out of every report
  double ms = 0;     // wall clock
  CacheUse cache = CacheUse::none;
};

struct StageTimes {
  std::array<StageTime, kStageCount> stages;

  StageTime& operator[](Stage s) { return stages[static_cast<size_t>(s)]; }
  const StageTime& operator[](Stage s) const { return stages[static_cast<size_t>(s)]; }

  // A stage may run in parts (once per object, or split between callers): the parts add up.
  void add(Stage s, double ms) {
    StageTime& t = (*this)[s];
    t.ran = true;
    t.ms += ms;
  }
  // What `other` recorded, added in; a cache outcome it has replaces none.
  void add(const StageTimes& other) {
    for (size_t i = 0; i < kStageCount; ++i) {
      const StageTime& o = other.stages[i];
      if (!o.ran) continue;
      stages[i].ran = true;
      stages[i].ms += o.ms;
      if (o.cache != CacheUse::none) stages[i].cache = o.cache;
    }
  }
};

// Adds the wall time from its construction to its destruction to `stage` of `times` (null:
// nothing), also when the stage throws: a cancelled request still says where its time went.
class StageClock {
 public:
  StageClock(StageTimes* times, Stage stage)
      : times_(times), stage_(stage), start_(std::chrono::steady_clock::now()) {}
  ~StageClock() {
    if (times_)
      times_->add(stage_, std::chrono::duration<double, std::milli>(
                              std::chrono::steady_clock::now() - start_)
                              .count());
  }
  StageClock(const StageClock&) = delete;
  StageClock& operator=(const StageClock&) = delete;

  // Ends the stage it times and starts timing `stage`.
  void next(Stage stage) {
    const auto now = std::chrono::steady_clock::now();
    if (times_)
      times_->add(stage_, std::chrono::duration<double, std::milli>(now - start_).count());
    stage_ = stage;
    start_ = now;
  }

 private:
  StageTimes* times_;
  Stage stage_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace lightcast
