# server: the HTTP service (issue 4). Nothing is built here yet.

# --- lightcast_server_support: what the server needs from its environment (issue 5) ---------
# Self-contained: no HTTP, no JSON; the server links it. Its tests are registered here because
# tests/CMakeLists.txt globs tests/*_test.cpp into one binary that does not link this library.
add_library(lightcast_server_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/cpu_limit.cpp)
target_include_directories(lightcast_server_support PUBLIC ${PROJECT_SOURCE_DIR})

if(LIGHTCAST_BUILD_TESTS)
  # This directory is added before the top level's enable_testing(); tests here need their own.
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(lightcast_server_support_tests
                 ${PROJECT_SOURCE_DIR}/tests/server/cpu_limit_test.cpp)
  target_link_libraries(lightcast_server_support_tests PRIVATE lightcast_server_support
                        GTest::gtest_main)
  gtest_discover_tests(lightcast_server_support_tests DISCOVERY_TIMEOUT 60)
endif()
# --- end lightcast_server_support ---------------------------------------------------------------
