# Benchmarks (Google Benchmark). Each bench/*_bench.cpp is its own binary.
file(GLOB LIGHTCAST_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
# mesa_lighting_bench and render_bench link OSMesa: built below, only with LIGHTCAST_MESA_TESTS.
list(FILTER LIGHTCAST_BENCH_SOURCES EXCLUDE REGEX "/(mesa_lighting|render|http)_bench\\.cpp$")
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
  # A whole render answer (render + PNG) against Mesa's frame + the same PNG encoder.
  add_executable(render_bench render_bench.cpp)
  target_link_libraries(render_bench PRIVATE lightcast_gl_state lightcast_api lightcast_core
                        TBB::tbb)
endif()
