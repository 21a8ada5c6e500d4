# Benchmarks (Google Benchmark). Each bench/*_bench.cpp is its own binary.
file(GLOB LIGHTCAST_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
# mesa_lighting_bench, render_bench and relight_bench link OSMesa: built below, only with
# LIGHTCAST_MESA_TESTS.
list(FILTER LIGHTCAST_BENCH_SOURCES EXCLUDE REGEX "/(mesa_lighting|render|relight|http|views)_bench\\.cpp$")
foreach(src ${LIGHTCAST_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE lightcast_api lightcast_io lightcast_core benchmark::benchmark)
endforeach()
# The per-vertex answer's sizes on the wire are its gzip level 1 (the server's) sizes.
target_link_libraries(vertex_answer_bench PRIVATE ZLIB::ZLIB)
# The HTTP layer's cost: in-process answers against the same over loopback HTTP.
add_executable(http_bench http_bench.cpp)
target_link_libraries(http_bench PRIVATE lightcast_server benchmark::benchmark)
if(LIGHTCAST_MESA_TESTS)
  # Mesa through the tests' GL state helper (tests/mesa/gl_state.h).
  add_executable(mesa_lighting_bench mesa_lighting_bench.cpp)
  target_link_libraries(mesa_lighting_bench PRIVATE lightcast_gl_state lightcast_core
                        benchmark::benchmark TBB::tbb)
  # What the benchmarks against Mesa's frame share: the scene, timing, Mesa's live context.
  add_library(lightcast_bench_mesa STATIC bench_scene.cpp mesa_frame.cpp)
  target_link_libraries(lightcast_bench_mesa PUBLIC lightcast_gl_state lightcast_core)
  # A whole render answer (render + PNG) against Mesa's frame + the same PNG encoder.
  add_executable(render_bench render_bench.cpp)
  target_link_libraries(render_bench PRIVATE lightcast_bench_mesa lightcast_api TBB::tbb)
  # Relighting and orbiting over HTTP with the mesh stored, against Mesa's live context.
  add_executable(relight_bench relight_bench.cpp)
  target_link_libraries(relight_bench PRIVATE lightcast_bench_mesa lightcast_server lightcast_api
                        PkgConfig::OpenImageIO TBB::tbb)
  # Several views in one request against one request per view, over HTTP in-process.
  add_executable(views_bench views_bench.cpp)
  target_link_libraries(views_bench PRIVATE lightcast_bench_mesa lightcast_server lightcast_api
                        nlohmann_json::nlohmann_json TBB::tbb)
endif()
