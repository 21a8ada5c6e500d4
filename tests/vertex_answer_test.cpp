// vertex_output (API.md, "lightcast's reading"): `fields` picks the per-vertex answer's arrays,
// `encoding: "base64-unorm8"` sends the colours as RGBA8. Expected answers are built here from
// the shaded objects (core's shade_vertices) by this file's own writer, and unorm8 bytes from
// the float colours by the formula API.md states, round(clamp(c, 0, 1) * 255) with halves up,
// written as C's roundf of the float product; base64 is decoded, never compared as text only.
#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "api/base64.h"
#include "api/requests.h"
#include "api/scene_dump.h"
#include "api/vertex_colors_answer.h"
#include "core/vertex_colors.h"

namespace lightcast::api {
namespace {

// A shaded mesh that has only positions (the answer's writer reads nothing else here).
std::shared_ptr<ShadedMesh> mesh_of_size(std::vector<float> positions) {
  auto mesh = std::make_shared<ShadedMesh>();
  mesh->positions = std::move(positions);
  return mesh;
}

using nlohmann::json;

const std::vector<std::string> kAll = {"colors",  "back_colors", "positions",
                                       "normals", "indices",     "source_vertex"};

// Three objects that between them have every array and every reason for one to be absent:
// a faceted quad (vertex set changed: all six), a box (a primitive: no source_vertex) and a
// mesh with given normals (its own vertices: colours only). Two-sided, so back_colors exist.
json scene(json vertex_output = nullptr, bool two_side = true) {
  json s = json::parse(R"({
    "lights": [{"type": "point", "position": [1, 2, 3]}, {}],
    "materials": {"m": {"diffuse": [0.8, 0.3, 0.2, 0.5], "specular": [1, 1, 1], "shininess": 20}},
    "objects": [
      {"name": "quad", "material": "m", "normals": {"mode": "faceted"},
       "mesh": {"positions": [0,0,0, 1,0,0.3, 1,1,0, 0,1,-0.2], "indices": [0,1,2, 0,2,3]}},
      {"name": "box", "primitive": {"type": "box"}, "transform": {"rotate": [30, 1, 1, 0]}},
      {"name": "given", "mesh": {"positions": [0,0,0, 1,0,0, 0,1,0],
                                 "normals": [0,0,1, 0,0.6,0.8, 0.6,0,0.8]}}]})");
  s["lighting"] = {{"two_side", two_side}};
  if (!vertex_output.is_null()) s["vertex_output"] = vertex_output;
  return s;
}

Answer request(const json& s) {
  return vertex_colors_request(s.dump(), Limits{});
}

json answer_of(const json& s) {
  const Answer a = request(s);
  EXPECT_EQ(a.status, 200) << a.body;
  return json::parse(a.status == 200 ? a.body : "{}");
}

std::vector<ObjectVertexColors> shaded(const json& s) {
  auto parsed = prepare_scene(s.dump(), FileParts{}, Limits{});
  EXPECT_TRUE(std::holds_alternative<Scene>(parsed));
  return shade_vertices(std::get<Scene>(parsed));
}

// C's roundf(clamp(c, 0, 1) * 255.0f): the product rounded to float, halves away from zero.
uint8_t gl_unorm8(float c) {
  if (std::isnan(c)) return 0;
  return uint8_t(std::roundf(std::fmin(std::fmax(c, 0.0f), 1.0f) * 255.0f));
}

// This file's writer of API.md's answer: keys in the answer's order, floats as shortest
// round-trip text, base64 of the little-endian bytes.
class Expected {
 public:
  Expected(std::string encoding, std::vector<std::string> fields, bool two_side)
      : encoding_(std::move(encoding)), fields_(std::move(fields)), two_side_(two_side) {}

