// Readers for the small values the scene is made of: colours, vectors, matrices, materials.
#pragma once

#include <glm/glm.hpp>

#include "api/json_reader.h"
#include "core/scene.h"

namespace lightcast::api {

// RGB (alpha 1) or RGBA.
Color read_color(const JsonValue& value);
glm::vec2 read_vec2(const JsonValue& value);
glm::vec3 read_vec3(const JsonValue& value);
// 16 numbers, column-major as glLoadMatrixf takes them.
glm::mat4 read_mat4(const JsonValue& value);
// {ambient, diffuse, specular, emission, shininess}, GL defaults for what is not given.
Material read_material(const JsonValue& value);

}  // namespace lightcast::api
