# OSMesa conformance tests: lightcast's lighting against Mesa's fixed-function pipeline.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
# The GL headers come from libgl-dev / mesa-common-dev (osmesa.pc does not name them). Link
# libOSMesa only, never libGL as well: libOSMesa exports the GL entry points itself, while glvnd's
# libGL would resolve glBegin & co. to a dispatcher that knows nothing of the OSMesa context.
find_path(LIGHTCAST_GL_INCLUDE_DIR GL/gl.h HINTS ${OSMESA_INCLUDE_DIRS} REQUIRED)
find_path(LIGHTCAST_OSMESA_INCLUDE_DIR GL/osmesa.h HINTS ${OSMESA_INCLUDE_DIRS} REQUIRED)

# mesa_image: whole scenes rendered by OSMesa, for the image conformance tests.
add_library(lightcast_mesa_reference STATIC gl_state.cpp mesa_reference.cpp mesa_image.cpp
            glsl_reference.cpp image_agreement.cpp image_scenes.cpp)
target_include_directories(lightcast_mesa_reference PUBLIC ${LIGHTCAST_GL_INCLUDE_DIR}
                           ${LIGHTCAST_OSMESA_INCLUDE_DIR})
target_link_libraries(lightcast_mesa_reference PUBLIC lightcast_core GTest::gtest TBB::tbb
                      PRIVATE PkgConfig::OSMESA)

file(GLOB LIGHTCAST_MESA_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(lightcast_mesa_tests ${LIGHTCAST_MESA_TEST_SOURCES} random_scene.cpp)
target_link_libraries(lightcast_mesa_tests PRIVATE lightcast_mesa_reference lightcast_core
                      GTest::gtest_main)
# OSMesa's default driver is llvmpipe; say so, so that a GALLIUM_DRIVER in the caller's
# environment cannot silently swap the reference.
gtest_discover_tests(lightcast_mesa_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "GALLIUM_DRIVER=llvmpipe")
