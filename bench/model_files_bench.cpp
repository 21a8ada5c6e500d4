// Loading model files, one thread. Targets (issue 6): the glmark2-data bunny OBJ (34,835
// vertices, 69,666 triangles) under 30 ms; a 1,000,000-triangle binary PLY under 200 ms.
// "Load" is io::load_* (file bytes -> the meshes to shade); "stage" is the request's whole
// attach_parts + load_files (what the server adds to a request with that file as a part).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "api/file_parts.h"
#include "api/load_files.h"
#include "api/scene_parser.h"
#include "io/model.h"

namespace lightcast {
namespace {

const std::string& bunny() {
  static const std::string text = [] {
    std::ifstream in("/usr/share/glmark2/models/bunny.obj", std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }();
  return text;
}

// A binary little-endian PLY of a 1000 x 500 quad grid as triangles: 501,501 vertices
// (x, y, z float), 1,000,000 faces (uchar count, int indices): 19.0 MB.
const std::string& grid_ply() {
  static const std::string bytes = [] {
    const uint32_t nx = 1000, ny = 500;
    const size_t vertices = size_t(nx + 1) * (ny + 1), faces = 2 * size_t(nx) * ny;
    std::string out =
        "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(vertices) +
        "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
        std::to_string(faces) + "\nproperty list uchar int vertex_indices\nend_header\n";
    const auto put = [&](const void* p, size_t n) { out.append(static_cast<const char*>(p), n); };
    for (uint32_t j = 0; j <= ny; ++j) {
      for (uint32_t i = 0; i <= nx; ++i) {
        const float p[3] = {i * 0.01f, j * 0.01f, 0.05f * std::sin(7 * i * 0.01f)};
        put(p, 12);
      }
    }
    for (uint32_t j = 0; j < ny; ++j) {
      for (uint32_t i = 0; i < nx; ++i) {
        const int32_t a = int32_t(j * (nx + 1) + i), b = a + 1, c = a + int32_t(nx) + 2,
                      d = a + int32_t(nx) + 1;
        const uint8_t three = 3;
        const int32_t t1[3] = {a, b, c}, t2[3] = {a, c, d};
        put(&three, 1), put(t1, 12), put(&three, 1), put(t2, 12);
      }
    }
    return out;
  }();
  return bytes;
}

void BM_LoadBunnyObj(benchmark::State& state) {
  if (bunny().empty()) {
    state.SkipWithError("/usr/share/glmark2/models/bunny.obj missing (glmark2-data)");
    return;
  }
  for (auto _ : state) {
    io::Model m = io::load_obj(bunny(), io::LoadOptions{});
    benchmark::DoNotOptimize(m.pieces.data());
  }
  state.counters["MB/s"] = benchmark::Counter(double(bunny().size()) / 1e6,
                                              benchmark::Counter::kIsIterationInvariantRate);
}

void BM_LoadBinaryPly1M(benchmark::State& state) {
  for (auto _ : state) {
    io::Model m = io::load_ply(grid_ply(), io::LoadOptions{});
    benchmark::DoNotOptimize(m.pieces.data());
  }
  state.counters["MB/s"] = benchmark::Counter(double(grid_ply().size()) / 1e6,
                                              benchmark::Counter::kIsIterationInvariantRate);
}

// The whole stage on a parsed scene: attach the part (a copy of its bytes), load, expand.
void stage(benchmark::State& state, const char* format, const std::string& bytes) {
  const std::string body =
      std::string(R"({"objects":[{"name":"m","file":{"format":")") + format + R"(","part":"m"}}]})";
  const api::FileParts parts = {{"m", bytes}};
  auto parsed = api::parse_scene(body, api::Limits{});
  const Scene parsed_scene = std::get<Scene>(parsed);
  for (auto _ : state) {
    state.PauseTiming();
    Scene scene = parsed_scene;
    state.ResumeTiming();
    if (api::attach_parts(scene, parts) || api::load_files(scene, api::Limits{})) {
      state.SkipWithError("the file did not load");
      return;
    }
    benchmark::DoNotOptimize(scene.objects.data());
  }
}

void BM_StageBunnyObj(benchmark::State& state) {
  stage(state, "obj", bunny());
}
void BM_StageBinaryPly1M(benchmark::State& state) {
  stage(state, "ply", grid_ply());
}

BENCHMARK(BM_LoadBunnyObj)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StageBunnyObj)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LoadBinaryPly1M)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StageBinaryPly1M)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lightcast

BENCHMARK_MAIN();
