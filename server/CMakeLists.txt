# server: the HTTP service on cpp-httplib (Debian's compiled library; its defines come from
# pkg-config) and prometheus-cpp's registry.
# Sources are listed, not globbed (as in cli/): a new file shows up in review here.
add_library(lightcast_server STATIC
  accept.cpp admission.cpp body_buffer.cpp compression.cpp compute.cpp config.cpp connection_pool.cpp cors.cpp
  deadline_watch.cpp guarded_stream.cpp http_headers.cpp http_server.cpp info.cpp log.cpp
  metrics.cpp process_stats.cpp request_body.cpp routes.cpp server_timing.cpp service.cpp
  vertex_accept.cpp)
target_include_directories(lightcast_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lightcast_server
  PUBLIC lightcast_api lightcast_core lightcast_server_support PkgConfig::HTTPLIB TBB::tbb
  PRIVATE prometheus-cpp::core nlohmann_json::nlohmann_json simdjson::simdjson embree
          PkgConfig::OpenImageIO muparser::muparser ZLIB::ZLIB lightcast_version)

add_executable(lightcast-server main.cpp)
target_link_libraries(lightcast-server PRIVATE lightcast_server lightcast_version)

# lightcast_server_support (issue 5): what the server reads from its environment. Self-contained,
# no HTTP or JSON: the CPU limit of the container (cpu_limit.h). Its tests are in tests/containers/.
add_library(lightcast_server_support STATIC cpu_limit.cpp)
target_include_directories(lightcast_server_support PUBLIC ${PROJECT_SOURCE_DIR})
