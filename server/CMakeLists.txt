# server: the HTTP service on cpp-httplib (Debian's compiled library; its defines come from
# pkg-config) and prometheus-cpp's registry.
add_library(lightcast_server STATIC
  admission.cpp compression.cpp config.cpp cors.cpp deadline_watch.cpp info.cpp log.cpp metrics.cpp service.cpp)
target_include_directories(lightcast_server PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(lightcast_server PRIVATE LIGHTCAST_VERSION="${PROJECT_VERSION}")
target_link_libraries(lightcast_server
  PUBLIC lightcast_api lightcast_core PkgConfig::HTTPLIB TBB::tbb
  PRIVATE prometheus-cpp::core nlohmann_json::nlohmann_json simdjson::simdjson embree
          PkgConfig::OpenImageIO muparser::muparser ZLIB::ZLIB)

add_executable(lightcast-server main.cpp)
target_compile_definitions(lightcast-server PRIVATE LIGHTCAST_VERSION="${PROJECT_VERSION}")
target_link_libraries(lightcast-server PRIVATE lightcast_server)