  std::string of(const std::vector<ObjectVertexColors>& objects) const {
    std::string s = "{\"objects\":[";
    for (size_t i = 0; i < objects.size(); ++i) {
      const ObjectVertexColors& o = objects[i];
      s += (i ? ",{" : "{") + std::string("\"name\":") + json(o.name).dump() +
           ",\"vertex_count\":" + std::to_string(o.mesh->vertex_count());
      bool from_input = false;
      for (uint32_t v : o.mesh->source_vertex) from_input |= v != kNoSourceVertex;
      const bool geometry = o.mesh->vertex_set_changed;
      array(s, "colors", true, colors(o.colors));
      array(s, "back_colors", two_side_, colors(o.back_colors));
      array(s, "positions", geometry, floats(o.mesh->positions));
      array(s, "normals", geometry, floats(o.eye_normals));
      array(s, "indices", geometry, uints(o.mesh->indices));
      array(s, "source_vertex", geometry && from_input, uints(o.mesh->source_vertex));
      s += '}';
    }
    return s + "]}";
  }

 private:
  void array(std::string& s, const std::string& key, bool present, const std::string& value) const {
    if (!present || std::find(fields_.begin(), fields_.end(), key) == fields_.end()) return;
    s += ",\"" + key + "\":" + value;
  }
  template <class T>
  std::string numbers(const T* v, size_t n) const {
    if (encoding_ != "json") return '"' + base64_encode(v, n * sizeof(T)) + '"';
    std::string s = "[";
    char buf[32];
    for (size_t i = 0; i < n; ++i) {
      if (i) s += ',';
      s.append(buf, std::to_chars(buf, buf + sizeof buf, v[i]).ptr);
    }
    return s + "]";
  }
  template <class B>
  std::string floats(const B& v) const {
    return numbers(v.data(), v.size());
  }
  std::string uints(const std::vector<uint32_t>& v) const { return numbers(v.data(), v.size()); }
  template <class B>
  std::string colors(const B& v) const {
    if (encoding_ != "base64-unorm8") return floats(v);
    std::vector<uint8_t> bytes;
    for (size_t i = 0; i < v.size(); ++i) bytes.push_back(gl_unorm8(v[i]));
    return '"' + base64_encode(bytes.data(), bytes.size()) + '"';
  }

