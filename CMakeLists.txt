cmake_minimum_required(VERSION 3.25)
project(lightcast VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LIGHTCAST_BUILD_TESTS "Build the test suite" ON)
option(LIGHTCAST_BUILD_BENCH "Build the benchmarks" ON)
option(LIGHTCAST_MESA_TESTS "Build the OSMesa conformance tests and benchmarks" ON)
# The libFuzzer targets of fuzz/ (clang; the `fuzz` preset). Their regression replay is built
# with the tests (fuzz/replay/, from tests/) whatever this says.
option(LIGHTCAST_FUZZ "Build the libFuzzer targets" OFF)

find_package(glm REQUIRED)
find_package(TBB REQUIRED)
find_package(embree 3 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(simdjson REQUIRED)
find_package(muparser REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # SHA-256 of stored geometry (api/sha256.h)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OpenImageIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
pkg_check_modules(WEBP REQUIRED IMPORTED_TARGET libwebp)
find_package(prometheus-cpp REQUIRED)
# Model files: OBJ (+MTL, smoothing groups) and glTF 2.0; PLY and STL are read by io/ itself.
find_package(tinyobjloader REQUIRED)
find_package(TinyGLTF REQUIRED)

# -Wno-psabi: the 64-byte vectors of core/simd_math.h are always inlined, never passed across an ABI.
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-psabi)

# The version, for every target that says it: #include "lightcast/version.h" (version.h.in).
configure_file(version.h.in ${CMAKE_BINARY_DIR}/generated/lightcast/version.h @ONLY)
add_library(lightcast_version INTERFACE)
target_include_directories(lightcast_version INTERFACE ${CMAKE_BINARY_DIR}/generated)

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(api)
add_subdirectory(server)
add_subdirectory(cli)

if(LIGHTCAST_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
# Mesa as a real OpenGL: the conformance tests, and the GL state helper the benchmarks against
# Mesa link too.
if(LIGHTCAST_MESA_TESTS AND (LIGHTCAST_BUILD_TESTS OR LIGHTCAST_BUILD_BENCH))
  add_subdirectory(tests/mesa)
endif()
if(LIGHTCAST_FUZZ)
  add_subdirectory(fuzz)
endif()
if(LIGHTCAST_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
