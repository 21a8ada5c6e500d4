# api: JSON <-> core scene (parsing, validation, defaults, answers).
# Sources are listed, not globbed (as in server/ and cli/): a new file shows up in review here.
set(LIGHTCAST_API_SOURCES
  api_error.cpp base64.cpp file_parts.cpp geometry_store.cpp image_encoder.cpp json_geometry.cpp
  json_number_fallback.cpp json_objects.cpp json_reader.cpp json_settings.cpp json_values.cpp
  json_views.cpp apng_writer.cpp multipart_mixed.cpp
  load_files.cpp pass_encoder.cpp png_writer.cpp request_cost.cpp requests.cpp scene_dump.cpp
  scene_hash.cpp scene_parser.cpp stored_refs.cpp vertex_colors_answer.cpp webp_writer.cpp
  glb_answer.cpp)

# GET /openapi.json: api/openapi.json compiled in as a string (see api/openapi.cmake). The filled-in
# copy next to it is what the schema tests read.
set(LIGHTCAST_OPENAPI_CPP ${CMAKE_CURRENT_BINARY_DIR}/openapi_document.cpp)
set(LIGHTCAST_OPENAPI_JSON ${CMAKE_CURRENT_BINARY_DIR}/openapi.json PARENT_SCOPE)
add_custom_command(
  OUTPUT ${LIGHTCAST_OPENAPI_CPP} ${CMAKE_CURRENT_BINARY_DIR}/openapi.json
  COMMAND ${CMAKE_COMMAND} -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/openapi.json
          -DOUTPUT_CPP=${LIGHTCAST_OPENAPI_CPP} -DOUTPUT_JSON=${CMAKE_CURRENT_BINARY_DIR}/openapi.json
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/openapi.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/openapi.json ${CMAKE_CURRENT_SOURCE_DIR}/openapi.cmake
  COMMENT "Embedding api/openapi.json"
  VERBATIM)

add_library(lightcast_api STATIC ${LIGHTCAST_API_SOURCES} ${LIGHTCAST_OPENAPI_CPP})
target_link_libraries(lightcast_api PUBLIC lightcast_core PRIVATE lightcast_io lightcast_version simdjson::simdjson nlohmann_json::nlohmann_json PkgConfig::OpenImageIO ZLIB::ZLIB PkgConfig::XXHASH PkgConfig::WEBP OpenSSL::Crypto)
