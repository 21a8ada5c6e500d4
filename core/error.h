// An error in what the user asked for, found by core (e.g. a function surface that does not parse).
// api/ catches it and reports it with the JSON Pointer of the field it came from.
#pragma once

#include <stdexcept>
#include <string>

namespace lightcast {

class SceneError : public std::runtime_error {
 public:
  // `field`: a JSON Pointer without the leading "/", relative to the object the error is in
  // (e.g. "primitive/z"), or empty. shade_vertices() rethrows it rooted at the scene
  // ("/objects/2/primitive/z").
  SceneError(std::string message, std::string field = {})
      : std::runtime_error(std::move(message)), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

}  // namespace lightcast
