// The error answer of the API: an HTTP status, a machine-readable code, a message for people
// and the JSON Pointer of the offending field. Parsing code throws ApiException deep inside a
// walk; the entry points (parse_scene, ...) catch it and hand the ApiError back as a value.
#pragma once

#include <exception>
#include <string>

namespace lightcast::api {

struct ApiError {
  int status = 0;
  std::string code;     // "malformed_json", "invalid_scene", "too_large", ...
  std::string message;  // plain words: what is wrong and what was given
  std::string path;     // JSON Pointer (RFC 6901) into the request, "" when none
};

// {"error":{"code":"...","message":"...","path":"..."}}, path omitted when empty.
std::string error_json(const ApiError& error);

ApiError malformed_json(std::string message);
ApiError invalid_scene(std::string path, std::string message);
ApiError too_large(std::string path, std::string message);

class ApiException : public std::exception {
 public:
  explicit ApiException(ApiError error) : error_(std::move(error)) {}
  const ApiError& error() const noexcept { return error_; }
  const char* what() const noexcept override { return error_.message.c_str(); }

 private:
  ApiError error_;
};

}  // namespace lightcast::api
