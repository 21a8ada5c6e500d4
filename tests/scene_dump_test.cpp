// scene_json / validate_request (POST /v1/validate): parse(dump(parse(x))) equals parse(x) field
// by field over hand-written and random scenes, the dump is a fixed point, the defaults appear in
// it (a bare light is GL_LIGHT0, worked out from the OpenGL 2.1 spec's table 6.9), and the stats
// are the counts worked out by hand. The dump's agreement with the OpenAPI schema is checked by
// tests/openapi_schema_test.py.
#include "api/scene_dump.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "api/base64.h"
#include "api/requests.h"
#include "api/scene_parser.h"

namespace lightcast::api {
namespace {

using nlohmann::json;

Scene parse_ok(const std::string& body) {
  auto result = parse_scene(body, Limits{});
  if (const auto* e = std::get_if<ApiError>(&result)) {
    ADD_FAILURE() << "unexpected error " << e->status << " at '" << e->path << "': " << e->message
                  << "\nbody: " << body.substr(0, 400);
    return Scene{};
  }
  return std::get<Scene>(std::move(result));
}

// ---------------------------------------------------------------------------------------------
// Field-by-field equality of two scenes (floats exactly; format_given is not part of the scene's
// meaning for the server, and the dump always writes the format).

#define SAME(field) EXPECT_EQ(a.field, b.field) << where << "." #field
#define PSAME(field) EXPECT_EQ(a->field, b->field) << where << "." #field

void same_material(const Material& a, const Material& b, const std::string& where) {
  SAME(ambient);
  SAME(diffuse);
  SAME(specular);
  SAME(emission);
  SAME(shininess);
}

void same_mesh(const Mesh& a, const Mesh& b, const std::string& where) {
  SAME(positions);
  SAME(indices);
  SAME(normals);
  SAME(colors);
}

void same_primitive(const Primitive& pa, const Primitive& pb, const std::string& where) {
  ASSERT_EQ(pa.index(), pb.index()) << where << " primitive type";
  if (std::holds_alternative<Sphere>(pa)) {
    const auto* a = std::get_if<Sphere>(&pa);
    const auto* b = std::get_if<Sphere>(&pb);
    PSAME(radius);
    PSAME(segments);
    PSAME(rings);
  } else if (std::holds_alternative<Torus>(pa)) {
    const auto* a = std::get_if<Torus>(&pa);
    const auto* b = std::get_if<Torus>(&pb);
    PSAME(major_radius);
    PSAME(minor_radius);
    PSAME(segments);
    PSAME(rings);
  } else if (std::holds_alternative<Cylinder>(pa)) {
    const auto* a = std::get_if<Cylinder>(&pa);
    const auto* b = std::get_if<Cylinder>(&pb);
    PSAME(radius);
    PSAME(height);
    PSAME(segments);
    PSAME(caps);
  } else if (std::holds_alternative<Cone>(pa)) {
    const auto* a = std::get_if<Cone>(&pa);
    const auto* b = std::get_if<Cone>(&pb);
    PSAME(radius);
    PSAME(height);
    PSAME(segments);
    PSAME(caps);
  } else if (std::holds_alternative<Plane>(pa)) {
    const auto* a = std::get_if<Plane>(&pa);
    const auto* b = std::get_if<Plane>(&pb);
    PSAME(size);
    PSAME(resolution);
  } else if (std::holds_alternative<Box>(pa)) {
    const auto* a = std::get_if<Box>(&pa);
    const auto* b = std::get_if<Box>(&pb);
    PSAME(size);
  } else {
    const auto* a = std::get_if<FunctionSurface>(&pa);
    const auto* b = std::get_if<FunctionSurface>(&pb);
    PSAME(z);
    PSAME(x_range);
    PSAME(y_range);
    PSAME(resolution);
  }
}

void same_scene(const Scene& a, const Scene& b) {
  std::string where = "camera";
  SAME(camera.position);
  SAME(camera.target);
  SAME(camera.up);
  SAME(camera.view_matrix);
  SAME(camera.projection);
  SAME(camera.fov_y);
  SAME(camera.height);
  SAME(camera.near);
  SAME(camera.far);
  SAME(camera.projection_matrix);
  where = "image";
  SAME(image.width);
  SAME(image.height);
  SAME(image.background);
  SAME(image.samples);
  ASSERT_EQ(a.image.region.has_value(), b.image.region.has_value());
  if (a.image.region) {
    SAME(image.region->x0);
    SAME(image.region->y0);
    SAME(image.region->x1);
    SAME(image.region->y1);
  }
  where = "scene";
  SAME(output.format);
  SAME(output.bit_depth);
  SAME(output.color_space);
  SAME(output.quality);
  SAME(vertex_color_space);
  SAME(lighting.model);
  SAME(lighting.ambient);
  SAME(lighting.local_viewer);
  SAME(lighting.two_side);
  SAME(lighting.separate_specular);
  SAME(shading);
  SAME(interpolation);
  SAME(vertex_encoding);
  SAME(vertex_fields.bits);
  ASSERT_EQ(a.lights.size(), b.lights.size());
  for (size_t i = 0; i < a.lights.size(); ++i) {
    where = "lights[" + std::to_string(i) + "]";
    SAME(lights[i].position);
    SAME(lights[i].ambient);
    SAME(lights[i].diffuse);
    SAME(lights[i].specular);
    SAME(lights[i].spot_direction);
    SAME(lights[i].spot_exponent);
    SAME(lights[i].spot_cutoff);
    SAME(lights[i].attenuation.constant);
    SAME(lights[i].attenuation.linear);
    SAME(lights[i].attenuation.quadratic);
    SAME(lights[i].space);
  }
  ASSERT_EQ(a.materials.size(), b.materials.size());
  for (const auto& [name, m] : a.materials) {
    ASSERT_TRUE(b.materials.count(name)) << "material " << name;
    same_material(m, b.materials.at(name), "materials." + name);
  }
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (size_t i = 0; i < a.objects.size(); ++i) {
    const Object& oa = a.objects[i];
    const Object& ob = b.objects[i];
    where = "objects[" + std::to_string(i) + "]";
    SAME(objects[i].name);
    SAME(objects[i].model);
    SAME(objects[i].color_material);
    SAME(objects[i].shading);
    SAME(objects[i].interpolation);
    SAME(objects[i].flat_color);
    SAME(objects[i].front_face);
    SAME(objects[i].cull);
    SAME(objects[i].normals.mode);
    SAME(objects[i].normals.weighting);
    SAME(objects[i].normals.crease_angle);
    SAME(objects[i].normals.smoothing_groups);
    same_material(oa.material, ob.material, where + ".material");
    same_material(oa.back_material, ob.back_material, where + ".back_material");
    ASSERT_EQ(oa.geometry.index(), ob.geometry.index()) << where;
    if (const auto* m = std::get_if<Mesh>(&oa.geometry)) {
      same_mesh(*m, std::get<Mesh>(ob.geometry), where + ".mesh");
    } else if (const auto* f = std::get_if<FileGeometry>(&oa.geometry)) {
      const auto& g = std::get<FileGeometry>(ob.geometry);
      EXPECT_EQ(f->format, g.format) << where;
      EXPECT_EQ(f->data, g.data) << where;
      EXPECT_EQ(f->part, g.part) << where;
    } else {
      same_primitive(std::get<Primitive>(oa.geometry), std::get<Primitive>(ob.geometry), where);
    }
  }
}

#undef SAME
#undef PSAME

// parse(dump(s)) == s, and the dump of that is the same text.
void expect_round_trip(const std::string& body) {
  const Scene first = parse_ok(body);
  const std::string dump = scene_json(first);
  ASSERT_TRUE(json::accept(dump)) << dump.substr(0, 400);
  const Scene second = parse_ok(dump);
  same_scene(first, second);
  EXPECT_EQ(scene_json(second), dump);
}

json dump_of(const std::string& body) {
  return json::parse(scene_json(parse_ok(body)));
}

// ---------------------------------------------------------------------------------------------
// Defaults and canonical forms, expected values from API.md and the OpenGL defaults

TEST(SceneDump, BareLightIsGlLight0AndEmptySceneHasEveryDefault) {
  const json s = dump_of(R"({"lights":[{}],"objects":[]})");
  const json light = s["lights"][0];
  EXPECT_EQ(light["position"], json({0, 0, 1, 0}));
  EXPECT_EQ(light["ambient"], json({0, 0, 0, 1}));
  EXPECT_EQ(light["diffuse"], json({1, 1, 1, 1}));
  EXPECT_EQ(light["specular"], json({1, 1, 1, 1}));
  EXPECT_EQ(light["spot_direction"], json({0, 0, -1}));
  EXPECT_EQ(light["spot_exponent"], 0);
  EXPECT_EQ(light["spot_cutoff"], 180);
  EXPECT_EQ(light["attenuation"], json({{"constant", 1}, {"linear", 0}, {"quadratic", 0}}));
  EXPECT_EQ(light["space"], "world");
  EXPECT_FALSE(light.contains("type"));

  EXPECT_EQ(s["camera"], json::parse(R"({"position":[0,0,5],"target":[0,0,0],"up":[0,1,0],
      "projection":"perspective","fov_y":45,"near":0.1,"far":1000})"));
  EXPECT_EQ(s["image"], json::parse(R"({"width":640,"height":480,"background":[0,0,0,1],
      "samples":1,"region":null})"));
  EXPECT_EQ(s["output"], json::parse(R"({"format":"png","bit_depth":8,"color_space":"linear",
      "quality":null,"passes":["color"],"animated":false,"frame_delay_ms":100,"loops":0})"));
  EXPECT_EQ(s["lighting"], json::parse(R"({"model":"opengl","ambient":[0.2,0.2,0.2,1],
      "local_viewer":false,"two_side":false,"separate_specular":false})"));
  EXPECT_EQ(s["shading"], "gouraud");
  EXPECT_EQ(s["interpolation"], "perspective");
  EXPECT_EQ(s["vertex_output"], json::parse(R"({"encoding":"json","color_space":"linear",
      "fields":["colors","back_colors","positions","normals","indices","source_vertex"],
      "format":"json"})"));
  EXPECT_EQ(s["materials"], json::object());
  EXPECT_EQ(s["objects"], json::array());
}

TEST(SceneDump, ObjectDefaultsAndNamedMaterialInlined) {
  const json s = dump_of(R"({"materials":{"red":{"diffuse":[1,0,0]}},
      "objects":[{"mesh":{"positions":[0,0,0, 1,0,0, 0,1,0],"colors":[1,0,0, 0,1,0, 0,0,1]},
                  "material":"red"}]})");
  const json o = s["objects"][0];
  EXPECT_EQ(o["name"], "object0");
  // RGB colours became RGBA with alpha 1; no indices: a triangle list.
  EXPECT_EQ(o["mesh"], json::parse(R"({"positions":[0,0,0,1,0,0,0,1,0],
      "colors":[1,0,0,1, 0,1,0,1, 0,0,1,1]})"));
  EXPECT_EQ(o["transform"], json({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}));
  const json red = json::parse(R"({"ambient":[0.2,0.2,0.2,1],"diffuse":[1,0,0,1],
      "specular":[0,0,0,1],"emission":[0,0,0,1],"shininess":0})");
  EXPECT_EQ(o["material"], red);
  EXPECT_EQ(o["back_material"], red);  // default: the same as material
  EXPECT_EQ(s["materials"]["red"], red);
  EXPECT_EQ(o["normals"], json::parse(R"({"mode":"auto","weighting":"uniform",
      "crease_angle":null,"smoothing_groups":null})"));
  EXPECT_EQ(o["color_material"], "none");
  EXPECT_EQ(o["shading"], nullptr);
  EXPECT_EQ(o["interpolation"], nullptr);
  EXPECT_EQ(o["flat_color"], "average");
  EXPECT_EQ(o["front_face"], "ccw");
  EXPECT_EQ(o["cull"], "none");
}

