// Several views in one request against one request per view (issue 14 part 6): a 36-frame
// turntable of the 1,000,000-triangle wavy grid of bench_scene.h (given normals, 8 point lights,
// local viewer, Gouraud) at 512x512, every request a whole inline request (the mesh as base64)
// through lightcast-server's Service in this process (bench/local_server.h: 127.0.0.1, one
// worker, 2 render threads, no store), by a cpp-httplib keep-alive client:
//   one request   the scene with "turntable": {"frames": 36} (orbiting the camera's target about
//                 its up, +z), the answer multipart/mixed, 36 PNGs
//   36 requests   the same scene once per frame, its camera the frame's (the cameras /v1/validate
//                 answers for the turntable), one after the other
// Each figure is the wall time from the first request sent to the last answer received; the
// issue's target is one request <= 1/3 of the 36. Every part of the one answer is checked to be
// the bytes of its own request. Repetitions alternate the two; medians are printed.
//
//   views_bench [--reps=N] [--frames=36] [--size=512]
#include <httplib.h>

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "api/scene_dump.h"
#include "bench/bench_scene.h"
#include "bench/local_server.h"
#include "server/config.h"

namespace lightcast {
namespace {

using namespace bench;
using nlohmann::json;

struct Answer {
  std::string body, type, timing;
};

Answer post(httplib::Client& http, const std::string& path, const std::string& body) {
  auto r = http.Post(path.c_str(), body, "application/json");
  if (!r) throw std::runtime_error("request failed: " + httplib::to_string(r.error()));
  if (r->status != 200)
    throw std::runtime_error(path + ": " + std::to_string(r->status) + " " + r->body);
  return {r->body, r->get_header_value("Content-Type"), r->get_header_value("Server-Timing")};
}

// The bodies of our multipart/mixed answer (api/multipart_mixed.h's layout).
std::vector<std::string> parts_of(const Answer& a) {
  const std::string delimiter = "--" + a.type.substr(a.type.find("boundary=") + 9);
  std::vector<std::string> parts;
  size_t pos = a.body.find(delimiter);
  while (pos != std::string::npos && a.body.compare(pos + delimiter.size(), 2, "--") != 0) {
    const size_t start = a.body.find("\r\n\r\n", pos) + 4;
    const size_t next = a.body.find("\r\n" + delimiter, start);
    parts.push_back(a.body.substr(start, next - start));
    pos = next + 2;
  }
  return parts;
}

int run(int argc, char** argv) {
  const int reps = arg_int(argc, argv, "--reps", 3);
  const int frames = arg_int(argc, argv, "--frames", 36);
  const int size = arg_int(argc, argv, "--size", 512);
  Scene scene = make_scene(Shading::gouraud);
  scene.image.width = scene.image.height = size;
  const Mesh& mesh = bench::mesh_of(scene);
  std::printf(
      "views_bench: %d frames at %dx%d of %zu triangles on %zu vertices, %d point lights, "
      "Gouraud; %d reps\n",
      frames, size, size, mesh.triangle_count(), mesh.vertex_count(), kLights, reps);

  const std::vector<std::string> flags = {"--workers=1", "--render-threads=2", "--store-bytes=0",
                                          "--deadline-ms=600000", "--log-level=error"};
  server::ConfigResult parsed = server::parse_config(flags, {});
  if (!parsed.config) throw std::runtime_error("server flags: " + parsed.error);
  LocalServer server(*parsed.config);
  std::printf("lightcast-server in-process on 127.0.0.1:%d:", server.port);
  for (const std::string& f : flags) std::printf(" %s", f.c_str());
  std::printf("\n");
  httplib::Client http("127.0.0.1", server.port);
  http.set_keep_alive(true);
  http.set_tcp_nodelay(true);
  http.set_read_timeout(600);
  http.set_write_timeout(600);

  json turntable = json::parse(api::scene_json(scene));
  turntable["turntable"] = {{"frames", frames}};
  const std::string turntable_body = turntable.dump();
  // The frames' cameras as the server places them, each frame's request the scene with it.
  const json validated =
      json::parse(post(http, "/v1/validate", turntable_body).body)["scene"]["views"];
  if (int(validated.size()) != frames) throw std::runtime_error("validate: not every frame");
  std::vector<std::string> single_bodies;
  for (const json& view : validated) {
    json one = json::parse(api::scene_json(scene));
    one["camera"] = view["camera"];
    single_bodies.push_back(one.dump());
  }
  std::printf("request body %.1f MB each\n", turntable_body.size() / 1e6);

  Samples samples;
  std::string one_timing;
  for (int rep = 0; rep <= reps; ++rep) {  // rep 0 warms up
    const Stopwatch t1;
    const Answer views = post(http, "/v1/render", turntable_body);
    const double one_ms = t1.wall();
    const std::vector<std::string> parts = parts_of(views);
    const Stopwatch t2;
    std::vector<std::string> singles;
    for (const std::string& body : single_bodies)
      singles.push_back(post(http, "/v1/render", body).body);
    const double many_ms = t2.wall();
    if (parts.size() != singles.size()) throw std::runtime_error("not one part per frame");
    for (size_t k = 0; k < parts.size(); ++k)
      if (parts[k] != singles[k])
        throw std::runtime_error("frame " + std::to_string(k) + " differs from its request");
    if (rep == 0) continue;
    samples.record("one", one_ms);
    samples.record("many", many_ms);
    one_timing = views.timing;
  }
  const double one = samples.median("one"), many = samples.median("many");
  std::printf("  %-40s %10.1f ms  (%.1f ms a frame)\n", "one request, turntable", one,
              one / frames);
  std::printf("  %-40s %10.1f ms  (%.1f ms a frame)\n", "one request per frame", many,
              many / frames);
  std::printf("  ratio one / separate: %.3f (target <= 0.333): %s\n", one / many,
              one / many <= 1.0 / 3.0 ? "met" : "NOT met");
  std::printf("  Server-Timing of the last turntable request: %s\n", one_timing.c_str());
  std::printf("  every frame of the turntable answer is the bytes of its own request\n");
  return 0;
}

}  // namespace
}  // namespace lightcast

int main(int argc, char** argv) {
  try {
    return lightcast::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "views_bench: %s\n", e.what());
    return 1;
  }
}
