// The per-vertex answer's encoding (api::vertex_colors_json) for one object of 500,000 vertices
// whose vertex set changed (a crease split, so the full answer carries positions, normals,
// indices and source_vertex): today's full base64-f32 answer against the colours alone as
// base64-unorm8, what a relighting client asks for (issue 13). The objects are lit once; each
// iteration writes the answer. Counters: the answer's bytes and its gzip level 1 size (what the
// server sends to a client that accepts gzip). The *_Request rows are the whole in-process
// request (parse, normals, lighting, answer) for the same scene. *_Glb: the same lit object as
// the baked-lighting glTF binary (api/glb_answer.h).
//   build/release/bench/vertex_answer_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <zlib.h>

#include <cmath>
#include <string>
#include <variant>
#include <vector>

#include "api/base64.h"
#include "api/glb_answer.h"
#include "api/requests.h"
#include "api/vertex_colors_answer.h"
#include "core/vertex_colors.h"

namespace {

using namespace lightcast;

constexpr int kColumns = 1000, kRows = 500;  // 500,000 vertices, 997,002 triangles

// A gently curved grid as base64 buffers; crease_angle makes normals a split mode (nothing is
// split at 60 degrees here, but the answer is the one of a changed vertex set).
std::string scene_body(const std::string& vertex_output) {
  std::vector<float> p;
  std::vector<uint32_t> idx;
  p.reserve(3 * kColumns * kRows);
  for (int y = 0; y < kRows; ++y)
    for (int x = 0; x < kColumns; ++x)
      p.insert(p.end(), {x * 0.002f - 1.0f, y * 0.002f - 0.5f,
                         0.1f * std::sin(x * 0.01f) * std::cos(y * 0.013f)});
  for (int y = 0; y + 1 < kRows; ++y)
    for (int x = 0; x + 1 < kColumns; ++x) {
      const uint32_t i = uint32_t(y * kColumns + x), n = kColumns;
      idx.insert(idx.end(), {i, i + 1, i + n, i + 1, i + n + 1, i + n});
    }
  return R"({"lights":[{"type":"point","position":[2,2,4]},{"diffuse":[0.3,0.4,0.5]}],)"
         R"("vertex_output":)" +
         vertex_output +
         R"(,"objects":[{"name":"grid","normals":{"crease_angle":60},)"
         R"("material":{"diffuse":[0.8,0.5,0.2],"specular":[1,1,1],"shininess":30},)"
         R"("mesh":{"positions_b64":")" +
         api::base64_encode(p.data(), p.size() * 4) + R"(","indices_b64":")" +
         api::base64_encode(idx.data(), idx.size() * 4) + "\"}}]}";
}

const char kFull[] = R"({"encoding":"base64-f32"})";
const char kColours[] = R"({"encoding":"base64-unorm8","fields":["colors"]})";

const Scene& scene() {
  static const Scene s = [] {
    auto parsed = api::prepare_scene(scene_body(kFull), api::FileParts{}, api::Limits{});
    return std::get<Scene>(std::move(parsed));
  }();
  return s;
}

const std::vector<ObjectVertexColors>& lit() {
  static const std::vector<ObjectVertexColors> objects = shade_vertices(scene());
  return objects;
}

size_t gzip1_bytes(const std::string& s) {
  uLongf size = compressBound(uLong(s.size()));
  std::vector<Bytef> out(size);
  compress2(out.data(), &size, reinterpret_cast<const Bytef*>(s.data()), uLong(s.size()), 1);
  return size_t(size);  // zlib's wrapper is gzip's size within a few bytes
}

void encode(benchmark::State& state, VertexEncoding encoding, VertexFields fields) {
  const auto& objects = lit();
  if (objects.empty() || objects[0].mesh->vertex_count() != size_t(kColumns) * kRows ||
      !objects[0].mesh->vertex_set_changed) {
    state.SkipWithError("the scene is not the 500k-vertex changed vertex set it should be");
    return;
  }
  std::string answer;
  for (auto _ : state) {
    answer = api::vertex_colors_json(objects, encoding, false, fields);
    benchmark::DoNotOptimize(answer.data());
  }
  state.counters["answer_bytes"] = double(answer.size());
  state.counters["gzip1_bytes"] = double(gzip1_bytes(answer));
}

VertexFields colours_only() {
  VertexFields f;
  f.add(VertexField::colors);
  return f;
}

void BM_Encode500k_F32_Full(benchmark::State& state) {
  encode(state, VertexEncoding::base64_f32, VertexFields::all());
}
void BM_Encode500k_F32_Colors(benchmark::State& state) {
  encode(state, VertexEncoding::base64_f32, colours_only());
}
void BM_Encode500k_Unorm8_Colors(benchmark::State& state) {
  encode(state, VertexEncoding::base64_unorm8, colours_only());
}
void BM_Encode500k_Json_Full(benchmark::State& state) {
  encode(state, VertexEncoding::json, VertexFields::all());
}

void BM_Encode500k_Glb(benchmark::State& state) {
  const auto& objects = lit();
  std::string answer;
  for (auto _ : state) {
    answer = api::vertex_colors_glb(scene(), objects);
    benchmark::DoNotOptimize(answer.data());
  }
  state.counters["answer_bytes"] = double(answer.size());
  state.counters["gzip1_bytes"] = double(gzip1_bytes(answer));
}

void request(benchmark::State& state, const char* vertex_output) {
  const std::string body = scene_body(vertex_output);
  size_t bytes = 0;
  for (auto _ : state) {
    const api::Answer a = api::vertex_colors_request(body, api::Limits{});
    if (!a.ok()) state.SkipWithError(a.body.c_str());
    bytes = a.body.size();
  }
  state.counters["answer_bytes"] = double(bytes);
}
void BM_Request500k_F32_Full(benchmark::State& state) {
  request(state, kFull);
}
void BM_Request500k_Unorm8_Colors(benchmark::State& state) {
  request(state, kColours);
}

BENCHMARK(BM_Encode500k_F32_Full)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Encode500k_F32_Colors)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Encode500k_Unorm8_Colors)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Encode500k_Json_Full)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Encode500k_Glb)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Request500k_F32_Full)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Request500k_Unorm8_Colors)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
