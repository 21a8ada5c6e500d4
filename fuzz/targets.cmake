# The fuzz targets (fuzz/<name>_fuzz.cpp) and the library each one exercises; included by
# fuzz/CMakeLists.txt (the libFuzzer binaries) and fuzz/replay/CMakeLists.txt (the replay).
set(LIGHTCAST_FUZZ_TARGETS scene_json obj ply stl gltf glb base64 multipart request)
set(LIGHTCAST_FUZZ_LIBRARY_scene_json lightcast_api)
set(LIGHTCAST_FUZZ_LIBRARY_obj lightcast_io)
set(LIGHTCAST_FUZZ_LIBRARY_ply lightcast_io)
set(LIGHTCAST_FUZZ_LIBRARY_stl lightcast_io)
set(LIGHTCAST_FUZZ_LIBRARY_gltf lightcast_io)
set(LIGHTCAST_FUZZ_LIBRARY_glb lightcast_io)
set(LIGHTCAST_FUZZ_LIBRARY_base64 lightcast_api)
set(LIGHTCAST_FUZZ_LIBRARY_multipart lightcast_server)
set(LIGHTCAST_FUZZ_LIBRARY_request lightcast_api)
set(LIGHTCAST_FUZZ_DIR ${PROJECT_SOURCE_DIR}/fuzz)
