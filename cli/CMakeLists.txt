add_executable(lightcast main.cpp)
target_link_libraries(lightcast PRIVATE lightcast_api lightcast_core)