  std::string encoding_;
  std::vector<std::string> fields_;
  bool two_side_;
};

std::vector<uint8_t> decoded(const json& text) {
  std::vector<uint8_t> out;
  EXPECT_TRUE(text.is_string()) << text.dump().substr(0, 80);
  if (!text.is_string()) return out;
  const auto error = base64_decode(text.get<std::string>(), out);
  EXPECT_FALSE(error) << error->message;
  return out;
}

std::vector<float> decoded_floats(const json& text) {
  const std::vector<uint8_t> bytes = decoded(text);
  std::vector<float> out(bytes.size() / 4);
  std::memcpy(out.data(), bytes.data(), out.size() * 4);
  return out;
}

std::vector<std::string> keys(const json& object) {
  std::vector<std::string> out;
  for (const auto& [key, value] : object.items()) out.push_back(key);
  return out;
}

const char* const kEncodings[] = {"json", "base64-f32", "base64-unorm8"};

// ---------------------------------------------------------------------------------------------
// The default is today's answer

TEST(VertexAnswer, WithoutFieldsTheAnswerIsTheFullOneByteForByte) {
  for (bool two_side : {false, true}) {
    const auto objects = shaded(scene(nullptr, two_side));
    const std::string json_full = Expected("json", kAll, two_side).of(objects);
    EXPECT_EQ(request(scene(nullptr, two_side)).body, json_full);
    EXPECT_EQ(request(scene(json::object(), two_side)).body, json_full);
    for (const char* encoding : kEncodings) {
      const std::string full = Expected(encoding, kAll, two_side).of(objects);
      EXPECT_EQ(request(scene({{"encoding", encoding}}, two_side)).body, full) << encoding;
      // Every name listed, in any order, is the same answer.
      const json reversed = std::vector<std::string>(kAll.rbegin(), kAll.rend());
      EXPECT_EQ(request(scene({{"encoding", encoding}, {"fields", reversed}}, two_side)).body, full)
          << encoding;
    }
  }
}

TEST(VertexAnswer, TheFullAnswerHasTheArraysApiMdPromises) {
  const json a = answer_of(scene());
  ASSERT_EQ(a["objects"].size(), 3u);
  EXPECT_EQ(keys(a["objects"][0]),
            (std::vector<std::string>{"back_colors", "colors", "indices", "name", "normals",
                                      "positions", "source_vertex", "vertex_count"}));
  EXPECT_EQ(keys(a["objects"][1]),
            (std::vector<std::string>{"back_colors", "colors", "indices", "name", "normals",
                                      "positions", "vertex_count"}));
  EXPECT_EQ(keys(a["objects"][2]),
            (std::vector<std::string>{"back_colors", "colors", "name", "vertex_count"}));
}

// ---------------------------------------------------------------------------------------------
// fields

TEST(VertexAnswer, FieldsSendOnlyTheListedArraysInEveryEncoding) {
  const std::vector<std::vector<std::string>> sets = {{},
                                                      {"colors"},
                                                      {"back_colors"},
                                                      {"colors", "back_colors"},
                                                      {"indices", "positions"},
                                                      {"source_vertex"},
                                                      {"normals", "colors"},
                                                      {"back_colors", "source_vertex", "normals"}};
  for (bool two_side : {false, true}) {
    const auto objects = shaded(scene(nullptr, two_side));
    for (const char* encoding : kEncodings) {
      const json full = answer_of(scene({{"encoding", encoding}}, two_side));
      for (const auto& fields : sets) {
        const json s = scene({{"encoding", encoding}, {"fields", fields}}, two_side);
        const Answer a = request(s);
        ASSERT_EQ(a.status, 200) << a.body;
        EXPECT_EQ(a.body, Expected(encoding, fields, two_side).of(objects))
            << encoding << " " << json(fields).dump();
        // Each array sent is the full answer's, and each of the full answer's arrays listed is
        // sent, even where the vertex set changed; name and vertex_count always are.
        const json got = json::parse(a.body);
        ASSERT_EQ(got["objects"].size(), full["objects"].size());
        for (size_t i = 0; i < got["objects"].size(); ++i) {
          const json& o = got["objects"][i];
          const json& f = full["objects"][i];
          EXPECT_EQ(o["name"], f["name"]);
          EXPECT_EQ(o["vertex_count"], f["vertex_count"]);
          for (const std::string& key : kAll) {
            const bool listed = std::find(fields.begin(), fields.end(), key) != fields.end();
            EXPECT_EQ(o.contains(key), listed && f.contains(key)) << key << " of object " << i;
            if (o.contains(key)) {
              EXPECT_EQ(o[key], f[key]) << key << " of object " << i;
            }
          }
        }
      }
    }
  }
}

TEST(VertexAnswer, BackColorsListedWithoutTwoSideAreAbsent) {
  const json a = answer_of(scene({{"fields", {"back_colors", "colors"}}}, false));
  for (const json& o : a["objects"]) {
    EXPECT_FALSE(o.contains("back_colors"));
    EXPECT_TRUE(o.contains("colors"));
  }
}

TEST(VertexAnswer, EmptyFieldsSendNamesAndCountsOnly) {
  const json a = answer_of(scene({{"encoding", "base64-unorm8"}, {"fields", json::array()}}));
  EXPECT_EQ(a, json::parse(R"({"objects":[{"name":"quad","vertex_count":6},
      {"name":"box","vertex_count":24},{"name":"given","vertex_count":3}]})"));
}

// ---------------------------------------------------------------------------------------------
// base64-unorm8

