#include "api/file_parts.h"

#include <string>
#include <variant>

namespace lightcast::api {
namespace {

std::string part_names(const FileParts& parts) {
  if (parts.empty()) return "the request has no parts (it is not multipart/form-data)";
  std::string names;
  for (const auto& [name, bytes] : parts) {
    if (!names.empty()) names += ", ";
    names += "\"" + name + "\"";
  }
  return "the request's parts are " + names;
}

}  // namespace

std::optional<ApiError> attach_parts(Scene& scene, const FileParts& parts) {
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    auto* file = std::get_if<FileGeometry>(&scene.objects[i].geometry);
    if (!file) continue;
    const std::string at = "/objects/" + std::to_string(i) + "/file/";
    if (!file->part.empty()) {
      const auto it = parts.find(file->part);
      if (it == parts.end()) {
        return invalid_scene(at + "part", "no multipart part is named \"" + file->part + "\" (" +
                                              part_names(parts) + ")");
      }
      file->data = it->second;
    }
    if (!file->mtl_part.empty()) {
      const auto it = parts.find(file->mtl_part);
      if (it == parts.end()) {
        return invalid_scene(at + "mtl_part", "no multipart part is named \"" + file->mtl_part +
                                                  "\" (" + part_names(parts) + ")");
      }
      file->mtl = it->second;
    }
  }
  return std::nullopt;
}

}  // namespace lightcast::api
