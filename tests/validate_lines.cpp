// Test helper for tests/openapi_schema_test.py: runs POST /v1/validate's code path
// (api::validate_request) on every line of stdin, one scene per line, and writes one line per
// scene: "<status>\t<answer body>". `--vertex-colors` runs api::vertex_colors_request instead;
// `--openapi` prints the compiled-in OpenAPI document. The requests see a geometry store that
// holds one triangle, {"mesh":{"positions":[0,0,0,1,0,0,0,1,0]}}, so that example scenes can
// name it by ref (its id: tests/openapi/valid-scenes.json).
#include <iostream>
#include <string>

#include "api/openapi.h"
#include "api/requests.h"

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--openapi") {
    std::cout << lightcast::api::openapi_json();
    return 0;
  }
  const bool vertex_colors = argc == 2 && std::string(argv[1]) == "--vertex-colors";
  std::ios::sync_with_stdio(false);
  const lightcast::api::Limits limits;
  lightcast::api::GeometryStore store(size_t{1} << 20);
  const auto stored = lightcast::api::upload_geometry(
      R"({"mesh":{"positions":[0,0,0,1,0,0,0,1,0]}})", false, {}, limits, store);
  if (!std::holds_alternative<lightcast::api::Upload>(stored)) return 1;
  std::string line;
  while (std::getline(std::cin, line)) {
    lightcast::api::RequestBody body{line};
    body.store = &store;
    const auto answer = vertex_colors ? lightcast::api::vertex_colors_request(body, limits)
                                      : lightcast::api::validate_request(body, limits);
    std::cout << answer.status << '\t' << answer.body << '\n';
  }
  return 0;
}
