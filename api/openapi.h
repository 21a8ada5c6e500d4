// The OpenAPI 3.1 description of the HTTP API (GET /openapi.json), with the full scene schema.
// Its one source is api/openapi.json; the build compiles it in (api/openapi.cmake).
#pragma once

#include <string_view>

namespace lightcast::api {

// The document as served: UTF-8 JSON, info.version set to the project version. Static storage.
std::string_view openapi_json();

}  // namespace lightcast::api
