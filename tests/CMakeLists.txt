include(GoogleTest)

# Unit and integration tests: every tests/*_test.cpp goes into one binary.
file(GLOB LIGHTCAST_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(lightcast_tests ${LIGHTCAST_TEST_SOURCES})
target_link_libraries(lightcast_tests PRIVATE lightcast_api lightcast_core GTest::gtest_main
                      nlohmann_json::nlohmann_json)
target_compile_definitions(lightcast_tests PRIVATE
  LIGHTCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LIGHTCAST_CLI="$<TARGET_FILE:lightcast>")
add_dependencies(lightcast_tests lightcast)
gtest_discover_tests(lightcast_tests DISCOVERY_TIMEOUT 60)

add_subdirectory(server)

if(LIGHTCAST_MESA_TESTS)
  add_subdirectory(mesa)
endif()
