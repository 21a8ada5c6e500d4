// Serial stages stop when the request's task group is cancelled (issue 11: the deadline cancels
// the request's tbb::task_group_context; a loop that never looks would pin its worker). Each
// stage whose loops a client sizes (file loading, normals, tessellation, function surfaces,
// index lists) runs as a task of a cancelled group and must throw lightcast::Cancelled, which
// the loaders let through rather than report as a broken file. Two are also cancelled from
// another thread 50 ms into a run of seconds and must stop well within a second: bounded, not a
// measure of speed.
#include <gtest/gtest.h>
#include <tbb/task_group.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "core/cancellation.h"
#include "core/mesh_indices.h"
#include "core/normals.h"
#include "core/primitives.h"
#include "io/model.h"

namespace lightcast {
namespace {

using namespace std::chrono_literals;

struct Outcome {
  bool cancelled = false;     // `work` threw Cancelled
  bool finished = false;      // it returned
  std::string other;          // it threw something else
  double after_cancel = 0.0;  // seconds from the cancellation to the end of the group
};

void run(const std::function<void()>& work, Outcome& out) {
  try {
    work();
    out.finished = true;
  } catch (const Cancelled&) {
    out.cancelled = true;
  } catch (const std::exception& e) {
    out.other = e.what();
  }
}

// `work` as a task of a group that is cancelled as the task starts: its first poll must throw.
Outcome run_cancelled(const std::function<void()>& work) {
  tbb::task_group_context context;
  tbb::task_group group(context);
  Outcome out;
  group.run_and_wait([&] {
    context.cancel_group_execution();
    run(work, out);
  });
  return out;
}

// `work` as a task of a group that another thread cancels `delay` after the task started.
Outcome run_cancelled_after(const std::function<void()>& work,
                            std::chrono::milliseconds delay = 50ms) {
  tbb::task_group_context context;
  tbb::task_group group(context);
  std::atomic<bool> started{false};
  std::chrono::steady_clock::time_point cancelled_at;
  std::thread canceller([&] {
    while (!started.load()) std::this_thread::yield();
    std::this_thread::sleep_for(delay);
    cancelled_at = std::chrono::steady_clock::now();
    context.cancel_group_execution();
  });
  Outcome out;
  const tbb::task_group_status status = group.run_and_wait([&] {
    started = true;
    run(work, out);
  });
  const auto end = std::chrono::steady_clock::now();
  canceller.join();
  EXPECT_EQ(status, tbb::canceled);
  out.after_cancel = std::chrono::duration<double>(end - cancelled_at).count();
  return out;
}

#define EXPECT_CANCELLED(outcome)                                                 \
  do {                                                                            \
    const Outcome o_ = (outcome);                                                 \
    EXPECT_TRUE(o_.cancelled) << "finished: " << o_.finished << ", " << o_.other; \
  } while (false)

// ---------------------------------------------------------------------------------------------
// Inputs big enough for many polls (4096 steps each).

std::string obj_text(uint32_t quads_per_side) {  // a grid: (n + 1)^2 vertices, 2 n^2 triangles
  std::string s;
  const uint32_t n = quads_per_side, row = n + 1;
  for (uint32_t j = 0; j <= n; ++j)
    for (uint32_t i = 0; i <= n; ++i)
      s += "v " + std::to_string(i) + " " + std::to_string(j) + " " + std::to_string((i * j) % 7) +
           "\n";
  for (uint32_t j = 0; j < n; ++j)
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t a = j * row + i + 1, b = a + 1, c = a + row + 1, d = a + row;
      s += "f " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(c) + " " +
           std::to_string(d) + "\n";
    }
  return s;
}

template <class T>
void put(std::string& out, T value) {
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  out.append(b, sizeof(T));
}

Mesh grid_mesh(int n) {
  return tessellate(Plane{glm::vec2(1.0f), glm::ivec2(n, n)});
}

// ---------------------------------------------------------------------------------------------

TEST(SerialCancellation, ModelFileLoadersStopAndLetCancelledThrough) {
  const std::string obj = obj_text(200);
  EXPECT_CANCELLED(run_cancelled([&] { io::load_obj(obj, io::LoadOptions{}); }));

  std::string ply_ascii =
      "ply\nformat ascii 1.0\nelement vertex 100000\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  for (int i = 0; i < 100000; ++i) ply_ascii += "1 2 3\n";
  ply_ascii += "3 0 1 2\n";
  EXPECT_CANCELLED(run_cancelled([&] { io::load_ply(ply_ascii, io::LoadOptions{}); }));
  std::string ply_binary =
      "ply\nformat binary_little_endian 1.0\nelement vertex 100000\n"
      "property float x\nproperty float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  ply_binary.append(size_t{12} * 100000, '\0');
  put(ply_binary, uint8_t(3));
  for (int32_t i : {0, 1, 2}) put(ply_binary, i);
  EXPECT_CANCELLED(run_cancelled([&] { io::load_ply(ply_binary, io::LoadOptions{}); }));

  std::string stl(80, ' ');
  put(stl, uint32_t(100000));
  for (int t = 0; t < 100000; ++t) {
    for (int k = 0; k < 12; ++k) put(stl, float(k + t));
    put(stl, uint16_t(0));
  }
  io::LoadOptions smooth;
  smooth.mode = NormalsMode::smooth;
  EXPECT_CANCELLED(run_cancelled([&] { io::load_stl(stl, smooth); }));
  std::string stl_ascii = "solid x\n";
  for (int t = 0; t < 20000; ++t)
    stl_ascii +=
        "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
        "endloop\nendfacet\n";
  stl_ascii += "endsolid x\n";
  EXPECT_CANCELLED(run_cancelled([&] { io::load_stl(stl_ascii, smooth); }));

  std::string gltf =
      R"({"asset":{"version":"2.0"},"extras":")" + std::string(100000, 'x') + R"("})";
  EXPECT_CANCELLED(run_cancelled([&] { io::load_gltf(gltf, false, io::LoadOptions{}); }));
}

TEST(SerialCancellation, NormalsStopInEveryMode) {
  const Mesh mesh = grid_mesh(300);  // 180,000 triangles
  NormalsOptions o;
  o.mode = NormalsMode::smooth;
  for (NormalWeighting w :
       {NormalWeighting::uniform, NormalWeighting::area, NormalWeighting::angle}) {
    o.weighting = w;
    EXPECT_CANCELLED(run_cancelled([&] { build_normals(mesh, o); }));
  }
  o.crease_angle = 30.0f;
  EXPECT_CANCELLED(run_cancelled([&] { build_normals(mesh, o); }));
  o.crease_angle.reset();
  o.smoothing_groups = std::vector<uint32_t>(mesh.triangle_count(), 1u);
  EXPECT_CANCELLED(run_cancelled([&] { build_normals(mesh, o); }));
  o.smoothing_groups.reset();
  o.mode = NormalsMode::faceted;
  EXPECT_CANCELLED(run_cancelled([&] { build_normals(mesh, o); }));
  // A busy vertex: the pole of a sphere of 10^5 segments.
  const Mesh sphere = tessellate(Sphere{1.0f, 100000, 2});
  NormalsOptions crease;
  crease.mode = NormalsMode::smooth;
  crease.crease_angle = 30.0f;
  EXPECT_CANCELLED(run_cancelled([&] { detail::build_normals(sphere, crease, 0); }));
  EXPECT_CANCELLED(run_cancelled([&] { triangle_indices(sphere); }));
}

TEST(SerialCancellation, TessellationStops) {
  EXPECT_CANCELLED(run_cancelled([] { tessellate(Sphere{1.0f, 1000, 500}); }));
  EXPECT_CANCELLED(run_cancelled([] { tessellate(Torus{1.0f, 0.25f, 1000, 500}); }));
  EXPECT_CANCELLED(run_cancelled([] { tessellate(Cylinder{1.0f, 1.0f, 100000, true}); }));
  EXPECT_CANCELLED(run_cancelled([] { tessellate(Cone{1.0f, 1.0f, 100000, true}); }));
  EXPECT_CANCELLED(run_cancelled([] { tessellate(Plane{glm::vec2(1.0f), glm::ivec2(500)}); }));
  FunctionSurface f;
  f.z = "sin(x) * cos(y)";
  f.resolution = glm::ivec2(100000, 1);  // one long row: one task of the parallel loop
  EXPECT_CANCELLED(run_cancelled([&] { tessellate(f); }));
}

TEST(SerialCancellation, ALongNormalsComputationStopsWithinASecondOfTheCancel) {
  // Crease normals over 3M triangles take seconds; cancelled 50 ms in.
  const Mesh sphere = tessellate(Sphere{1.0f, 1500, 1000});
  NormalsOptions o;
  o.mode = NormalsMode::smooth;
  o.weighting = NormalWeighting::angle;
  o.crease_angle = 30.0f;
  const Outcome out = run_cancelled_after([&] { build_normals(sphere, o); });
  EXPECT_CANCELLED(out);
  std::printf("normals stopped %.3f s after the cancel\n", out.after_cancel);
  EXPECT_LT(out.after_cancel, 1.0);
}

TEST(SerialCancellation, ALongFunctionSurfaceRowStopsWithinASecondOfTheCancel) {
  // Two rows of 3 * 10^6 samples: two tasks of the parallel loop, each of seconds, which the
  // loop's own cancellation cannot stop once they run. Cancelled 0.5 s in, when they do (the
  // grid's coordinates take the first ~0.1 s).
  FunctionSurface f;
  f.z = "sin(x) * cos(y) + sin(2 * x) * cos(3 * y) + sqrt(abs(x * y)) + exp(-x * x) * cos(x)";
  f.resolution = glm::ivec2(3000000, 1);
  const Outcome out = run_cancelled_after([&] { tessellate(f); }, 500ms);
  EXPECT_CANCELLED(out);
  std::printf("function surface stopped %.3f s after the cancel\n", out.after_cancel);
  EXPECT_LT(out.after_cancel, 1.0);
}

TEST(SerialCancellation, ALongObjLoadStopsWithinASecondOfTheCancel) {
  // 8 * 10^6 vertices (64 MB): tinyobjloader's parse of them takes seconds, and only its
  // callbacks can stop it. Cancelled 0.2 s in, once the statement scan is done.
  std::string obj;
  obj.reserve(size_t{8} * 8000000);
  for (int i = 0; i < 8000000; ++i) obj += "v 1 2 3\n";
  const Outcome out = run_cancelled_after([&] { io::load_obj(obj, io::LoadOptions{}); }, 200ms);
  EXPECT_CANCELLED(out);
  std::printf("OBJ load stopped %.3f s after the cancel\n", out.after_cancel);
  EXPECT_LT(out.after_cancel, 1.0);
}

}  // namespace
}  // namespace lightcast
