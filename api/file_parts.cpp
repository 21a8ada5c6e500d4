#include "api/file_parts.h"

#include <algorithm>
#include <string>
#include <variant>
#include <vector>

#include "api/base64.h"
#include "io/model.h"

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

// A glTF's buffers named by relative URIs: the parts of those names, into file.resources. An
// error (a URI that is no plain relative path, or names no part) is at the file object: the
// URI is in the file, not in one of its keys.
std::optional<ApiError> attach_buffers(FileGeometry& file, const FileParts& parts,
                                       const std::string& at) {
  std::string_view bytes = file.data;
  std::vector<uint8_t> decoded;  // inline base64 (load_files decodes it again to load it)
  if (file.part.empty() && !file.raw && looks_like_base64(bytes)) {
    if (base64_decode(bytes, decoded)) return std::nullopt;  // load_files reports it
    bytes = std::string_view(reinterpret_cast<const char*>(decoded.data()), decoded.size());
  }
  for (const io::GltfExternalBuffer& b :
       io::gltf_external_buffers(bytes, file.format == FileFormat::glb)) {
    const std::string what = "buffer " + std::to_string(b.index) + "'s uri \"" + b.uri + "\"";
    std::string name;
    try {
      name = io::gltf_uri_name(b.uri);
    } catch (const io::FileError& e) {
      return invalid_scene(at, what + ": " + e.what());
    }
    const auto it = parts.find(name);
    if (it == parts.end()) {
      return invalid_scene(at, what + " names no multipart part" +
                                   (name != b.uri ? " \"" + name + "\"" : std::string()) + " (" +
                                   part_names(parts) +
                                   "; a relative URI names a part of the request, never a file)");
    }
    file.resources.emplace(name, it->second);
  }
  return std::nullopt;
}

}  // namespace

std::optional<ApiError> attach_parts(Scene& scene, const FileParts& parts) {
  // A part named by many glTF objects is read for its URIs once.
  struct Read {
    SharedBytes data;
    FileFormat format;
    std::map<std::string, SharedBytes, std::less<>> resources;
  };
  std::vector<Read> read;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    auto* file = std::get_if<FileGeometry>(&scene.objects[i].geometry);
    if (!file) continue;
    const std::string at = "/objects/" + std::to_string(i) + "/file/";
    if (file->format == FileFormat::gltf || file->format == FileFormat::glb) {
      if (!file->part.empty()) {
        const auto it = parts.find(file->part);
        if (it != parts.end()) file->data = it->second;
      }
      const auto earlier = std::find_if(read.begin(), read.end(), [&](const auto& r) {
        return !file->part.empty() && r.data.same_buffer(file->data) && r.format == file->format;
      });
      if (earlier != read.end()) {
        file->resources = earlier->resources;
      } else if (!file->data.empty()) {
        if (auto error = attach_buffers(*file, parts, at.substr(0, at.size() - 1))) return error;
        if (!file->part.empty()) read.push_back({file->data, file->format, file->resources});
      }
    }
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
