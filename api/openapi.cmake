# Build step (cmake -P): api/openapi.json -> a .cpp holding it as a string, and the same document
# with the project version filled in, for the tests. Only CMake is needed.
#   -DINPUT=<api/openapi.json> -DOUTPUT_CPP=<.cpp> -DOUTPUT_JSON=<.json> -DVERSION=<x.y.z>
file(READ "${INPUT}" doc)
string(JSON kind ERROR_VARIABLE error TYPE "${doc}")
if(error)
  message(FATAL_ERROR "${INPUT} is not valid JSON: ${error}")
endif()
string(JSON openapi ERROR_VARIABLE error GET "${doc}" openapi)
if(error OR NOT openapi MATCHES "^3\\.")
  message(FATAL_ERROR "${INPUT}: no \"openapi\": \"3.x\" member")
endif()
string(REPLACE "@LIGHTCAST_VERSION@" "${VERSION}" doc "${doc}")
set(delimiter "lc_openapi_")
string(FIND "${doc}" ")${delimiter}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${INPUT} contains the raw-string delimiter )${delimiter}\"")
endif()
file(WRITE "${OUTPUT_JSON}.tmp" "${doc}")
file(WRITE "${OUTPUT_CPP}.tmp"
  "// Generated from api/openapi.json by api/openapi.cmake; edit that file, not this one.\n"
  "#include \"api/openapi.h\"\n\n"
  "namespace lightcast::api {\n"
  "namespace {\n"
  "constexpr char kDocument[] = R\"${delimiter}(${doc})${delimiter}\";\n"
  "}  // namespace\n\n"
  "std::string_view openapi_json() { return {kDocument, sizeof kDocument - 1}; }\n\n"
  "}  // namespace lightcast::api\n")
# Only touch the outputs when they change, so that an unchanged document rebuilds nothing.
file(COPY_FILE "${OUTPUT_JSON}.tmp" "${OUTPUT_JSON}" ONLY_IF_DIFFERENT)
file(COPY_FILE "${OUTPUT_CPP}.tmp" "${OUTPUT_CPP}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT_JSON}.tmp" "${OUTPUT_CPP}.tmp")