TEST(SceneDump, LightSugarInOpenGlForm) {
  const json s = dump_of(R"({"lights":[{"type":"directional","direction":[1,2,3]},
      {"type":"point","position":[4,5,6]},{"type":"spot","position":[0,1,0],"spot_cutoff":30}],
      "objects":[]})");
  EXPECT_EQ(s["lights"][0]["position"], json({-1, -2, -3, 0}));  // position = -direction, w 0
  EXPECT_EQ(s["lights"][1]["position"], json({4, 5, 6, 1}));     // 3 numbers: w = 1
  EXPECT_EQ(s["lights"][2]["position"], json({0, 1, 0, 1}));
  EXPECT_EQ(s["lights"][2]["spot_cutoff"], 30);
}

TEST(SceneDump, CameraKeepsTheFormGiven) {
  const json v = dump_of(
      R"({"camera":{"view_matrix":[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,-3,1],"projection":"orthographic",
      "height":4,"near":-2,"far":9},"objects":[]})");
  EXPECT_EQ(v["camera"], json::parse(R"({"view_matrix":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,-3,1],
      "projection":"orthographic","height":4,"near":-2,"far":9})"));
  const json p = dump_of(R"({"camera":{"projection_matrix":[2,0,0,0, 0,2,0,0, 0,0,-1,-1, 0,0,-1,0]},
      "objects":[]})");
  EXPECT_EQ(p["camera"], json::parse(R"({"position":[0,0,5],"target":[0,0,0],"up":[0,1,0],
      "projection_matrix":[2,0,0,0,0,2,0,0,0,0,-1,-1,0,0,-1,0]})"));
}

