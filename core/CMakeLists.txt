# core: scene model, geometry, normals, lighting. No JSON, no HTTP.
file(GLOB LIGHTCAST_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lightcast_core STATIC ${LIGHTCAST_CORE_SOURCES})
target_include_directories(lightcast_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lightcast_core PUBLIC glm::glm TBB::tbb embree PRIVATE muparser::muparser)
target_compile_definitions(lightcast_core PUBLIC GLM_ENABLE_EXPERIMENTAL)
# The batched lighting kernel is auto-vectorised and compiled once per ISA (target_clones);
# -ffast-math (all of it: glibc declares its libmvec vector powf only under __FAST_MATH__) lets
# GCC call the vector powf. Inputs are validated finite; zero lengths are handled by selects.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/lighting_batch.cpp PROPERTIES
  COMPILE_OPTIONS "-O3;-ffast-math;-fopenmp-simd")