TEST(VertexAnswer, Unorm8IsTheFloatAnswerConvertedByGlsFormula) {
  json s = scene({{"encoding", "base64-f32"}});
  // Colours that are not all 0 or 1: a dim, coloured light, emission and mesh colours tracked.
  s["lights"][0]["diffuse"] = {0.37, 0.61, 0.23};
  s["objects"][2]["mesh"]["colors"] = {0.1, 0.5, 0.9, 0.7, 0.2, 0.3, 0.4, 0.6, 0.8};
  s["objects"][2]["color_material"] = "ambient_and_diffuse";
  const json f32 = answer_of(s);
  s["vertex_output"]["encoding"] = "base64-unorm8";
  const json u8 = answer_of(s);
  size_t distinct = 0;
  for (size_t i = 0; i < f32["objects"].size(); ++i) {
    const json& f = f32["objects"][i];
    const json& u = u8["objects"][i];
    const size_t n = f["vertex_count"].get<size_t>();
    for (const char* key : {"colors", "back_colors"}) {
      const std::vector<float> floats = decoded_floats(f[key]);
      const std::vector<uint8_t> bytes = decoded(u[key]);
      ASSERT_EQ(floats.size(), 4 * n) << key;
      ASSERT_EQ(bytes.size(), 4 * n) << key;  // RGBA8: 4 bytes per vertex
      for (size_t k = 0; k < bytes.size(); ++k) {
        EXPECT_EQ(int(bytes[k]), int(gl_unorm8(floats[k]))) << key << "[" << k << "] " << floats[k];
        distinct += bytes[k] != 0 && bytes[k] != 255;
      }
    }
    // The other arrays are base64-f32's, the same bytes.
    for (const char* key : {"positions", "normals", "indices", "source_vertex"}) {
      EXPECT_EQ(u.contains(key), f.contains(key)) << key;
      if (f.contains(key)) {
        EXPECT_EQ(u[key], f[key]) << key;
      }
    }
  }
  EXPECT_GT(distinct, 20u);  // the scene does reach values between the ends
}

TEST(VertexAnswer, Unorm8RoundsAsApiMdSays) {
  // The edges, written out by hand as well as by the formula: clamped to [0,1], c * 255 in
  // float, halves up (0.5/255 * 255 is exactly 0.5 in float, and goes to 1, where round-half-
  // even would give 0; 2.5/255 goes to 3, not 2), and the float just below a half down (the
  // trap of adding 0.5 in float, which rounds 0.49999997 + 0.5 up to 1). NaN is 0.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const struct {
    float c;
    int byte;
  } cases[] = {{0.0f, 0},
               {-0.0f, 0},
               {1.0f, 255},
               {0.5f, 128},  // 127.5
               {0.5f / 255.0f, 1},
               {std::nextafter(0.5f / 255.0f, 0.0f), 0},
               {std::nextafter(0.5f / 255.0f, 1.0f), 1},
               {1.0f / 255.0f, 1},
               {1.5f / 255.0f, 2},
               {2.5f / 255.0f, 3},
               {254.5f / 255.0f, 255},
               {std::nextafter(1.0f, 0.0f), 255},
               {std::numeric_limits<float>::denorm_min(), 0},
               {-1.0f, 0},
               {2.0f, 255},
               {inf, 255},
               {-inf, 0},
               {nan, 0},
               {-nan, 0}};
  const size_t n = std::size(cases);
  std::vector<ObjectVertexColors> objects(1);
  ObjectVertexColors& o = objects[0];
  o.name = "edges";
  o.mesh = mesh_of_size(std::vector<float>(3 * ((n + 3) / 4), 0.0f));
  o.colors.assign(4 * o.mesh->vertex_count(), 0.0f);
  for (size_t i = 0; i < n; ++i) o.colors[i] = cases[i].c;
  const json a = json::parse(
      vertex_colors_json(objects, VertexEncoding::base64_unorm8, false, VertexFields::all()));
  const std::vector<uint8_t> bytes = decoded(a["objects"][0]["colors"]);
  ASSERT_EQ(bytes.size(), o.colors.size());
  for (size_t i = 0; i < n; ++i) {
    EXPECT_EQ(int(bytes[i]), cases[i].byte) << "c = " << cases[i].c << " (case " << i << ")";
    EXPECT_EQ(int(bytes[i]), int(gl_unorm8(cases[i].c))) << "c = " << cases[i].c;
  }
}