TEST(SceneDump, TransformPartsBecomeTheMatrix) {
  // T * S with T = translate(1,2,3), S = scale(2,3,4): column-major [2,0,0,0, 0,3,0,0, 0,0,4,0,
  // 1,2,3,1].
  const json s = dump_of(R"({"objects":[{"primitive":{"type":"box"},
      "transform":{"translate":[1,2,3],"scale":[2,3,4]}}]})");
  EXPECT_EQ(s["objects"][0]["transform"], json({2, 0, 0, 0, 0, 3, 0, 0, 0, 0, 4, 0, 1, 2, 3, 1}));
  EXPECT_EQ(s["objects"][0]["primitive"], json::parse(R"({"type":"box","size":[1,1,1]})"));
}

TEST(SceneDump, PrimitiveDefaultsFilledIn) {
  const json s =
      dump_of(R"({"objects":[{"primitive":{"type":"sphere"}},{"primitive":{"type":"torus"}},
      {"primitive":{"type":"cone"}},{"primitive":{"type":"plane"}},{"primitive":{"type":"function"}}]})");
  EXPECT_EQ(s["objects"][0]["primitive"],
            json::parse(R"({"type":"sphere","radius":1,"segments":64,"rings":32})"));
  EXPECT_EQ(
      s["objects"][1]["primitive"],
      json::parse(
          R"({"type":"torus","major_radius":1,"minor_radius":0.25,"segments":64,"rings":32})"));
  EXPECT_EQ(s["objects"][2]["primitive"],
            json::parse(R"({"type":"cone","radius":1,"height":2,"segments":64,"caps":true})"));
  EXPECT_EQ(s["objects"][3]["primitive"],
            json::parse(R"({"type":"plane","size":[2,2],"resolution":[1,1]})"));
  EXPECT_EQ(s["objects"][4]["primitive"], json::parse(R"json({"type":"function","z":"sin(x)*cos(y)",
      "x":[-3,3],"y":[-3,3],"resolution":[128,128]
})json"));
}

