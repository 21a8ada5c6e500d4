# Benchmarks (Google Benchmark). Each bench/*_bench.cpp is its own binary.
file(GLOB LIGHTCAST_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${LIGHTCAST_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE lightcast_api lightcast_core benchmark::benchmark)
endforeach()