TEST(VertexAnswer, Unorm8OfANanColourThatLightingMadeIsZero) {
  // The clamp of the lighting (glm::clamp, min(max(c, 0), 1)) lets NaN through, and NaN is
  // reachable: material colours are not clamped on input (GL does not), so a huge ambient and a
  // huge negative diffuse under two lights sum to inf - inf.
  const json s = json::parse(R"({"lighting":{"ambient":[1,1,1,1]},
      "lights":[{"ambient":[1,1,1,1]},{"ambient":[1,1,1,1]}],
      "objects":[{"material":{"ambient":[3e38,3e38,3e38,1],"diffuse":[-3e38,-3e38,-3e38,0.5]},
                  "mesh":{"positions":[0,0,0, 1,0,0, 0,1,0],"normals":[0,0,1, 0,0,1, 0,0,1]}}]})");
  json f32 = s, u8 = s;
  f32["vertex_output"] = {{"encoding", "base64-f32"}};
  u8["vertex_output"] = {{"encoding", "base64-unorm8"}};
  const std::vector<float> floats = decoded_floats(answer_of(f32)["objects"][0]["colors"]);
  const std::vector<uint8_t> bytes = decoded(answer_of(u8)["objects"][0]["colors"]);
  ASSERT_EQ(floats.size(), 12u);
  ASSERT_EQ(bytes.size(), 12u);
  for (size_t i = 0; i < 12; ++i) {
    if (i % 4 == 3) {
      EXPECT_EQ(floats[i], 0.5f);
      EXPECT_EQ(int(bytes[i]), 128);
    } else {
      EXPECT_TRUE(std::isnan(floats[i])) << i << ": " << floats[i];
      EXPECT_EQ(int(bytes[i]), 0) << i;
    }
  }
}

TEST(VertexAnswer, Unorm8OfEveryStepAndItsNeighbours) {
  // Each k/255 and each half step (k + 0.5)/255, and the floats on either side of them.
  std::vector<float> values;
  for (int k = 0; k <= 255; ++k) {
    for (float c : {k / 255.0f, (k + 0.5f) / 255.0f}) {
      values.push_back(std::nextafter(c, -1.0f));
      values.push_back(c);
      values.push_back(std::nextafter(c, 2.0f));
    }
  }
  while (values.size() % 4) values.push_back(0.0f);
  std::vector<ObjectVertexColors> objects(1);
  ObjectVertexColors& o = objects[0];
  o.mesh = mesh_of_size(std::vector<float>(3 * values.size() / 4, 0.0f));
  o.colors.assign(values.begin(), values.end());
  const json a = json::parse(vertex_colors_json(objects, VertexEncoding::base64_unorm8, false));
  const std::vector<uint8_t> bytes = decoded(a["objects"][0]["colors"]);
  ASSERT_EQ(bytes.size(), values.size());
  for (size_t i = 0; i < values.size(); ++i)
    ASSERT_EQ(int(bytes[i]), int(gl_unorm8(values[i]))) << "c = " << values[i];
}

TEST(VertexAnswer, Unorm8OfManyVerticesJoinsItsPieces) {
  // More colours than one conversion piece (3 x 4096 bytes), not a multiple of 3 bytes.
  std::vector<ObjectVertexColors> objects(1);
  ObjectVertexColors& o = objects[0];
  const size_t n = 10'001;
  o.mesh = mesh_of_size(std::vector<float>(3 * n, 0.0f));
  o.colors.assign(4 * n, 0.0f);
  for (size_t i = 0; i < 4 * n; ++i) o.colors[i] = float((i * 37) % 1001) / 1000.0f;
  const json a = json::parse(vertex_colors_json(objects, VertexEncoding::base64_unorm8, false));
  const std::vector<uint8_t> bytes = decoded(a["objects"][0]["colors"]);
  ASSERT_EQ(bytes.size(), 4 * n);
  for (size_t i = 0; i < bytes.size(); ++i)
    ASSERT_EQ(int(bytes[i]), int(gl_unorm8(o.colors[i]))) << i;
}