TEST(SceneDump, FloatsAreTheShortestTextOfTheFloat) {
  // 0.1 is stored as the float 0.100000001490116...; its shortest float text is "0.1". The
  // largest float is the exception: its shortest text 3.4028235e+38 is over it as a double.
  const std::string dump = scene_json(parse_ok(R"({"image":{"background":[0.1,-0.0,1e-40,3.4e38]},
      "lights":[{"diffuse":[3.4028234663852886e38,-3.4028234663852886e38,0]}],"objects":[]})"));
  EXPECT_NE(dump.find(R"("background":[0.1,-0.0,1e-40,3.4e+38])"), std::string::npos) << dump;
  EXPECT_NE(dump.find(R"("diffuse":[3.4028234663852886e+38,-3.4028234663852886e+38,0,1])"),
            std::string::npos)
      << dump;
}

TEST(SceneDump, ShortestFloatTextReadsBackAsTheSameFloatThroughADouble) {
  // The parser reads a double and rounds it to float; the dump relies on that giving back the
  // float whose shortest text it wrote. Checked on random bit patterns of every exponent.
  std::mt19937 rng(7);
  for (int i = 0; i < 2000000; ++i) {
    const uint32_t bits = rng();
    float f;
    std::memcpy(&f, &bits, 4);
    if (!std::isfinite(f)) continue;
    char buf[32];
    const auto end = std::to_chars(buf, buf + sizeof buf, f).ptr;
    double d = 0;
    std::from_chars(buf, end, d);
    ASSERT_EQ(static_cast<float>(d), f) << std::string(buf, end);
  }
}

TEST(SceneDump, LargeMeshIsWrittenAsBase64AndRoundTrips) {
  // 30000 vertices * 3 = 90000 numbers > kDumpInlineMeshNumbers: every array as *_b64.
  json positions = json::array();
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-10, 10);
  for (int i = 0; i < 90000; ++i) positions.push_back(double(u(rng)));
  const std::string body = json{{"objects", {{{"mesh", {{"positions", positions}}}}}}}.dump();
  const json s = dump_of(body);
  const json& mesh = s["objects"][0]["mesh"];
  ASSERT_TRUE(mesh.contains("positions_b64"));
  EXPECT_FALSE(mesh.contains("positions"));
  EXPECT_EQ(mesh["positions_b64"].get<std::string>().size(),
            90000 * 4 / 3 * 4);  // 4 chars per 3 bytes
  expect_round_trip(body);
}

