# The HTTP service: unit tests of its parts, and tests against the real lightcast-server binary
# started on an ephemeral 127.0.0.1 port, over real HTTP.
file(GLOB LIGHTCAST_SERVER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(lightcast_server_tests ${LIGHTCAST_SERVER_TEST_SOURCES} server_process.cpp)
target_link_libraries(lightcast_server_tests PRIVATE lightcast_server lightcast_version
                      GTest::gtest_main nlohmann_json::nlohmann_json ZLIB::ZLIB)
target_compile_definitions(lightcast_server_tests PRIVATE
  LIGHTCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LIGHTCAST_CLI="$<TARGET_FILE:lightcast>"
  LIGHTCAST_SERVER="$<TARGET_FILE:lightcast-server>")
add_dependencies(lightcast_server_tests lightcast lightcast-server)
gtest_discover_tests(lightcast_server_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS server)

# Resource exhaustion (issue 11): hostile requests against the real binary, one ctest per group;
# serial, because each checks answer times and the server's peak RSS.
# Debian's python3, which has python3-brotli (tools/install-deps.sh), before any other on PATH.
find_program(LIGHTCAST_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(LIGHTCAST_PYTHON3 NAMES python3)
foreach(group nesting pinning memory slow state drain)
  add_test(NAME exhaustion.${group}
           COMMAND ${LIGHTCAST_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/exhaustion_test.py
                   $<TARGET_FILE:lightcast-server> ${group})
  set_tests_properties(exhaustion.${group} PROPERTIES LABELS "server;exhaustion" RUN_SERIAL TRUE
                       TIMEOUT 300)
endforeach()

# Soak (issue 12): a minute at twice the server's capacity with a mix of valid, bad, slow and
# oversized requests; no 5xx but 503/504, flat RSS and descriptors (tools/soak.sh runs it longer).
add_test(NAME soak COMMAND ${LIGHTCAST_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/soak.py
                           $<TARGET_FILE:lightcast-server> --seconds 60)
set_tests_properties(soak PROPERTIES LABELS "server;soak" RUN_SERIAL TRUE TIMEOUT 180)
