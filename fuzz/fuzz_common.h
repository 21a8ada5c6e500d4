// What the fuzz targets share: the small limits they run under, and the checks that turn what
// must never happen (a 500, a loader's result that breaks its contract) into an abort, which
// libFuzzer reports like a crash.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "api/requests.h"
#include "api/limits.h"
#include "io/model.h"

namespace lightcast::fuzz {

inline std::string_view as_text(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

[[noreturn]] inline void fail(const std::string& what) {
  std::fprintf(stderr, "lightcast fuzz: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

// Small enough that every input runs in milliseconds: a 64x64 image, 10k triangles, 8 lights.
inline api::Limits small_limits() {
  api::Limits l;
  l.max_lights = 8;
  l.max_width = 64;
  l.max_height = 64;
  l.max_pixels = 64 * 64;
  l.max_samples = 4;
  l.max_vertices = 30000;
  l.max_triangles = 10000;
  l.max_objects = 64;
  l.max_request_memory = size_t{256} << 20;
  return l;
}

// What load_files would give a file of a request with those limits.
inline io::LoadOptions small_load_options(size_t size) {
  io::LoadOptions o;
  // The mode decides how an OBJ's corners are keyed; vary it with the input.
  constexpr NormalsMode kModes[] = {NormalsMode::automatic, NormalsMode::given, NormalsMode::smooth,
                                    NormalsMode::faceted, NormalsMode::analytic};
  o.mode = kModes[size % 5];
  o.object_smoothing_groups = (size / 5) % 2 == 1;
  o.max_vertices = 30000;
  o.max_triangles = 10000;
  o.max_memory = size_t{64} << 20;
  o.max_pieces = 64;
  return o;
}

// LIGHTCAST_FUZZ_VERBOSE=1: every answer's status (and error) on stderr, to see what the seeds
// reach (e.g. with the replay binaries, on a corpus).
inline bool verbose() {
  static const bool v = std::getenv("LIGHTCAST_FUZZ_VERBOSE") != nullptr;
  return v;
}

// An answer of the request path: any 5xx is a bug (no deadline runs here, so not even 504).
inline void check_answer(const api::Answer& a, const char* what) {
  if (verbose())
    std::fprintf(stderr, "  %s: %d %.200s\n", what, a.status, a.ok() ? "" : a.body.c_str());
  if (a.status >= 500 || a.status < 200)
    fail(std::string(what) + ": status " + std::to_string(a.status) + " " + a.body + " (" +
         a.internal_detail + ")");
  if (a.status == 200 && a.body.empty()) fail(std::string(what) + ": 200 with an empty body");
}

inline void check_error(const api::ApiError& e, const char* what) {
  if (e.status >= 500 || e.status < 400)
    fail(std::string(what) + ": status " + std::to_string(e.status) + " " + e.code + ": " +
         e.message);
}

inline bool finite(const std::vector<float>& v) {
  for (float x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

// A loader's result against its contract (io/model.h): within the limits, every array the size
// its vertices and triangles make it, every index in range, every number finite.
inline void check_model(const io::Model& m, const io::LoadOptions& o) {
  if (m.vertices > o.max_vertices) fail("more vertices than max_vertices");
  if (m.triangles > o.max_triangles) fail("more triangles than max_triangles");
  if (m.pieces.size() > o.max_pieces) fail("more pieces than max_pieces");
  size_t triangles = 0;
  for (const io::ModelPiece& p : m.pieces) {
    const Mesh& mesh = p.mesh.mesh;
    const size_t n = mesh.vertex_count();
    if (mesh.positions.size() % 3 != 0) fail("positions not a multiple of 3");
    if (!mesh.normals.empty() && mesh.normals.size() != mesh.positions.size())
      fail("normals not one per vertex");
    if (!mesh.colors.empty() && mesh.colors.size() != 4 * n) fail("colors not RGBA per vertex");
    if (mesh.indices.size() % 3 != 0) fail("indices not a multiple of 3");
    if (mesh.indices.empty() && n % 3 != 0) fail("a triangle list of a partial triangle");
    for (uint32_t i : mesh.indices)
      if (i >= n) fail("index " + std::to_string(i) + " out of " + std::to_string(n));
    if (!finite(mesh.positions) || !finite(mesh.normals) || !finite(mesh.colors))
      fail("a non-finite number");
    if (p.mesh.file_vertex.size() != n) fail("file_vertex not one per vertex");
    const size_t t = mesh.triangle_count();
    if (!p.mesh.smoothing_groups.empty() && p.mesh.smoothing_groups.size() != t)
      fail("smoothing groups not one per triangle");
    if (!p.file_triangle.empty() && p.file_triangle.size() != t)
      fail("file_triangle not one per triangle");
    for (uint32_t ft : p.file_triangle)
      if (ft >= m.triangles) fail("file_triangle out of range");
    triangles += t;
  }
  if (triangles != m.triangles) fail("the pieces' triangles are not Model::triangles");
  if (!m.lights.empty() && m.lights.size() > 1024) fail("too many lights");
}

// Runs a loader; a FileError is the answer to a bad file, anything else a bug.
template <class Load>
void load_and_check(Load&& load, const io::LoadOptions& options) {
  io::Model model;
  try {
    model = load();
  } catch (const io::FileError& e) {
    if (std::string_view(e.what()).empty()) fail("a FileError without a message");
    return;
  }
  check_model(model, options);
}

}  // namespace lightcast::fuzz
