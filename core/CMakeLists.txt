# core: scene model, geometry, normals, lighting. No JSON, no HTTP.
file(GLOB LIGHTCAST_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lightcast_core STATIC ${LIGHTCAST_CORE_SOURCES})
target_include_directories(lightcast_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lightcast_core PUBLIC glm::glm TBB::tbb PRIVATE muparser::muparser)
target_compile_definitions(lightcast_core PUBLIC GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)
# The batched lighting kernel is auto-vectorised and compiled once per ISA (target_clones);
# fast-math lets GCC call glibc's vector powf/sqrtf (libmvec). Inputs are validated finite.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/lighting_batch.cpp PROPERTIES
  COMPILE_OPTIONS "-O3;-ffast-math;-fno-finite-math-only;-fopenmp-simd")
