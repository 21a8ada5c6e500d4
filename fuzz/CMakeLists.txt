# libFuzzer targets, one per entry point (the `fuzz` preset: clang, every project library
# compiled with -fsanitize=fuzzer-no-link,address,undefined; tools/fuzz.sh runs them). Each
# binary <name>_fuzz takes its dictionary dict/<name>.dict and its seed corpus corpus/<name>/;
# inputs that ever failed are kept in regressions/<name>/ and replayed by ctest (replay/).
include(${CMAKE_CURRENT_SOURCE_DIR}/targets.cmake)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "LIGHTCAST_FUZZ needs clang (libFuzzer): use the `fuzz` preset")
endif()

add_custom_target(lightcast_fuzzers)
foreach(name IN LISTS LIGHTCAST_FUZZ_TARGETS)
  add_executable(lightcast_fuzz_${name} ${name}_fuzz.cpp)
  set_target_properties(lightcast_fuzz_${name} PROPERTIES OUTPUT_NAME ${name}_fuzz)
  target_include_directories(lightcast_fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(lightcast_fuzz_${name} PRIVATE ${LIGHTCAST_FUZZ_LIBRARY_${name}}
                        lightcast_core)
  target_link_options(lightcast_fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  add_dependencies(lightcast_fuzzers lightcast_fuzz_${name})
endforeach()