TEST(SceneDump, EmptyIndicesOfAVertexCountNoMultipleOfThreeAreKept) {
  // The parser takes "indices": [] as no triangles; without indices 4 vertices are refused.
  expect_round_trip(
      R"({"objects":[{"mesh":{"positions":[0,0,0, 1,0,0, 0,1,0, 1,1,0],"indices":[]}}]})");
}

TEST(SceneDump, StatsCountedByHand) {
  // A box is 12 triangles (2 per face); the mesh 2 triangles of 4 vertices; the region 10 x 20
  // pixels at 4 samples.
  const Scene s = parse_ok(R"({"image":{"width":64,"height":48,"samples":4,"region":[2,3,12,23]},
      "lights":[{},{}],"materials":{"a":{},"b":{},"c":{}},
      "objects":[{"primitive":{"type":"box"}},
                 {"mesh":{"positions":[0,0,0, 1,0,0, 1,1,0, 0,1,0],"indices":[0,1,2, 0,2,3]}},
                 {"file":{"format":"obj","part":"f"}}]})");
  EXPECT_EQ(json::parse(scene_stats_json(s)), json::parse(R"({"objects":3,"meshes":1,"primitives":1,
      "files":1,"lights":2,"materials":3,"input_vertices":4,"triangles":14,"pixels":200,"samples":4,
      "rays":800})"));
}

TEST(ValidateRequest, AnswersValidSceneAndStatsOrTheParsersError) {
  const Answer ok = validate_request(R"({"objects":[]})", Limits{});
  ASSERT_EQ(ok.status, 200) << ok.body;
  EXPECT_EQ(ok.content_type, "application/json");
  const json a = json::parse(ok.body);
  EXPECT_EQ(a["valid"], true);
  EXPECT_EQ(a["scene"], json::parse(scene_json(parse_ok(R"({"objects":[]})"))));
  EXPECT_EQ(a["stats"]["pixels"], 640 * 480);

  const Answer bad = validate_request(R"({"objects":[],"lights":[{"spot_cutoff":95}]})", Limits{});
  EXPECT_EQ(bad.status, 422);
  EXPECT_EQ(json::parse(bad.body)["error"]["path"], "/lights/0/spot_cutoff");
  EXPECT_EQ(bad.error.path, "/lights/0/spot_cutoff");

  EXPECT_EQ(validate_request("{\"objects\":[", Limits{}).status, 400);
  Limits small;
  small.max_lights = 1;
  EXPECT_EQ(validate_request(R"({"objects":[],"lights":[{},{}]})", small).status, 413);
}

// ---------------------------------------------------------------------------------------------
// Random scenes: every form the parser accepts, chosen at random, kept valid by construction.

class RandomScene {
 public:
  explicit RandomScene(uint32_t seed) : rng_(seed) {}

  json make() {
    json s = json::object();
    if (coin()) s["camera"] = camera();
    if (coin()) s["image"] = image();
    if (coin()) s["output"] = output();
    if (coin()) {
      json l = json::object();
      if (coin()) l["model"] = pick({"opengl", "lecture"});
      if (coin()) l["ambient"] = color();
      for (const char* k : {"local_viewer", "two_side", "separate_specular"})
        if (coin()) l[k] = coin();
      s["lighting"] = l;
    }
    if (coin()) s["shading"] = pick({"flat", "gouraud", "phong"});
    if (coin()) s["interpolation"] = pick({"perspective", "screen"});
    if (coin()) {
      json v = json::object();
      if (coin()) v["encoding"] = pick({"json", "base64-f32", "base64-unorm8"});
      if (coin()) v["color_space"] = pick({"linear", "srgb"});
      if (coin()) {
        // Any subset, in any order.
        std::vector<std::string> fields = {"colors",  "back_colors", "positions",
                                           "normals", "indices",     "source_vertex"};
        std::shuffle(fields.begin(), fields.end(), rng_);
        fields.resize(range(0, 6));
        v["fields"] = fields;
      }
      s["vertex_output"] = v;
    }
    if (coin()) {
      s["lights"] = json::array();
      for (int i = int(range(0, 4)); i > 0; --i) s["lights"].push_back(light());
    }
    std::vector<std::string> names;
    if (coin()) {
      s["materials"] = json::object();
      for (int i = int(range(0, 3)); i > 0; --i) {
        names.push_back("m" + std::to_string(i) + (coin() ? "/~x" : ""));
        s["materials"][names.back()] = material();
      }
    }
    s["objects"] = json::array();
    for (int i = int(range(0, 4)); i > 0; --i) s["objects"].push_back(object(names));
    return s;
  }