// ---------------------------------------------------------------------------------------------
// Errors: 422 with the JSON Pointer of the field

TEST(VertexAnswer, BadVertexOutputIsRefusedAtItsField) {
  const struct {
    json vertex_output;
    std::string path;
    std::string message;
  } cases[] = {
      {{{"fields", "colors"}}, "/vertex_output/fields", "expected an array"},
      {{{"fields", nullptr}}, "/vertex_output/fields", "expected an array"},
      {{{"fields", json::object()}}, "/vertex_output/fields", "expected an array"},
      {{{"fields", 6}}, "/vertex_output/fields", "expected an array"},
      {{{"fields", {"colors", "colour"}}},
       "/vertex_output/fields/1",
       "fields[1] must be one of colors, back_colors, positions, normals, indices, source_vertex, "
       "got 'colour'"},
      {{{"fields", {"Colors"}}}, "/vertex_output/fields/0", "must be one of colors,"},
      {{{"fields", {"colors", 3}}}, "/vertex_output/fields/1", "expected a string"},
      {{{"fields", json::array({json::array({"colors"})})}},
       "/vertex_output/fields/0",
       "expected a string"},
      {{{"fields", {"normals", "colors", "normals"}}},
       "/vertex_output/fields/2",
       "normals is listed twice"},
      {{{"encoding", "base64-u8"}},
       "/vertex_output/encoding",
       "must be one of json, base64-f32, base64-unorm8"},
      {{{"field", {"colors"}}}, "/vertex_output/field", "field"},
  };
  for (const auto& c : cases) {
    const Answer a = request(scene(c.vertex_output));
    EXPECT_EQ(a.status, 422) << c.vertex_output.dump();
    EXPECT_EQ(a.error.code, "invalid_scene");
    EXPECT_EQ(a.error.path, c.path) << c.vertex_output.dump();
    EXPECT_NE(a.error.message.find(c.message), std::string::npos)
        << c.vertex_output.dump() << ": " << a.error.message;
    // The same error in /v1/validate.
    EXPECT_EQ(validate_request(scene(c.vertex_output).dump(), Limits{}).error.path, c.path);
  }
}

// ---------------------------------------------------------------------------------------------
// The canonical scene

TEST(VertexAnswer, ValidateShowsBothAndTheyRoundTrip) {
  const Answer v = validate_request(
      scene({{"encoding", "base64-unorm8"}, {"fields", {"source_vertex", "colors"}}}).dump(),
      Limits{});
  ASSERT_EQ(v.status, 200) << v.body;
  const json canonical = json::parse(v.body)["scene"];
  // In the answer's order, whatever the request's.
  EXPECT_EQ(canonical["vertex_output"], json::parse(R"({"encoding":"base64-unorm8",
      "color_space":"linear","fields":["colors","source_vertex"],"format":"json"})"));
  const Answer again = validate_request(canonical.dump(), Limits{});
  EXPECT_EQ(again.body, v.body);
  // The canonical scene answers as the request did.
  json request_scene =
      scene({{"encoding", "base64-unorm8"}, {"fields", {"source_vertex", "colors"}}});
  EXPECT_EQ(request(canonical).body, request(request_scene).body);

  const json empty = json::parse(
      validate_request(scene({{"fields", json::array()}}).dump(), Limits{}).body)["scene"];
  EXPECT_EQ(
      empty["vertex_output"],
      json::parse(R"({"encoding":"json","color_space":"linear","fields":[],"format":"json"})"));
}

}  // namespace
}  // namespace lightcast::api
