include(GoogleTest)

# Unit and integration tests: every tests/*_test.cpp goes into one binary.
file(GLOB LIGHTCAST_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(lightcast_tests ${LIGHTCAST_TEST_SOURCES})
target_link_libraries(lightcast_tests PRIVATE lightcast_api lightcast_io lightcast_core GTest::gtest_main
                      nlohmann_json::nlohmann_json OpenSSL::Crypto PkgConfig::WEBP TinyGLTF::TinyGLTF)
target_compile_definitions(lightcast_tests PRIVATE
  LIGHTCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LIGHTCAST_CLI="$<TARGET_FILE:lightcast>")
add_dependencies(lightcast_tests lightcast)
gtest_discover_tests(lightcast_tests DISCOVERY_TIMEOUT 60)

add_subdirectory(server)
# Issue 14: the GLB answer in the glTF Validator and three.js (node, headless Chromium).
add_subdirectory(browser)
# Issue 5, containers and scale-out: the cgroup CPU limit, the manifests, tiled renders.
add_subdirectory(containers)

# The fuzz targets' regressions and seed corpora, replayed without libFuzzer (fuzz/replay/).
add_subdirectory(${PROJECT_SOURCE_DIR}/fuzz/replay ${CMAKE_CURRENT_BINARY_DIR}/fuzz_replay)

# tests/mesa (the OSMesa conformance tests) is added from the top level: the benchmarks against
# Mesa share its GL state helper.

# The OpenAPI document against the parser (tests/openapi_schema_test.py, Debian's
# python3-jsonschema): the document's shape, the example scenes, and schema/parser agreement.
add_executable(lightcast_validate_lines validate_lines.cpp)
target_link_libraries(lightcast_validate_lines PRIVATE lightcast_api lightcast_core)
find_program(LIGHTCAST_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(LIGHTCAST_PYTHON3 NAMES python3)
add_test(NAME openapi_schema
         COMMAND ${LIGHTCAST_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/openapi_schema_test.py
                 --document ${LIGHTCAST_OPENAPI_JSON}
                 --validate-lines $<TARGET_FILE:lightcast_validate_lines>
                 --examples ${PROJECT_SOURCE_DIR}/examples
                 --scenes ${CMAKE_CURRENT_SOURCE_DIR}/openapi/valid-scenes.json)
