// Tessellation cost of the largest primitives a request is likely to ask for.
#include <benchmark/benchmark.h>

#include "core/primitives.h"

namespace {

void BM_Sphere(benchmark::State& state) {
  const lightcast::Sphere sphere{
      .radius = 1.0f, .segments = int(state.range(0)), .rings = int(state.range(1))};
  size_t triangles = 0;
  for (auto _ : state) {
    lightcast::Mesh mesh = lightcast::tessellate(sphere);
    triangles = mesh.triangle_count();
    benchmark::DoNotOptimize(mesh.positions.data());
  }
  state.counters["triangles"] = double(triangles);
  state.SetItemsProcessed(int64_t(state.iterations() * triangles));
}
BENCHMARK(BM_Sphere)->Args({64, 32})->Args({1024, 512})->Unit(benchmark::kMillisecond);

void BM_FunctionSurface(benchmark::State& state) {
  const int n = int(state.range(0));
  const lightcast::FunctionSurface surface{.z = "sin(x)*cos(y)", .resolution = {n, n}};
  size_t vertices = 0;
  for (auto _ : state) {
    lightcast::Mesh mesh = lightcast::tessellate(surface);
    vertices = mesh.vertex_count();
    benchmark::DoNotOptimize(mesh.positions.data());
  }
  state.counters["vertices"] = double(vertices);
  // 5 evaluations of f per vertex (value and central differences).
  state.SetItemsProcessed(int64_t(state.iterations() * vertices));
}
// Parallel (TBB): real time is the latency, CPU time is the work of all threads together.
BENCHMARK(BM_FunctionSurface)
    ->Arg(128)
    ->Arg(1024)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