 private:
  bool coin() { return rng_() & 1; }
  int64_t range(int64_t lo, int64_t hi) {
    return std::uniform_int_distribution<int64_t>(lo, hi)(rng_);
  }
  std::string pick(std::initializer_list<const char*> names) {
    auto it = names.begin();
    std::advance(it, range(0, int64_t(names.size()) - 1));
    return *it;
  }
  // A float as a double (exact), of every kind: small integers, fractions, huge, tiny, -0.
  double number(float lo = -1000, float hi = 1000) {
    switch (range(0, 5)) {
      case 0:
        return double(range(int64_t(lo), int64_t(hi)));
      case 1: {
        const float f = std::uniform_real_distribution<float>(lo, hi)(rng_);
        return double(f);
      }
      default: {
        const float f = std::uniform_real_distribution<float>(lo, hi)(rng_);
        return double(float(f / 7.0f));
      }
    }
  }
  // Floats at the edges: the largest, denormal, tiny, negative zero.
  double special() {
    static const double values[] = {3.4028234663852886e38,
                                    -3.4e38,
                                    1.401298464324817e-45,
                                    1e-40,
                                    -1e-30,
                                    -0.0,
                                    0.1,
                                    16777217.0};
    return values[range(0, 7)];
  }
  double positive(float hi = 10) {
    const double d = number(0.001f, hi);
    return d > 0 ? d : 0.5;
  }
  json vec(int n, float lo = -100, float hi = 100) {
    json v = json::array();
    for (int i = 0; i < n; ++i) v.push_back(number(lo, hi));
    return v;
  }
  json nonzero_vec3() {
    json v = vec(3);
    if (v[0] == 0.0 && v[1] == 0.0 && v[2] == 0.0) v[2] = 1.0;
    return v;
  }
  json color() { return vec(coin() ? 3 : 4, 0, 1); }
  json matrix(bool invertible) {
    json m = json::array();
    // Invertible: a diagonal of at least 1 (and a translation), far from the parser's
    // determinant threshold. Otherwise any numbers: a model matrix may be singular.
    for (int i = 0; i < 16; ++i) {
      m.push_back(invertible ? (i % 5 == 0 ? 1.0 + positive() : 0.0)
                  : coin()   ? number()
                             : special());
    }
    if (invertible) {
      m[12] = number(), m[13] = number(), m[14] = number();  // translation: still invertible
    }
    return m;
  }

