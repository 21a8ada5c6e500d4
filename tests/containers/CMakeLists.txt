# Tests of issue 5 (containers and scale-out). Label `container`.

# The cgroup CPU limit, on fake cgroup trees.
add_executable(lightcast_server_support_tests cpu_limit_test.cpp)
target_link_libraries(lightcast_server_support_tests PRIVATE lightcast_server_support
                      GTest::gtest_main)
gtest_discover_tests(lightcast_server_support_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS container)

# Debian's python3 (/usr/bin), which has python3-yaml and python3-kubernetes; not a pyenv one.
find_program(LIGHTCAST_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)

# docker/k8s/*.yaml against the Kubernetes schema and lightcast's rules.
add_test(NAME k8s_manifests
         COMMAND ${LIGHTCAST_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/docker/k8s/check-manifests.py)
set_tests_properties(k8s_manifests PROPERTIES LABELS container)

# tools/render-tiles.py against lightcast-server: stitched tiles == one full render, pixel for
# pixel.
add_test(NAME render_tiles
         COMMAND ${LIGHTCAST_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/render_tiles_test.py
                 $<TARGET_FILE:lightcast-server> ${PROJECT_SOURCE_DIR})
set_tests_properties(render_tiles PROPERTIES LABELS container TIMEOUT 300)
