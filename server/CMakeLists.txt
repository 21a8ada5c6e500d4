# server: the HTTP service on cpp-httplib (Debian's compiled library; its defines come from
# pkg-config) and prometheus-cpp's registry.
# Sources are listed, not globbed (as in cli/): a new file shows up in review here.

# The playground page (issue 15): playground/ and the examples compiled in as byte arrays
# (embed_playground.cmake), rebuilt when a file changes, is added or removed.
file(GLOB_RECURSE LIGHTCAST_PLAYGROUND_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/playground/*
     ${PROJECT_SOURCE_DIR}/examples/*.json ${PROJECT_SOURCE_DIR}/examples/*.parts)
set(LIGHTCAST_PLAYGROUND_CPP ${CMAKE_CURRENT_BINARY_DIR}/playground_files.cpp)
# The list's hash on the command line: ninja reruns a command whose line changed, so a removed
# file regenerates too.
string(SHA1 LIGHTCAST_PLAYGROUND_LIST "${LIGHTCAST_PLAYGROUND_SOURCES}")
add_custom_command(
  OUTPUT ${LIGHTCAST_PLAYGROUND_CPP}
  COMMAND ${CMAKE_COMMAND} -DPLAYGROUND_DIR=${PROJECT_SOURCE_DIR}/playground
          -DEXAMPLES_DIR=${PROJECT_SOURCE_DIR}/examples -DOUTPUT=${LIGHTCAST_PLAYGROUND_CPP}
          -DFILE_LIST=${LIGHTCAST_PLAYGROUND_LIST}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_playground.cmake
  DEPENDS ${LIGHTCAST_PLAYGROUND_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_playground.cmake
  COMMENT "Embedding the playground page"
  VERBATIM)
add_library(lightcast_server STATIC
  accept.cpp admission.cpp body_buffer.cpp compression.cpp compute.cpp config.cpp connection_pool.cpp cors.cpp
  deadline_watch.cpp guarded_stream.cpp http_headers.cpp http_server.cpp info.cpp log.cpp
  metrics.cpp process_stats.cpp request_body.cpp routes.cpp server_timing.cpp service.cpp
  vertex_accept.cpp playground.cpp ${LIGHTCAST_PLAYGROUND_CPP})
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
