# core: scene model, geometry, normals, lighting. No JSON, no HTTP.
# Sources are listed, not globbed (as in server/ and cli/): a new file shows up in review here.
set(LIGHTCAST_CORE_SOURCES
  byte_budget_cache.cpp camera.cpp camera_fit.cpp embree_device.cpp function_surface.cpp lighting.cpp lighting_batch.cpp memory.cpp
  mesh_indices.cpp normal_matrix.cpp normals.cpp primitives.cpp object_bvh.cpp render.cpp render_objects.cpp
  render_passes.cpp render_phong.cpp shade_geometry.cpp shared_geometry.cpp turntable.cpp
  vertex_colors.cpp)
add_library(lightcast_core STATIC ${LIGHTCAST_CORE_SOURCES})
target_include_directories(lightcast_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lightcast_core PUBLIC glm::glm TBB::tbb embree PRIVATE muparser::muparser)
target_compile_definitions(lightcast_core PUBLIC GLM_ENABLE_EXPERIMENTAL)
# The batched lighting kernel is written in 16-lane GCC vectors and compiled once per ISA
# (once per instruction set under #pragma GCC target in lighting_batch.cpp).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/lighting_batch.cpp PROPERTIES
  COMPILE_OPTIONS "-O3")
# So is the Phong samples' interpolation; sqrt there never sees a negative number, and without
# errno it is one instruction the loop can vectorise (the results are the same). No FMA
# contraction: every clone computes exactly what the scalar interpolation did, on any CPU.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/render_phong.cpp PROPERTIES
  COMPILE_OPTIONS "-O3;-fno-math-errno;-ffp-contract=off")
