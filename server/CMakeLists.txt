# server: the HTTP service (issue 4). Nothing is built here yet.

# --- lightcast_server_support (issue 5): what the server reads from its environment ----------
# Self-contained, no HTTP or JSON: the CPU limit of the container (cpu_limit.h). Its tests and
# the container tests are in tests/containers/ (tests/CMakeLists.txt globs tests/*_test.cpp
# into one binary that does not link this library). This directory is added before the top
# level's enable_testing(), so it enables testing itself for the tests to reach ctest.
add_library(lightcast_server_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/cpu_limit.cpp)
target_include_directories(lightcast_server_support PUBLIC ${PROJECT_SOURCE_DIR})
if(LIGHTCAST_BUILD_TESTS)
  enable_testing()
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/containers ${CMAKE_CURRENT_BINARY_DIR}/containers)
endif()
# --- end lightcast_server_support ---------------------------------------------------------------
