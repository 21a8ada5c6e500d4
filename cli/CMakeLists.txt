add_executable(lightcast main.cpp output_file.cpp)
target_include_directories(lightcast PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(lightcast PRIVATE LIGHTCAST_VERSION="${PROJECT_VERSION}")
target_link_libraries(lightcast PRIVATE lightcast_api lightcast_core)
