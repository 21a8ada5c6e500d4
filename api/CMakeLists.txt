# api: JSON <-> core scene (parsing, validation, defaults, answers).
file(GLOB LIGHTCAST_API_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lightcast_api STATIC ${LIGHTCAST_API_SOURCES})
target_link_libraries(lightcast_api PUBLIC lightcast_core PRIVATE simdjson::simdjson nlohmann_json::nlohmann_json PkgConfig::OpenImageIO ZLIB::ZLIB PkgConfig::XXHASH)
