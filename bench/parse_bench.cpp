// Request parsing cost for a large mesh: 1,000,000 vertices (a 1000 x 1000 grid) and 1,996,002
// triangles, sent (a) as base64 buffers and (b) as JSON arrays, against nlohmann::json's DOM
// parse of (b) for comparison; plus the base64 codec alone on 16 MB.
//   build-*/bench/parse_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <charconv>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "api/base64.h"
#include "api/scene_parser.h"

namespace {

constexpr int kGrid = 1000;  // kGrid^2 vertices, 2 (kGrid-1)^2 triangles

struct GridMesh {
  std::vector<float> positions;
  std::vector<uint32_t> indices;
};

const GridMesh& grid() {
  static const GridMesh mesh = [] {
    GridMesh m;
    m.positions.reserve(size_t(kGrid) * kGrid * 3);
    for (int y = 0; y < kGrid; ++y) {
      for (int x = 0; x < kGrid; ++x) {
        // Not round numbers, so the JSON form has realistic 8-9 digit floats.
        m.positions.push_back(x * 0.0137f - 6.85f);
        m.positions.push_back(y * 0.0137f - 6.85f);
        m.positions.push_back(0.25f * float((x * 7 + y * 13) % 101) / 101.0f);
      }
    }
    for (uint32_t y = 0; y + 1 < kGrid; ++y) {
      for (uint32_t x = 0; x + 1 < kGrid; ++x) {
        const uint32_t i = y * kGrid + x;
        m.indices.insert(m.indices.end(), {i, i + 1, i + kGrid, i + 1, i + kGrid + 1, i + kGrid});
      }
    }
    return m;
  }();
  return mesh;
}

const std::string& base64_body() {
  static const std::string body = [] {
    const GridMesh& m = grid();
    std::string s = R"({"objects":[{"name":"grid","mesh":{"positions_b64":")";
    lightcast::api::base64_encode_append(m.positions.data(), m.positions.size() * 4, s);
    s += R"(","indices_b64":")";
    lightcast::api::base64_encode_append(m.indices.data(), m.indices.size() * 4, s);
    s += R"("}}]})";
    return s;
  }();
  return body;
}

const std::string& json_body() {
  static const std::string body = [] {
    const GridMesh& m = grid();
    std::string s = R"({"objects":[{"name":"grid","mesh":{"positions":[)";
    char buf[32];
    for (size_t i = 0; i < m.positions.size(); ++i) {
      if (i) s += ',';
      s.append(buf, std::to_chars(buf, buf + sizeof buf, m.positions[i]).ptr);
    }
    s += R"(],"indices":[)";
    for (size_t i = 0; i < m.indices.size(); ++i) {
      if (i) s += ',';
      s.append(buf, std::to_chars(buf, buf + sizeof buf, m.indices[i]).ptr);
    }
    s += R"(]}}]})";
    return s;
  }();
  return body;
}

// Warm: the thread's parser buffers already hold a body this size (the steady state of a worker).
// Cold: they are freed before each iteration, so every parse faults its buffers in anew.
void parse(benchmark::State& state, const std::string& body, bool cold) {
  const lightcast::api::Limits limits;
  (void)lightcast::api::parse_scene(body, limits);
  for (auto _ : state) {
    if (cold) {
      state.PauseTiming();
      lightcast::api::release_parser_buffers();
      state.ResumeTiming();
    }
    auto result = lightcast::api::parse_scene(body, limits);
    if (!std::holds_alternative<lightcast::Scene>(result)) {
      state.SkipWithError(std::get<lightcast::api::ApiError>(result).message.c_str());
      break;
    }
    benchmark::DoNotOptimize(result);
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(body.size()));
  state.counters["body_MB"] = double(body.size()) / 1e6;
}

void BM_ParseScene_Base64(benchmark::State& state) {
  parse(state, base64_body(), false);
}
void BM_ParseScene_Base64_Cold(benchmark::State& state) {
  parse(state, base64_body(), true);
}
// 71 MB: over the 64 MB a thread keeps by default, so cold; and warm with the retention raised.
void BM_ParseScene_JsonArrays(benchmark::State& state) {
  parse(state, json_body(), false);
}
void BM_ParseScene_JsonArrays_Retained(benchmark::State& state) {
  lightcast::api::set_parser_buffer_retention(size_t{128} << 20);
  parse(state, json_body(), false);
  lightcast::api::set_parser_buffer_retention(size_t{64} << 20);
  lightcast::api::release_parser_buffers();
}

void BM_Nlohmann_JsonArrays(benchmark::State& state) {
  const std::string& body = json_body();
  for (auto _ : state) {
    auto j = nlohmann::json::parse(body);
    benchmark::DoNotOptimize(j);
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(body.size()));
}

constexpr size_t k16MB = size_t{16} << 20;

const std::string& text_16mb() {
  static const std::string text = [] {
    std::vector<uint8_t> bytes(k16MB / 4 * 3);
    uint32_t x = 12345;
    for (auto& b : bytes) b = uint8_t((x = x * 1664525u + 1013904223u) >> 24);
    return lightcast::api::base64_encode(bytes.data(), bytes.size());
  }();
  return text;
}

void BM_Base64Decode_16MB(benchmark::State& state) {
  const std::string& text = text_16mb();
  std::vector<uint8_t> out(*lightcast::api::base64_decoded_size(text));  // allocated once
  for (auto _ : state) {
    auto error = lightcast::api::base64_decode(text, out.data());
    benchmark::DoNotOptimize(error);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(text.size()));
}

void BM_Base64Encode_12MB(benchmark::State& state) {
  std::vector<uint8_t> bytes(k16MB / 4 * 3, 0x5A);
  std::string out;
  for (auto _ : state) {
    out.clear();  // keeps the capacity: this measures the encoder, not page faults
    lightcast::api::base64_encode_append(bytes.data(), bytes.size(), out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(bytes.size()));
}

BENCHMARK(BM_ParseScene_Base64)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ParseScene_Base64_Cold)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ParseScene_JsonArrays)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ParseScene_JsonArrays_Retained)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Nlohmann_JsonArrays)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Base64Decode_16MB)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Base64Encode_12MB)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
