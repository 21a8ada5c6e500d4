#include "api/api_error.h"

#include <nlohmann/json.hpp>

namespace lightcast::api {

std::string error_json(const ApiError& error) {
  nlohmann::json inner = {{"code", error.code}, {"message", error.message}};
  if (!error.path.empty()) inner["path"] = error.path;
  // replace, not throw: a message quoting a cut-off piece of user text may end mid UTF-8 sequence.
  return nlohmann::json{{"error", std::move(inner)}}.dump(-1, ' ', false,
                                                          nlohmann::json::error_handler_t::replace);
}

ApiError malformed_json(std::string message) {
  return ApiError{400, "malformed_json", std::move(message), ""};
}

ApiError invalid_scene(std::string path, std::string message) {
  return ApiError{422, "invalid_scene", std::move(message), std::move(path)};
}

ApiError too_large(std::string path, std::string message) {
  return ApiError{413, "too_large", std::move(message), std::move(path)};
}

}  // namespace lightcast::api
