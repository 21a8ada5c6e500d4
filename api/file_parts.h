// Model files sent as multipart parts: the server parses the multipart body, then hands the
// parts here so that every `file` geometry naming one gets its bytes.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>

#include "api/api_error.h"
#include "core/scene.h"
#include "core/shared_bytes.h"

namespace lightcast::api {

// Part name -> the part's bytes, as they arrived (no base64: multipart carries binary as it is).
// Every object naming a part shares its one buffer.
using FileParts = std::map<std::string, SharedBytes, std::less<>>;

// Fills FileGeometry::data of every object whose file names a `part`, and FileGeometry::mtl of
// every OBJ naming an `mtl_part`. A name that is not among `parts` is 422 invalid_scene at
// /objects/<i>/file/part (or .../mtl_part). Parts no object names are left alone (the `scene`
// part among them). Call it for every request, with an empty map for a plain JSON body, so that
// a `part` in such a request is this clear error rather than an empty file.
std::optional<ApiError> attach_parts(Scene& scene, const FileParts& parts);

}  // namespace lightcast::api
