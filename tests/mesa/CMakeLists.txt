# Mesa (OSMesa, llvmpipe) as a real OpenGL: the GL state helper shared by the conformance tests
# and the benchmarks against Mesa, and, with the tests, the references and the tests themselves.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
# The GL headers come from libgl-dev / mesa-common-dev (osmesa.pc does not name them). Link
# libOSMesa only, never libGL as well: libOSMesa exports the GL entry points itself, while glvnd's
# libGL would resolve glBegin & co. to a dispatcher that knows nothing of the OSMesa context.
find_path(LIGHTCAST_GL_INCLUDE_DIR GL/gl.h HINTS ${OSMESA_INCLUDE_DIRS} REQUIRED)
find_path(LIGHTCAST_OSMESA_INCLUDE_DIR GL/osmesa.h HINTS ${OSMESA_INCLUDE_DIRS} REQUIRED)

# gl_state: the one OSMesa context and the GL light, material and matrix set-up of a scene.
add_library(lightcast_gl_state STATIC gl_state.cpp)
target_include_directories(lightcast_gl_state PUBLIC ${LIGHTCAST_GL_INCLUDE_DIR}
                           ${LIGHTCAST_OSMESA_INCLUDE_DIR})
target_link_libraries(lightcast_gl_state PUBLIC lightcast_core PkgConfig::OSMESA)

if(NOT LIGHTCAST_BUILD_TESTS)
  return()
endif()

include(GoogleTest)
# The references (Mesa's fixed function for vertices and images, the GLSL restatement), the
# image comparison and the test scenes.
add_library(lightcast_mesa_reference STATIC mesa_reference.cpp mesa_image.cpp glsl_reference.cpp
                                            image_agreement.cpp image_scenes.cpp)
target_link_libraries(lightcast_mesa_reference PUBLIC lightcast_gl_state lightcast_core
                      GTest::gtest TBB::tbb)

file(GLOB LIGHTCAST_MESA_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(lightcast_mesa_tests ${LIGHTCAST_MESA_TEST_SOURCES} random_scene.cpp)
target_link_libraries(lightcast_mesa_tests PRIVATE lightcast_mesa_reference lightcast_core
                      GTest::gtest_main)
# OSMesa's default driver is llvmpipe; say so, so that a GALLIUM_DRIVER in the caller's
# environment cannot silently swap the reference.
gtest_discover_tests(lightcast_mesa_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "GALLIUM_DRIVER=llvmpipe")