  json camera() {
    json c = json::object();
    if (coin()) {
      c["view_matrix"] = matrix(true);
    } else {
      // Position above the xy plane looking at the origin: never parallel to up (0,1,0) or +z
      // would be for a view straight down, which x, y != 0 rule out.
      if (coin()) c["position"] = {number(1, 10), number(1, 10), number(1, 10)};
      if (coin()) c["target"] = {0, 0, 0};
      if (coin()) c["up"] = {0, 1, 0};
    }
    switch (range(0, 2)) {
      case 0:
        if (coin()) c["projection"] = "perspective";
        if (coin()) c["fov_y"] = number(1, 170);
        if (coin()) {
          c["near"] = positive(1);
          c["far"] = c["near"].get<double>() + positive(1000);
        }
        break;
      case 1:
        c["projection"] = "orthographic";
        if (coin()) c["height"] = positive();
        if (coin()) {
          c["near"] = number(-10, 10);
          c["far"] = c["near"].get<double>() + positive(100);
        }
        break;
      default:
        c["projection_matrix"] = matrix(true);
    }
    return c;
  }
  json image() {
    json im = json::object();
    const int64_t w = range(1, 64), h = range(1, 64);
    if (coin()) im["width"] = w;
    if (coin()) im["height"] = h;
    const int64_t W = im.contains("width") ? w : 640, H = im.contains("height") ? h : 480;
    if (coin()) im["background"] = color();
    if (coin()) im["samples"] = range(1, 16);
    if (coin()) {
      const int64_t x0 = range(0, W - 1), y0 = range(0, H - 1);
      im["region"] = {x0, y0, range(x0 + 1, W), range(y0 + 1, H)};
    } else if (coin()) {
      im["region"] = nullptr;
    }
    return im;
  }
  json output() {
    json o = json::object();
    const std::string f = pick({"png", "jpeg", "tiff", "exr", "webp", "none"});
    if (f != "none") o["format"] = f;
    if (coin() && f != "exr") o["color_space"] = pick({"linear", "srgb"});
    if (coin() && (f == "jpeg" || f == "webp" || f == "none")) o["quality"] = range(1, 100);
    if (coin()) {
      if (f == "jpeg" || f == "webp")
        o["bit_depth"] = 8;
      else if (f == "exr")
        o["bit_depth"] = coin() ? 16 : 32;
      else
        o["bit_depth"] = coin() ? 8 : 16;
    }
    return o;
  }
  json light() {
    json l = json::object();
    const std::string type = pick({"gl", "directional", "point", "spot"});
    if (type != "gl") l["type"] = type;
    if (type == "directional") {
      if (coin()) l["direction"] = nonzero_vec3();
    } else if (coin()) {
      json p = vec(coin() ? 3 : 4);
      if (type != "gl" && p.size() == 4 && p[3] == 0.0) p[3] = 1.0;
      l["position"] = p;
    }
    for (const char* k : {"ambient", "diffuse", "specular"})
      if (coin()) l[k] = color();
    if (type == "gl" || type == "spot") {
      if (coin()) l["spot_direction"] = nonzero_vec3();
      if (coin()) l["spot_exponent"] = number(0, 128);
      if (type == "spot") {
        l["spot_cutoff"] = number(0, 90);
      } else if (coin()) {
        l["spot_cutoff"] = coin() ? 180.0 : number(0, 90);
      }
    }
    if (coin()) {
      json a = json::object();
      if (coin()) a["constant"] = positive();
      if (coin()) a["linear"] = number(0, 1);
      if (coin()) a["quadratic"] = number(0, 1);
      l["attenuation"] = a;
    }
    if (coin()) l["space"] = pick({"world", "eye"});
    return l;
  }
  json material() {
    json m = json::object();
    for (const char* k : {"ambient", "diffuse", "specular", "emission"})
      if (coin()) m[k] = color();
    if (coin()) m["shininess"] = number(0, 128);
    return m;
  }
  json material_ref(const std::vector<std::string>& names) {
    if (!names.empty() && coin()) return names[size_t(range(0, int64_t(names.size()) - 1))];
    return material();
  }
  template <class T>
  std::string b64(const std::vector<T>& values) {
    return base64_encode(values.data(), values.size() * sizeof(T));
  }
  json mesh(size_t& triangles, bool& has_normals) {
    const size_t vertices = size_t(range(0, 12)) * 3 + (rng_() % 50 == 0 ? 30000 : 0);
    std::vector<float> positions, normals, colors;
    for (size_t i = 0; i < 3 * vertices; ++i)
      positions.push_back(float(rng_() % 8 == 0 ? special() : number(-10, 10)));
    json m = json::object();
    const bool base64 = coin();
    auto put = [&](const char* name, const auto& values) {
      if (base64) {
        m[std::string(name) + "_b64"] = b64(values);
      } else {
        m[name] = values;
      }
    };
    put("positions", positions);
    triangles = vertices / 3;
    if (vertices > 0 && coin()) {
      std::vector<uint32_t> indices;
      // At least one: "indices": [] is refused by nothing, yet read as a triangle list (see
      // EmptyIndicesOfAVertexCountNoMultipleOfThreeAreKept).
      triangles = size_t(range(1, 20));
      for (size_t i = 0; i < 3 * triangles; ++i)
        indices.push_back(uint32_t(range(0, int64_t(vertices) - 1)));
      put("indices", indices);
    }
    has_normals = coin();
    if (has_normals) {
      for (size_t i = 0; i < 3 * vertices; ++i) normals.push_back(float(number(-1, 1)));
      put("normals", normals);
    }
    if (coin()) {
      const size_t n = coin() ? 3 : 4;
      for (size_t i = 0; i < n * vertices; ++i) colors.push_back(float(number(0, 1)));
      put("colors", colors);
    }
    return m;
  }
  json primitive() {
    json p = json::object();
    const std::string type =
        pick({"sphere", "torus", "cylinder", "cone", "plane", "box", "function"});
    p["type"] = type;
    auto count = [&](const char* k, int lo) {
      if (coin()) p[k] = range(lo, 40);
    };
    auto res = [&]() {
      if (coin()) p["resolution"] = {range(1, 20), range(1, 20)};
    };
    if (type == "sphere") {
      if (coin()) p["radius"] = positive();
      count("segments", 3), count("rings", 2);
    } else if (type == "torus") {
      if (coin()) p["major_radius"] = positive();
      if (coin()) p["minor_radius"] = positive();
      count("segments", 3), count("rings", 2);
    } else if (type == "cylinder" || type == "cone") {
      if (coin()) p["radius"] = positive();
      if (coin()) p["height"] = positive();
      count("segments", 3);
      if (coin()) p["caps"] = coin();
    } else if (type == "plane") {
      if (coin()) p["size"] = {positive(), positive()};
      res();
    } else if (type == "box") {
      if (coin()) p["size"] = {positive(), positive(), positive()};
    } else {
      if (coin()) p["z"] = pick({"x*y", "sin(x)+cos(y)", "x^2 - y^2 / 3"});
      if (coin()) p["x"] = {number(-10, -1), number(1, 10)};
      if (coin()) p["y"] = {number(-10, -1), number(1, 10)};
      res();
    }
    return p;
  }
  json object(const std::vector<std::string>& names) {
    json o = json::object();
    if (coin()) o["name"] = coin() ? "o\"bj\\ \xc3\xa9" : "plain";
    size_t triangles = 0;
    bool has_normals = false;
    const int kind = int(range(0, 2));
    if (kind == 0) {
      o["mesh"] = mesh(triangles, has_normals);
    } else if (kind == 1) {
      o["primitive"] = primitive();
    } else {
      o["file"] = {{"format", pick({"obj", "ply", "stl", "gltf", "glb"})}};
      if (coin()) {
        o["file"]["data"] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
      } else {
        o["file"]["part"] = "part" + std::to_string(range(0, 9));
      }
    }
    switch (range(0, 2)) {
      case 0:
        o["transform"] = matrix(false);
        break;
      case 1: {
        json t = json::object();
        if (coin()) t["translate"] = vec(3);
        if (coin()) t["rotate"] = {number(-360, 360), 0, 0, 1};
        if (coin()) t["scale"] = vec(3, -5, 5);
        o["transform"] = t;
        break;
      }
      default:
        break;
    }
    if (coin()) o["material"] = material_ref(names);
    if (coin()) o["back_material"] = material_ref(names);
    if (coin()) {
      json n = json::object();
      if (coin()) {
        std::vector<const char*> modes = {"auto", "smooth", "faceted"};
        if (kind == 1) modes.push_back("analytic");
        if (kind != 0 || has_normals) modes.push_back("given");
        n["mode"] = modes[size_t(range(0, int64_t(modes.size()) - 1))];
      }
      if (coin()) n["weighting"] = pick({"uniform", "area", "angle"});
      if (coin()) n["crease_angle"] = coin() ? json(nullptr) : json(number(0, 180));
      if (kind == 0 && coin()) {
        json g = json::array();
        for (size_t i = 0; i < triangles; ++i) g.push_back(range(0, 0xFFFFFFFFll));
        n["smoothing_groups"] = g;
      } else if (coin()) {
        n["smoothing_groups"] = nullptr;
      }
      o["normals"] = n;
    }
    if (coin())
      o["color_material"] =
          pick({"none", "ambient", "diffuse", "ambient_and_diffuse", "specular", "emission"});
    if (coin()) o["shading"] = coin() ? json(nullptr) : json(pick({"flat", "gouraud", "phong"}));
    if (coin()) o["interpolation"] = coin() ? json(nullptr) : json(pick({"perspective", "screen"}));
    if (coin()) o["flat_color"] = pick({"average", "provoking"});
    if (coin()) o["front_face"] = pick({"ccw", "cw"});
    if (coin()) o["cull"] = pick({"none", "back", "front"});
    return o;
  }

  std::mt19937 rng_;
};

TEST(SceneDump, RandomScenesRoundTrip) {
  for (uint32_t seed = 1; seed <= 400; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const std::string body = RandomScene(seed).make().dump();
    expect_round_trip(body);
    if (HasFatalFailure()) return;
  }
}

TEST(SceneDump, ExampleScenesRoundTrip) {
  for (const char* name : {"function-surface", "lit-sphere", "nonuniform-scale", "normals-modes",
                           "shading-modes", "spotlight-plane", "two-sided"}) {
    SCOPED_TRACE(name);
    std::ifstream in(std::string(LIGHTCAST_SOURCE_DIR) + "/examples/" + name + ".json");
    ASSERT_TRUE(in) << name;
    const std::string body((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    expect_round_trip(body);
  }
}

}  // namespace
}  // namespace lightcast::api
