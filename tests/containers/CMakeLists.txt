# Tests of issue 5 (containers and scale-out), added from server/CMakeLists.txt. Label `container`.
find_package(GTest REQUIRED)
include(GoogleTest)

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
# pixel. Registered at the end of the top level, when the server's target exists wherever
# server/CMakeLists.txt defines it.
function(lightcast_add_render_tiles_test)
  if(NOT TARGET lightcast-server)
    message(FATAL_ERROR "render_tiles test: no lightcast-server target")
  endif()
  add_test(NAME render_tiles
           COMMAND ${LIGHTCAST_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/tests/containers/render_tiles_test.py
                   $<TARGET_FILE:lightcast-server> ${PROJECT_SOURCE_DIR})
  set_tests_properties(render_tiles PROPERTIES LABELS container TIMEOUT 300)
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL lightcast_add_render_tiles_test)
