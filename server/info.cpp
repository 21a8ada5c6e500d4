#include "server/info.h"

#include <OpenImageIO/oiioversion.h>
#include <embree3/rtcore_config.h>
#include <httplib.h>
#include <muParserDef.h>
#include <simdjson.h>
#include <tbb/version.h>
#include <zlib.h>

#include <nlohmann/json.hpp>

#include "api/vertex_fields.h"
#include "core/embree_device.h"
#include "lightcast/version.h"

#define LIGHTCAST_STR2(x) #x
#define LIGHTCAST_STR(x) LIGHTCAST_STR2(x)

namespace lightcast::server {

std::string info_json(const ServerConfig& config) {
  using nlohmann::json;
  const auto& l = config.limits;
  json info = {
      {"name", "lightcast"},
      {"version", kVersion},
      {"api", "v1"},
      {"libraries",
       {{"embree", RTC_VERSION_STRING},
        {"openimageio", OIIO_VERSION_STRING},
        {"tbb", TBB_runtime_version()},
        {"simdjson", LIGHTCAST_STR(SIMDJSON_VERSION)},
        {"cpp-httplib", CPPHTTPLIB_VERSION},
        {"zlib", zlibVersion()},
        {"muparser", mu::ParserVersion}}},
      {"limits",
       {{"max_body_bytes", config.max_body_bytes},
        {"max_width", l.max_width},
        {"max_height", l.max_height},
        {"max_pixels", l.max_pixels},
        {"max_samples", l.max_samples},
        {"max_lights", l.max_lights},
        {"max_vertices", l.max_vertices},
        {"max_triangles", l.max_triangles},
        {"max_objects", l.max_objects},
        {"max_request_memory", l.max_request_memory},
        {"deadline_ms", config.deadline.count()}}},
      {"server",
       {{"workers", config.workers},
        {"render_threads", config.render_threads},
        {"queue", config.queue},
        {"drain_timeout_ms", config.drain_timeout.count()},
        {"keep_alive_timeout_s", config.keep_alive_timeout.count()},
        {"cors_origins", config.cors_origins},
        {"playground", config.playground}}},
      {"capabilities",
       {{"endpoints",
         {"POST /v1/render", "POST /v1/vertex-colors", "POST /v1/validate", "GET /v1/health",
          "GET /v1/ready", "GET /v1/info", "GET /metrics", "GET /openapi.json"}},
        {"request_types", {"application/json", "multipart/form-data"}},
        {"image_formats", {{"png", {8, 16}}, {"jpeg", {8}}, {"tiff", {8, 16}}, {"exr", {16, 32}}}},
        {"shading", {"flat", "gouraud", "phong"}},
        {"interpolation", {"perspective", "screen"}},
        {"lighting_models", {"opengl", "lecture"}},
        {"primitives", {"sphere", "torus", "cylinder", "cone", "plane", "box", "function"}},
        {"file_formats", {"obj", "ply", "stl", "gltf", "glb"}},
        {"vertex_encodings", {"json", "base64-f32", "base64-unorm8"}},
        {"vertex_formats", {"json", "glb"}},
        {"vertex_fields",
         std::vector<std::string>(api::kVertexFieldNames.begin(), api::kVertexFieldNames.end())},
        {"compression", {"gzip", "br"}},
        {"ray_packet_width", native_packet_width()}}},
  };
  return info.dump();
}

}  // namespace lightcast::server
