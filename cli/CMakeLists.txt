# cli: the lightcast command. Sources are listed, not globbed (as in server/).
add_executable(lightcast main.cpp output_file.cpp stage_report.cpp view_files.cpp)
target_include_directories(lightcast PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(lightcast PRIVATE lightcast_api lightcast_core lightcast_version)
