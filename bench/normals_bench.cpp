// build_normals on a 1,000,000-triangle grid (1000 x 500 quads, 501,501 shared vertices), one
// thread. The target: smooth uniform normals under 60 ms.
#include <benchmark/benchmark.h>

#include <cmath>

#include "core/normals.h"

namespace lightcast {
namespace {

// A wavy height field, so that neighbouring faces differ in direction (and area, and angles).
Mesh grid_mesh(uint32_t nx, uint32_t ny) {
  Mesh m;
  m.positions.reserve(3 * size_t{nx + 1} * (ny + 1));
  for (uint32_t j = 0; j <= ny; ++j) {
    for (uint32_t i = 0; i <= nx; ++i) {
      const float x = i * 0.01f, y = j * 0.01f;
      m.positions.insert(m.positions.end(), {x, y, 0.05f * std::sin(7 * x) * std::cos(5 * y)});
    }
  }
  m.indices.reserve(6 * size_t{nx} * ny);
  for (uint32_t j = 0; j < ny; ++j) {
    for (uint32_t i = 0; i < nx; ++i) {
      const uint32_t a = j * (nx + 1) + i, b = a + 1, c = a + nx + 2, d = a + nx + 1;
      m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
    }
  }
  return m;
}

const Mesh& grid() {
  static const Mesh mesh = grid_mesh(1000, 500);
  return mesh;
}

void run(benchmark::State& state, const NormalsOptions& options) {
  const Mesh& mesh = grid();
  for (auto _ : state) {
    ShadedMesh out = build_normals(mesh, options);
    benchmark::DoNotOptimize(out.normals.data());
  }
  state.counters["triangles"] = static_cast<double>(mesh.triangle_count());
  state.counters["out_vertices"] = static_cast<double>(build_normals(mesh, options).vertex_count());
}

NormalsOptions smooth(NormalWeighting weighting) {
  NormalsOptions o;
  o.mode = NormalsMode::smooth;
  o.weighting = weighting;
  return o;
}

void BM_SmoothUniform(benchmark::State& state) {
  run(state, smooth(NormalWeighting::uniform));
}
void BM_SmoothArea(benchmark::State& state) {
  run(state, smooth(NormalWeighting::area));
}
void BM_SmoothAngle(benchmark::State& state) {
  run(state, smooth(NormalWeighting::angle));
}

void BM_Crease30(benchmark::State& state) {
  NormalsOptions o = smooth(NormalWeighting::uniform);
  o.crease_angle = 30.0f;
  run(state, o);
}

// Every face in group 1 except every 7th in group 2: sharing tests on every pair, real splits.
void BM_SmoothingGroups(benchmark::State& state) {
  NormalsOptions o = smooth(NormalWeighting::uniform);
  std::vector<uint32_t> groups(grid().triangle_count(), 1);
  for (size_t t = 0; t < groups.size(); t += 7) groups[t] = 2;
  o.smoothing_groups = std::move(groups);
  run(state, o);
}

void BM_Faceted(benchmark::State& state) {
  NormalsOptions o;
  o.mode = NormalsMode::faceted;
  run(state, o);
}

BENCHMARK(BM_SmoothUniform)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SmoothArea)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SmoothAngle)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Crease30)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SmoothingGroups)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Faceted)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lightcast

BENCHMARK_MAIN();
