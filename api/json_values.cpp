#include "api/json_values.h"

namespace lightcast::api {
namespace {

// The n numbers of an array already checked to have n elements.
void read_floats(const JsonValue& value, simdjson::dom::array array, float* out) {
  size_t i = 0;
  for (simdjson::dom::element e : array) {
    out[i] = value.element_at(e, i).to_float();
    ++i;
  }
}

}  // namespace

Color read_color(const JsonValue& value) {
  const auto a = value.array_of_size({3, 4}, "a colour of 3 or 4 numbers (RGB or RGBA)");
  Color c{0.0f, 0.0f, 0.0f, 1.0f};
  read_floats(value, a, &c[0]);
  return c;
}

glm::vec2 read_vec2(const JsonValue& value) {
  const auto a = value.array_of_size({2}, "an array of 2 numbers");
  glm::vec2 v;
  read_floats(value, a, &v[0]);
  return v;
}

glm::vec3 read_vec3(const JsonValue& value) {
  const auto a = value.array_of_size({3}, "an array of 3 numbers");
  glm::vec3 v;
  read_floats(value, a, &v[0]);
  return v;
}

glm::mat4 read_mat4(const JsonValue& value) {
  const auto a = value.array_of_size({16}, "a matrix of 16 numbers (column-major)");
  float m[16];
  read_floats(value, a, m);
  glm::mat4 out;
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) out[c][r] = m[c * 4 + r];  // glm indexes [column][row]
  }
  return out;
}

Material read_material(const JsonValue& value) {
  JsonObject o = value.object({"ambient", "diffuse", "specular", "emission", "shininess"});
  Material m;
  if (auto v = o.take("ambient")) m.ambient = read_color(*v);
  if (auto v = o.take("diffuse")) m.diffuse = read_color(*v);
  if (auto v = o.take("specular")) m.specular = read_color(*v);
  if (auto v = o.take("emission")) m.emission = read_color(*v);
  if (auto v = o.take("shininess")) m.shininess = v->float_in(0, 128);
  o.finish();
  return m;
}

}  // namespace lightcast::api
