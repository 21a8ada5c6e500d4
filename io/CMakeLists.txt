# io: model file loaders (OBJ, PLY, STL, glTF) -> core meshes. No JSON types in the headers.
# Sources are listed, not globbed (as in server/ and cli/): a new file shows up in review here.
set(LIGHTCAST_IO_SOURCES
  gltf.cpp limits_check.cpp obj.cpp ply.cpp stl.cpp triangulate.cpp)
add_library(lightcast_io STATIC ${LIGHTCAST_IO_SOURCES})
# nlohmann_json: a GLB's JSON chunk is read once with its SAX parser before tinygltf reads it.
target_link_libraries(lightcast_io PUBLIC lightcast_core
                      PRIVATE tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF
                              nlohmann_json::nlohmann_json)
