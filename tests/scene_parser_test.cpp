// parse_scene: API.md's defaults, the sugar forms, transforms, and one bad input per rule with
// the status and JSON Pointer API.md prescribes. Expected values are worked out by hand from
// API.md and the OpenGL 1.x defaults, not taken from the parser's output.
#include "api/scene_parser.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "api/api_error.h"

namespace lightcast::api {
namespace {

Scene parse_ok(const std::string& body, const Limits& limits = Limits{}) {
  auto result = parse_scene(body, limits);
  if (const auto* e = std::get_if<ApiError>(&result)) {
    ADD_FAILURE() << "unexpected error " << e->status << " at '" << e->path << "': " << e->message
                  << "\nbody: " << body.substr(0, 300);
    return Scene{};
  }
  return std::get<Scene>(std::move(result));
}

ApiError parse_fail(const std::string& body, const Limits& limits = Limits{}) {
  auto result = parse_scene(body, limits);
  if (!std::holds_alternative<ApiError>(result)) {
    ADD_FAILURE() << "expected an error for: " << body.substr(0, 300);
    return ApiError{};
  }
  return std::get<ApiError>(std::move(result));
}

template <int N>
testing::AssertionResult Same(const glm::vec<N, float>& actual, const glm::vec<N, float>& expected,
                              float tolerance = 0.0f) {
  for (int i = 0; i < N; ++i) {
    if (!(std::abs(actual[i] - expected[i]) <= tolerance)) {
      std::string a, e;
      for (int j = 0; j < N; ++j) {
        if (j) a += ", ", e += ", ";
        a += std::to_string(actual[j]);
        e += std::to_string(expected[j]);
      }
      return testing::AssertionFailure() << "(" << a << ") != (" << e << ")";
    }
  }
  return testing::AssertionSuccess();
}

testing::AssertionResult SameMatrix(const glm::mat4& actual, const glm::mat4& expected,
                                    float tolerance = 0.0f) {
  for (int c = 0; c < 4; ++c) {
    auto r = Same<4>(actual[c], expected[c], tolerance);
    if (!r) return r << " in column " << c;
  }
  return testing::AssertionSuccess();
}

// One object with the given members, in an otherwise empty scene.
std::string with_object(const std::string& members) {
  return R"({"objects":[{)" + members + "}]}";
}
const std::string kTriangle = R"("mesh":{"positions":[0,0,0, 1,0,0, 0,1,0]})";

// ---------------------------------------------------------------------------------------------
// Defaults

TEST(SceneParser, EmptySceneHasApiDefaults) {
  const Scene s = parse_ok(R"({"objects":[]})");
  // camera: gluLookAt((0,0,5), (0,0,0), (0,1,0)), perspective 45 deg, near 0.1, far 1000.
  EXPECT_TRUE(Same<3>(s.camera.position, {0, 0, 5}));
  EXPECT_TRUE(Same<3>(s.camera.target, {0, 0, 0}));
  EXPECT_TRUE(Same<3>(s.camera.up, {0, 1, 0}));
  EXPECT_FALSE(s.camera.view_matrix);
  EXPECT_EQ(s.camera.projection, ProjectionKind::perspective);
  EXPECT_EQ(s.camera.fov_y, 45.0f);
  EXPECT_EQ(s.camera.near, 0.1f);
  EXPECT_EQ(s.camera.far, 1000.0f);
  EXPECT_EQ(s.camera.height, 2.0f);
  // image: 640x480, black opaque background, one sample, whole frame.
  EXPECT_EQ(s.image.width, 640);
  EXPECT_EQ(s.image.height, 480);
  EXPECT_TRUE(Same<4>(s.image.background, {0, 0, 0, 1}));
  EXPECT_EQ(s.image.samples, 1);
  EXPECT_FALSE(s.image.region);
  // output: png, 8 bits, format not given.
  EXPECT_EQ(s.output.format, ImageFormat::png);
  EXPECT_FALSE(s.output.format_given);
  EXPECT_EQ(s.output.bit_depth, 8);
  // lighting: GL_LIGHT_MODEL_AMBIENT (0.2, 0.2, 0.2, 1), the rest GL_FALSE.
  EXPECT_EQ(s.lighting.model, LightingModel::opengl);
  EXPECT_TRUE(Same<4>(s.lighting.ambient, {0.2f, 0.2f, 0.2f, 1}));
  EXPECT_FALSE(s.lighting.local_viewer);
  EXPECT_FALSE(s.lighting.two_side);
  EXPECT_FALSE(s.lighting.separate_specular);
  EXPECT_EQ(s.shading, Shading::gouraud);
  EXPECT_EQ(s.interpolation, Interpolation::perspective);
  EXPECT_EQ(s.vertex_encoding, VertexEncoding::json);
  EXPECT_EQ(s.vertex_fields.bits, VertexFields::all().bits);
  for (unsigned f = 0; f < kVertexFieldCount; ++f) EXPECT_TRUE(s.vertex_fields.has(VertexField(f)));
  EXPECT_TRUE(s.lights.empty());
  EXPECT_TRUE(s.materials.empty());
  EXPECT_TRUE(s.objects.empty());
}

TEST(SceneParser, BareLightIsGlLight0) {
  const Scene s = parse_ok(R"({"lights":[{}],"objects":[]})");
  ASSERT_EQ(s.lights.size(), 1u);
  const Light& l = s.lights[0];
  EXPECT_TRUE(Same<4>(l.position, {0, 0, 1, 0}));
  EXPECT_TRUE(Same<4>(l.ambient, {0, 0, 0, 1}));
  EXPECT_TRUE(Same<4>(l.diffuse, {1, 1, 1, 1}));
  EXPECT_TRUE(Same<4>(l.specular, {1, 1, 1, 1}));
  EXPECT_TRUE(Same<3>(l.spot_direction, {0, 0, -1}));
  EXPECT_EQ(l.spot_exponent, 0.0f);
  EXPECT_EQ(l.spot_cutoff, 180.0f);
  EXPECT_EQ(l.attenuation.constant, 1.0f);
  EXPECT_EQ(l.attenuation.linear, 0.0f);
  EXPECT_EQ(l.attenuation.quadratic, 0.0f);
  EXPECT_EQ(l.space, LightSpace::world);
}

TEST(SceneParser, ObjectDefaults) {
  const Scene s = parse_ok(with_object(R"("primitive":{"type":"sphere"})"));
  ASSERT_EQ(s.objects.size(), 1u);
  const Object& o = s.objects[0];
  EXPECT_EQ(o.name, "object0");
  const auto* sphere = std::get_if<Sphere>(&std::get<Primitive>(o.geometry));
  ASSERT_TRUE(sphere);
  EXPECT_EQ(sphere->radius, 1.0f);  // API.md's example sphere
  EXPECT_EQ(sphere->segments, 64);
  EXPECT_EQ(sphere->rings, 32);
  EXPECT_TRUE(SameMatrix(o.model, glm::mat4(1.0f)));
  // glMaterial defaults.
  EXPECT_TRUE(Same<4>(o.material.ambient, {0.2f, 0.2f, 0.2f, 1}));
  EXPECT_TRUE(Same<4>(o.material.diffuse, {0.8f, 0.8f, 0.8f, 1}));
  EXPECT_TRUE(Same<4>(o.material.specular, {0, 0, 0, 1}));
  EXPECT_TRUE(Same<4>(o.material.emission, {0, 0, 0, 1}));
  EXPECT_EQ(o.material.shininess, 0.0f);
  EXPECT_TRUE(Same<4>(o.back_material.diffuse, {0.8f, 0.8f, 0.8f, 1}));
  EXPECT_EQ(o.normals.mode, NormalsMode::automatic);
  EXPECT_EQ(o.normals.weighting, NormalWeighting::uniform);
  EXPECT_FALSE(o.normals.crease_angle);
  EXPECT_FALSE(o.normals.smoothing_groups);
  EXPECT_EQ(o.color_material, ColorMaterial::none);
  EXPECT_FALSE(o.shading);
  EXPECT_FALSE(o.interpolation);
  EXPECT_EQ(o.flat_color, FlatColor::average);
  EXPECT_EQ(o.front_face, FrontFace::ccw);
  EXPECT_EQ(o.cull, Cull::none);
}

TEST(SceneParser, FunctionSurfaceDefaults) {
  const Scene s = parse_ok(with_object(R"("primitive":{"type":"function"})"));
  const auto& f = std::get<FunctionSurface>(std::get<Primitive>(s.objects[0].geometry));
  EXPECT_EQ(f.z, "sin(x)*cos(y)");  // API.md's example
  EXPECT_TRUE(Same<2>(f.x_range, {-3, 3}));
  EXPECT_TRUE(Same<2>(f.y_range, {-3, 3}));
  EXPECT_EQ(f.resolution, glm::ivec2(128, 128));
}

TEST(SceneParser, ExrDefaultsToFloat) {
  const Scene s = parse_ok(R"({"output":{"format":"exr"},"objects":[]})");
  EXPECT_EQ(s.output.format, ImageFormat::exr);
  EXPECT_TRUE(s.output.format_given);
  EXPECT_EQ(s.output.bit_depth, 32);
}

// ---------------------------------------------------------------------------------------------
// Every field, given

TEST(SceneParser, EveryTopLevelFieldIsRead) {
  const Scene s = parse_ok(R"({
    "camera": {"position": [1, 2, 3], "target": [0, 1, 0], "up": [0, 0, 1],
               "projection": "orthographic", "height": 4, "near": 0.5, "far": 50},
    "image": {"width": 320, "height": 200, "background": [0.1, 0.2, 0.3], "samples": 4,
              "region": [10, 20, 30, 40]},
    "output": {"format": "tiff", "bit_depth": 16},
    "lighting": {"model": "lecture", "ambient": [0.1, 0.1, 0.1, 0.5], "local_viewer": true,
                 "two_side": true, "separate_specular": true},
    "shading": "phong", "interpolation": "screen", "vertex_output": {"encoding": "base64-unorm8", "fields": ["source_vertex", "colors"]},
    "objects": []})");
  EXPECT_TRUE(Same<3>(s.camera.position, {1, 2, 3}));
  EXPECT_TRUE(Same<3>(s.camera.target, {0, 1, 0}));
  EXPECT_TRUE(Same<3>(s.camera.up, {0, 0, 1}));
  EXPECT_EQ(s.camera.projection, ProjectionKind::orthographic);
  EXPECT_EQ(s.camera.height, 4.0f);
  EXPECT_EQ(s.camera.near, 0.5f);
  EXPECT_EQ(s.camera.far, 50.0f);
  EXPECT_EQ(s.image.width, 320);
  EXPECT_EQ(s.image.height, 200);
  EXPECT_TRUE(Same<4>(s.image.background, {0.1f, 0.2f, 0.3f, 1}));  // RGB: alpha 1
  EXPECT_EQ(s.image.samples, 4);
  ASSERT_TRUE(s.image.region);
  EXPECT_EQ(s.image.region->x0, 10);
  EXPECT_EQ(s.image.region->y0, 20);
  EXPECT_EQ(s.image.region->x1, 30);
  EXPECT_EQ(s.image.region->y1, 40);
  EXPECT_EQ(s.output.format, ImageFormat::tiff);
  EXPECT_TRUE(s.output.format_given);
  EXPECT_EQ(s.output.bit_depth, 16);
  EXPECT_EQ(s.lighting.model, LightingModel::lecture);
  EXPECT_TRUE(Same<4>(s.lighting.ambient, {0.1f, 0.1f, 0.1f, 0.5f}));
  EXPECT_TRUE(s.lighting.local_viewer);
  EXPECT_TRUE(s.lighting.two_side);
  EXPECT_TRUE(s.lighting.separate_specular);
  EXPECT_EQ(s.shading, Shading::phong);
  EXPECT_EQ(s.interpolation, Interpolation::screen);
  EXPECT_EQ(s.vertex_encoding, VertexEncoding::base64_unorm8);
  VertexFields fields;
  fields.add(VertexField::colors);
  fields.add(VertexField::source_vertex);
  EXPECT_EQ(s.vertex_fields.bits, fields.bits);
}

TEST(SceneParser, MatricesAreColumnMajor) {
  // glLoadMatrixf order: the 13th..15th numbers are the translation column.
  const Scene s = parse_ok(R"({"camera": {
      "view_matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, -1,-2,-3,1],
      "projection_matrix": [2,0,0,0, 0,3,0,0, 0,0,-1,-1, 0,0,-0.2,0]},
    "objects": [{"primitive": {"type": "box"},
                 "transform": [1,0,0,0, 0,1,0,0, 0,0,1,0, 5,6,7,1]}]})");
  ASSERT_TRUE(s.camera.view_matrix);
  EXPECT_TRUE(Same<4>((*s.camera.view_matrix)[3], {-1, -2, -3, 1}));
  EXPECT_TRUE(Same<4>((*s.camera.view_matrix)[0], {1, 0, 0, 0}));
  EXPECT_EQ(s.camera.projection, ProjectionKind::matrix);
  EXPECT_TRUE(Same<4>(s.camera.projection_matrix[0], {2, 0, 0, 0}));
  EXPECT_TRUE(Same<4>(s.camera.projection_matrix[1], {0, 3, 0, 0}));
  EXPECT_TRUE(Same<4>(s.camera.projection_matrix[2], {0, 0, -1, -1}));
  EXPECT_TRUE(Same<4>(s.camera.projection_matrix[3], {0, 0, -0.2f, 0}));
  EXPECT_TRUE(Same<4>(s.objects[0].model[3], {5, 6, 7, 1}));
  EXPECT_TRUE(Same<4>(s.objects[0].model * glm::vec4(1, 1, 1, 1), {6, 7, 8, 1}));
}

TEST(SceneParser, TransformPartsComposeTRS) {
  // T = translate(1,2,3), R = 90 deg about z (x -> y, y -> -x), S = scale(2,3,4):
  // M e_x = R (2,0,0) = (0,2,0); M e_y = R (0,3,0) = (-3,0,0); M e_z = (0,0,4); M o = (1,2,3).
  const glm::mat4 expected{{0, 2, 0, 0}, {-3, 0, 0, 0}, {0, 0, 4, 0}, {1, 2, 3, 1}};
  for (const char* axis : {"0, 0, 1", "0, 0, 5"}) {  // glRotate normalizes the axis
    const Scene s = parse_ok(with_object(
        R"("primitive":{"type":"box"},"transform":{"translate":[1,2,3],"rotate":[90, )" +
        std::string(axis) + R"(],"scale":[2,3,4]})"));
    const glm::mat4& m = s.objects[0].model;
    EXPECT_TRUE(SameMatrix(m, expected, 1e-6f)) << axis;
    // (1,1,1): scaled (2,3,4), rotated (-3,2,4), translated (-2,4,7).
    EXPECT_TRUE(Same<4>(m * glm::vec4(1, 1, 1, 1), {-2, 4, 7, 1}, 1e-6f));
  }
}

TEST(SceneParser, TransformPartsAreOptional) {
  const Scene t =
      parse_ok(with_object(R"("primitive":{"type":"box"},"transform":{"scale":[2,2,2]})"));
  EXPECT_TRUE(SameMatrix(t.objects[0].model,
                         glm::mat4{{2, 0, 0, 0}, {0, 2, 0, 0}, {0, 0, 2, 0}, {0, 0, 0, 1}}));
  // A singular transform is allowed, as in GL.
  const Scene z =
      parse_ok(with_object(R"("primitive":{"type":"box"},"transform":{"scale":[0,1,1]})"));
  EXPECT_EQ(z.objects[0].model[0][0], 0.0f);
}

// ---------------------------------------------------------------------------------------------
// Light sugar

TEST(SceneParser, DirectionalSugarIsNegatedDirectionWithWZero) {
  const Scene s = parse_ok(R"({"lights":[{"type":"directional","direction":[1,-2,3]},
                                         {"type":"directional"}],"objects":[]})");
  EXPECT_TRUE(Same<4>(s.lights[0].position, {-1, 2, -3, 0}));
  EXPECT_TRUE(Same<4>(s.lights[1].position, {0, 0, 1, 0}));  // GL_LIGHT0's direction
  EXPECT_EQ(s.lights[0].spot_cutoff, 180.0f);
}

TEST(SceneParser, PointSugarHasWOne) {
  const Scene s = parse_ok(R"({"lights":[{"type":"point","position":[1,2,3],
                                          "attenuation":{"constant":0,"linear":0.5}}],
                              "objects":[]})");
  EXPECT_TRUE(Same<4>(s.lights[0].position, {1, 2, 3, 1}));
  EXPECT_EQ(s.lights[0].spot_cutoff, 180.0f);
  EXPECT_EQ(s.lights[0].attenuation.constant, 0.0f);
  EXPECT_EQ(s.lights[0].attenuation.linear, 0.5f);
  EXPECT_EQ(s.lights[0].attenuation.quadratic, 0.0f);
}

TEST(SceneParser, SpotSugarIsTheGlSpot) {
  const Scene s = parse_ok(R"({"lights":[
      {"type":"spot","position":[0,4,0],"spot_direction":[0,-1,0],"spot_cutoff":30,
       "spot_exponent":8,"diffuse":[1,0,0],"space":"eye"},
      {"position":[0,4,0,1],"spot_direction":[0,-1,0],"spot_cutoff":30,"spot_exponent":8,
       "diffuse":[1,0,0,1],"space":"eye"}],"objects":[]})");
  for (const Light& l : s.lights) {
    EXPECT_TRUE(Same<4>(l.position, {0, 4, 0, 1}));
    EXPECT_TRUE(Same<3>(l.spot_direction, {0, -1, 0}));
    EXPECT_EQ(l.spot_cutoff, 30.0f);
    EXPECT_EQ(l.spot_exponent, 8.0f);
    EXPECT_TRUE(Same<4>(l.diffuse, {1, 0, 0, 1}));
    EXPECT_EQ(l.space, LightSpace::eye);
  }
}

TEST(SceneParser, GlPositionOfThreeNumbersHasWOne) {
  const Scene s = parse_ok(R"({"lights":[{"position":[1,2,3]},{"position":[1,2,3,0]},
                                         {"spot_cutoff":180},{"spot_cutoff":90}],"objects":[]})");
  EXPECT_TRUE(Same<4>(s.lights[0].position, {1, 2, 3, 1}));
  EXPECT_TRUE(Same<4>(s.lights[1].position, {1, 2, 3, 0}));
  EXPECT_EQ(s.lights[2].spot_cutoff, 180.0f);
  EXPECT_EQ(s.lights[3].spot_cutoff, 90.0f);
}

// ---------------------------------------------------------------------------------------------
// Materials and objects

TEST(SceneParser, NamedAndInlineMaterials) {
  const Scene s = parse_ok(R"({"materials":{"red":{"diffuse":[1,0,0],"shininess":32},
                                           "a/b":{"emission":[0,0,1,1]}},
      "objects":[{"primitive":{"type":"box"},"material":"red"},
                 {"primitive":{"type":"box"},"material":"red","back_material":"a/b"},
                 {"primitive":{"type":"box"},"material":{"specular":[1,1,1]}}]})");
  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_TRUE(Same<4>(s.materials.at("red").diffuse, {1, 0, 0, 1}));
  EXPECT_TRUE(Same<4>(s.objects[0].material.diffuse, {1, 0, 0, 1}));
  EXPECT_EQ(s.objects[0].material.shininess, 32.0f);
  EXPECT_TRUE(Same<4>(s.objects[0].material.ambient, {0.2f, 0.2f, 0.2f, 1}));  // untouched
  EXPECT_TRUE(Same<4>(s.objects[0].back_material.diffuse, {1, 0, 0, 1}));      // defaults to front
  EXPECT_TRUE(Same<4>(s.objects[1].back_material.emission, {0, 0, 1, 1}));
  EXPECT_TRUE(Same<4>(s.objects[1].back_material.diffuse, {0.8f, 0.8f, 0.8f, 1}));
  EXPECT_TRUE(Same<4>(s.objects[2].material.specular, {1, 1, 1, 1}));
  EXPECT_EQ(s.objects[1].name, "object1");
}

TEST(SceneParser, MeshFromJsonArrays) {
  const Scene s = parse_ok(with_object(R"("name":"tri","mesh":{
      "positions":[0,0,0, 1,0,0, 0,1,0], "indices":[0,1,2, 2,1,0],
      "normals":[0,0,1, 0,0,1, 0,0,1], "colors":[1,0,0, 0,1,0, 0,0,1]},
      "normals":{"mode":"given"},"color_material":"ambient_and_diffuse")"));
  const Object& o = s.objects[0];
  EXPECT_EQ(o.name, "tri");
  const Mesh& m = std::get<Mesh>(o.geometry);
  EXPECT_EQ(m.positions, (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}));
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 2, 1, 0}));
  EXPECT_EQ(m.normals, (std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1}));
  // RGB colours get alpha 1.
  EXPECT_EQ(m.colors, (std::vector<float>{1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1}));
  EXPECT_EQ(o.normals.mode, NormalsMode::given);
  EXPECT_EQ(o.color_material, ColorMaterial::ambient_and_diffuse);
}

TEST(SceneParser, MeshBase64Fields) {
  // Base64 computed with Python: struct.pack('<9f', 0,0,0, 1,0,0, 0,1,0), '<3I' 0,1,2, and
  // '<12f' for the RGBA colours.
  const Scene s = parse_ok(with_object(R"("mesh":{
      "positions_b64":"AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA",
      "indices_b64":"AAAAAAEAAAACAAAA",
      "normals_b64":"AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA",
      "colors_b64":"AACAPwAAAAAAAAAAAACAPwAAAAAAAIA/AAAAAAAAAD8AAAAAAAAAAAAAgD8AAIA+"})"));
  const Mesh& m = std::get<Mesh>(s.objects[0].geometry);
  EXPECT_EQ(m.positions, (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}));
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_EQ(m.normals, (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}));
  EXPECT_EQ(m.colors, (std::vector<float>{1, 0, 0, 1, 0, 1, 0, 0.5f, 0, 0, 1, 0.25f}));
}

TEST(SceneParser, MeshWithoutIndicesIsATriangleList) {
  const Scene s = parse_ok(with_object(kTriangle));
  const Mesh& m = std::get<Mesh>(s.objects[0].geometry);
  EXPECT_TRUE(m.indices.empty());
  EXPECT_EQ(m.triangle_count(), 1u);
}

TEST(SceneParser, IntegersMayBeWrittenAsIntegralFloats) {
  const Scene s = parse_ok(R"({"image":{"width":6.4e2,"height":480.0},"objects":[{
      "mesh":{"positions":[0,0,0, 1,0,0, 0,1,0],"indices":[0,1,2.0]}}]})");
  EXPECT_EQ(s.image.width, 640);
  EXPECT_EQ(std::get<Mesh>(s.objects[0].geometry).indices[2], 2u);
}

TEST(SceneParser, PrimitivesAndTheirFields) {
  const Scene s = parse_ok(R"({"objects":[
      {"primitive":{"type":"sphere","radius":2,"segments":8,"rings":4}},
      {"primitive":{"type":"torus","major_radius":1,"minor_radius":2,"segments":5,"rings":3}},
      {"primitive":{"type":"cylinder","radius":0.5,"height":3,"segments":6,"caps":false}},
      {"primitive":{"type":"cone","radius":0.5,"height":3,"segments":7}},
      {"primitive":{"type":"plane","size":[4,2],"resolution":[3,5]}},
      {"primitive":{"type":"box","size":[1,2,3]}},
      {"primitive":{"type":"function","z":"x*y","x":[0,1],"y":[-1,2],"resolution":[4,6]},
       "normals":{"mode":"analytic"}}]})");
  auto prim = [&](size_t i) -> const Primitive& {
    return std::get<Primitive>(s.objects[i].geometry);
  };
  const auto& sphere = std::get<Sphere>(prim(0));
  EXPECT_EQ(sphere.radius, 2.0f);
  EXPECT_EQ(sphere.segments, 8);
  EXPECT_EQ(sphere.rings, 4);
  const auto& torus = std::get<Torus>(prim(1));  // minor > major is allowed
  EXPECT_EQ(torus.major_radius, 1.0f);
  EXPECT_EQ(torus.minor_radius, 2.0f);
  EXPECT_EQ(torus.segments, 5);
  EXPECT_EQ(torus.rings, 3);
  const auto& cyl = std::get<Cylinder>(prim(2));
  EXPECT_EQ(cyl.radius, 0.5f);
  EXPECT_EQ(cyl.height, 3.0f);
  EXPECT_EQ(cyl.segments, 6);
  EXPECT_FALSE(cyl.caps);
  const auto& cone = std::get<Cone>(prim(3));
  EXPECT_EQ(cone.segments, 7);
  EXPECT_TRUE(cone.caps);
  const auto& plane = std::get<Plane>(prim(4));
  EXPECT_TRUE(Same<2>(plane.size, {4, 2}));
  EXPECT_EQ(plane.resolution, glm::ivec2(3, 5));
  EXPECT_TRUE(Same<3>(std::get<Box>(prim(5)).size, {1, 2, 3}));
  const auto& f = std::get<FunctionSurface>(prim(6));
  EXPECT_EQ(f.z, "x*y");
  EXPECT_TRUE(Same<2>(f.x_range, {0, 1}));
  EXPECT_TRUE(Same<2>(f.y_range, {-1, 2}));
  EXPECT_EQ(f.resolution, glm::ivec2(4, 6));
  EXPECT_EQ(s.objects[6].normals.mode, NormalsMode::analytic);
}

TEST(SceneParser, GivenNormalsOfAPrimitiveAreItsOwn) {
  // core/shade_geometry.h: "given" on a primitive means the tessellation's analytic normals.
  const Scene s = parse_ok(with_object(R"("primitive":{"type":"box"},"normals":{"mode":"given"})"));
  EXPECT_EQ(s.objects[0].normals.mode, NormalsMode::given);
}

TEST(SceneParser, FileGeometryIsStoredAsGiven) {
  const Scene s = parse_ok(R"({"objects":[{"file":{"format":"obj","data":"v 0 0 0\nf 1 1 1\n"}},
                                          {"file":{"format":"glb","part":"bunny"}}]})");
  const auto& a = std::get<FileGeometry>(s.objects[0].geometry);
  EXPECT_EQ(a.format, FileFormat::obj);
  EXPECT_EQ(a.data.view(), "v 0 0 0\nf 1 1 1\n");
  EXPECT_TRUE(a.part.empty());
  const auto& b = std::get<FileGeometry>(s.objects[1].geometry);
  EXPECT_EQ(b.format, FileFormat::glb);
  EXPECT_EQ(b.part, "bunny");
}

TEST(SceneParser, ObjectStateFields) {
  const Scene s = parse_ok(with_object(kTriangle + R"(,
      "normals":{"mode":"smooth","weighting":"angle","crease_angle":60,"smoothing_groups":[5]},
      "shading":"flat","interpolation":"screen","flat_color":"provoking","front_face":"cw",
      "cull":"back")"));
  const Object& o = s.objects[0];
  EXPECT_EQ(o.normals.mode, NormalsMode::smooth);
  EXPECT_EQ(o.normals.weighting, NormalWeighting::angle);
  ASSERT_TRUE(o.normals.crease_angle);
  EXPECT_EQ(*o.normals.crease_angle, 60.0f);
  ASSERT_TRUE(o.normals.smoothing_groups);
  EXPECT_EQ(*o.normals.smoothing_groups, std::vector<uint32_t>{5});
  EXPECT_EQ(o.shading, Shading::flat);
  EXPECT_EQ(o.interpolation, Interpolation::screen);
  EXPECT_EQ(o.flat_color, FlatColor::provoking);
  EXPECT_EQ(o.front_face, FrontFace::cw);
  EXPECT_EQ(o.cull, Cull::back);
}

TEST(SceneParser, NullsWhereApiMdWritesNull) {
  const Scene s = parse_ok(R"({"image":{"region":null},"objects":[{)" + kTriangle +
                           R"(,"shading":null,"interpolation":null,
      "normals":{"crease_angle":null,"smoothing_groups":null}}]})");
  EXPECT_FALSE(s.image.region);
  EXPECT_FALSE(s.objects[0].shading);
  EXPECT_FALSE(s.objects[0].interpolation);
  EXPECT_FALSE(s.objects[0].normals.crease_angle);
  EXPECT_FALSE(s.objects[0].normals.smoothing_groups);
}

// ---------------------------------------------------------------------------------------------
// Invalid input: status and path

struct BadInput {
  std::string body;
  int status;
  std::string path;
  std::string message = {};  // a part of the message, when it matters
};

void expect_error(const BadInput& c, const Limits& limits = Limits{}) {
  const ApiError e = parse_fail(c.body, limits);
  EXPECT_EQ(e.status, c.status) << c.body << "\n" << e.message;
  EXPECT_EQ(e.path, c.path) << c.body << "\n" << e.message;
  EXPECT_EQ(e.code, c.status == 400   ? "malformed_json"
                    : c.status == 413 ? "too_large"
                                      : "invalid_scene");
  EXPECT_FALSE(e.message.empty());
  if (!c.message.empty()) {
    EXPECT_NE(e.message.find(c.message), std::string::npos) << e.message;
  }
}

std::string light(const std::string& members) {
  return R"({"lights":[{)" + members + R"(}],"objects":[]})";
}
std::string camera(const std::string& members) {
  return R"({"camera":{)" + members + R"(},"objects":[]})";
}
std::string image(const std::string& members) {
  return R"({"image":{)" + members + R"(},"objects":[]})";
}
std::string output(const std::string& members) {
  return R"({"output":{)" + members + R"(},"objects":[]})";
}
std::string mesh(const std::string& members) {
  return with_object(R"("mesh":{)" + members + "}");
}
std::string primitive(const std::string& members) {
  return with_object(R"("primitive":{)" + members + "}");
}

TEST(SceneParser, InvalidInputs) {
  const std::vector<BadInput> cases = {
      // The document
      {"[]", 422, "", "JSON object"},
      {"42", 422, ""},
      {"{}", 422, "/objects", "missing required field 'objects'"},
      {R"({"objects":{}})", 422, "/objects", "expected an array"},
      {R"({"objects":[],"colour":1})", 422, "/colour", "unknown field 'colour'"},
      {R"({"objects":[],"a/b~c":1})", 422, "/a~1b~0c", "unknown field"},
      {R"({"objects":[],"objects":[]})", 422, "/objects", "twice"},
      {R"({"objects":[5]})", 422, "/objects/0", "expected an object"},
      // camera
      {camera(R"("fov_y":0)"), 422, "/camera/fov_y"},
      {camera(R"("fov_y":180)"), 422, "/camera/fov_y"},
      {camera(R"("near":0)"), 422, "/camera/near"},
      {camera(R"("near":10,"far":10)"), 422, "/camera/far"},
      {camera(R"("position":[0,5,0],"up":[0,1,0])"), 422, "/camera/up", "parallel"},
      {camera(
           R"("projection":"perspective","projection_matrix":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1])"),
       422, "/camera/projection_matrix"},
      {camera(R"("projection":"fisheye")"), 422, "/camera/projection", "fisheye"},
      {camera(R"("view_matrix":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,0])"), 422, "/camera/view_matrix",
       "15 elements"},
      {camera(R"("view_matrix":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1],"up":[0,1,0])"), 422,
       "/camera/view_matrix"},
      {camera(R"("position":[0,0])"), 422, "/camera/position"},
      {camera(R"("position":[0,"1",0])"), 422, "/camera/position/1", "expected a number"},
      {camera(R"("height":3)"), 422, "/camera/height"},
      {camera(R"("projection":"orthographic","fov_y":30)"), 422, "/camera/fov_y"},
      // image
      {image(R"("width":0)"), 422, "/image/width"},
      {image(R"("width":1.5)"), 422, "/image/width", "integer"},
      {image(R"("width":"640")"), 422, "/image/width"},
      {image(R"("width":20000)"), 413, "/image/width"},
      {image(R"("height":16385)"), 413, "/image/height"},
      {image(R"("width":1e300)"), 413, "/image/width", "over the limit of 16384"},
      {image(R"("width":18446744073709551615)"), 413, "/image/width"},
      {image(R"("width":16384.5)"), 422, "/image/width", "integer"},
      {image(R"("width":16384,"height":16384)"), 413, "/image", "pixels"},
      {image(R"("samples":0)"), 422, "/image/samples"},
      {image(R"("samples":65)"), 413, "/image/samples"},
      {image(R"("region":[10,0,10,5])"), 422, "/image/region"},
      {image(R"("width":100,"region":[0,0,101,5])"), 422, "/image/region"},
      {image(R"("region":[0,0,5])"), 422, "/image/region"},
      {image(R"("region":[-1,0,5,5])"), 422, "/image/region/0"},
      {image(R"("background":[1,1])"), 422, "/image/background", "RGB or RGBA"},
      {image(R"("background":[1,1,1,1,1])"), 422, "/image/background"},
      // output, lighting, enums
      {output(R"("format":"gif")"), 422, "/output/format", "png, jpeg, tiff, exr"},
      {output(R"("format":"jpeg","bit_depth":16)"), 422, "/output/bit_depth"},
      {output(R"("bit_depth":12)"), 422, "/output/bit_depth"},
      {output(R"("format":"exr","bit_depth":8)"), 422, "/output/bit_depth"},
      {output(R"("format":"webp","bit_depth":16)"), 422, "/output/bit_depth", "webp"},
      {output(R"("color_space":"rec709")"), 422, "/output/color_space", "linear, srgb"},
      {output(R"("format":"exr","color_space":"srgb")"), 422, "/output/color_space", "exr"},
      {output(R"("quality":0)"), 422, "/output/quality"},
      {output(R"("quality":101)"), 422, "/output/quality"},
      {output(R"("quality":50.5)"), 422, "/output/quality"},
      {R"({"image":{"width":16384,"height":2},"output":{"format":"webp"},"objects":[]})", 422,
       "/image/width", "16383"},
      {R"({"image":{"width":2,"height":16384},"output":{"format":"webp"},"objects":[]})", 422,
       "/image/height", "16383"},
      {R"({"vertex_output":{"color_space":"gamma"},"objects":[]})", 422,
       "/vertex_output/color_space"},
      {R"({"lighting":{"model":"phong"},"objects":[]})", 422, "/lighting/model"},
      {R"({"lighting":{"two_side":"yes"},"objects":[]})", 422, "/lighting/two_side"},
      {R"({"lighting":{"ambient":[1,1,"x"]},"objects":[]})", 422, "/lighting/ambient/2"},
      {R"({"shading":"smooth","objects":[]})", 422, "/shading"},
      {R"({"interpolation":"linear","objects":[]})", 422, "/interpolation"},
      {R"({"vertex_output":{"encoding":"base64"},"objects":[]})", 422, "/vertex_output/encoding"},
      // lights
      {R"({"lights":{},"objects":[]})", 422, "/lights"},
      {light(R"("spot_cutoff":95)"), 422, "/lights/0/spot_cutoff",
       "spot_cutoff must be in 0..90 or exactly 180, got 95"},
      {light(R"("spot_cutoff":-1)"), 422, "/lights/0/spot_cutoff"},
      {light(R"("spot_cutoff":179.9)"), 422, "/lights/0/spot_cutoff"},
      {light(R"("spot_exponent":129)"), 422, "/lights/0/spot_exponent"},
      {light(R"("attenuation":{"constant":-1})"), 422, "/lights/0/attenuation/constant"},
      {light(R"("attenuation":{"constant":0})"), 422, "/lights/0/attenuation", "infinite"},
      {light(R"("attenuation":{"cubic":1})"), 422, "/lights/0/attenuation/cubic"},
      {light(R"("space":"camera")"), 422, "/lights/0/space"},
      {light(R"("type":"area")"), 422, "/lights/0/type"},
      {light(R"("type":"directional","position":[0,0,1,0])"), 422, "/lights/0/position"},
      {light(R"("type":"directional","direction":[0,0,0])"), 422, "/lights/0/direction"},
      {light(R"("direction":[0,0,-1])"), 422, "/lights/0/direction"},
      {light(R"("type":"point","direction":[0,0,-1])"), 422, "/lights/0/direction"},
      {light(R"("type":"spot","position":[0,0,1],"spot_cutoff":180)"), 422,
       "/lights/0/spot_cutoff"},
      {light(R"("type":"spot","position":[0,0,1])"), 422, "/lights/0/spot_cutoff"},
      {R"({"lights":[{},{"type":"point","spot_cutoff":45}],"objects":[]})", 422,
       "/lights/1/spot_cutoff"},
      {light(R"("type":"point","position":[0,0,1,0])"), 422, "/lights/0/position"},
      {light(R"("position":[0,0,1,0,1])"), 422, "/lights/0/position"},
      {light(R"("spot_cutoff":45,"spot_direction":[0,0,0])"), 422, "/lights/0/spot_direction"},
      {light(R"("colour":[1,1,1])"), 422, "/lights/0/colour"},
      {light(R"("diffuse":[1e39,0,0])"), 422, "/lights/0/diffuse/0", "32-bit float"},
      // materials
      {R"({"materials":{"m":{"shininess":129}},"objects":[]})", 422, "/materials/m/shininess"},
      {R"({"materials":{"m":{"diffuse":[1,0]}},"objects":[]})", 422, "/materials/m/diffuse"},
      {R"({"materials":{"m/1":{"glow":1}},"objects":[]})", 422, "/materials/m~11/glow"},
      {R"({"materials":[],"objects":[]})", 422, "/materials"},
      // objects
      {with_object(R"("name":"a")"), 422, "/objects/0", "'a'"},
      {with_object(kTriangle + R"(,"primitive":{"type":"box"})"), 422, "/objects/0"},
      {with_object(kTriangle + R"(,"name":7)"), 422, "/objects/0/name"},
      {with_object(kTriangle + R"(,"material":"gold")"), 422, "/objects/0/material", "gold"},
      {with_object(kTriangle + R"(,"back_material":3)"), 422, "/objects/0/back_material"},
      {with_object(kTriangle + R"(,"normals":{"mode":"given"})"), 422, "/objects/0/normals/mode"},
      {with_object(kTriangle + R"(,"normals":{"mode":"analytic"})"), 422,
       "/objects/0/normals/mode"},
      {with_object(R"("file":{"format":"obj","data":"v 0 0 0"},"normals":{"mode":"analytic"})"),
       422, "/objects/0/normals/mode"},
      {with_object(kTriangle + R"(,"normals":{"weighting":"cotangent"})"), 422,
       "/objects/0/normals/weighting"},
      {with_object(kTriangle + R"(,"normals":{"crease_angle":200})"), 422,
       "/objects/0/normals/crease_angle"},
      {with_object(kTriangle + R"(,"normals":{"smoothing_groups":[1,2]})"), 422,
       "/objects/0/normals/smoothing_groups"},
      {with_object(kTriangle + R"(,"normals":{"smoothing_groups":[-1]})"), 422,
       "/objects/0/normals/smoothing_groups/0"},
      {with_object(kTriangle + R"(,"color_material":"all")"), 422, "/objects/0/color_material"},
      {with_object(kTriangle + R"(,"shading":"smooth")"), 422, "/objects/0/shading"},
      {with_object(kTriangle + R"(,"flat_color":"first")"), 422, "/objects/0/flat_color"},
      {with_object(kTriangle + R"(,"front_face":"left")"), 422, "/objects/0/front_face"},
      {with_object(kTriangle + R"(,"cull":"both")"), 422, "/objects/0/cull"},
      {with_object(kTriangle + R"(,"transform":[1,0,0,0])"), 422, "/objects/0/transform"},
      {with_object(kTriangle + R"(,"transform":{"rotate":[90,0,0,0]})"), 422,
       "/objects/0/transform/rotate", "zero"},
      {with_object(kTriangle + R"(,"transform":{"shear":[1,0,0]})"), 422,
       "/objects/0/transform/shear"},
      {with_object(kTriangle + R"(,"transform":"identity")"), 422, "/objects/0/transform"},
      // mesh
      {mesh(R"("indices":[0,1,2])"), 422, "/objects/0/mesh", "positions"},
      {mesh(R"("positions":[0,0,0,1])"), 422, "/objects/0/mesh/positions", "multiple of 3"},
      {mesh(R"("positions":[0,0,0, 1,0,0, 0,1,0],"indices":[0,1,2,0])"), 422,
       "/objects/0/mesh/indices"},
      {mesh(R"("positions":[0,0,0, 1,0,0, 0,1,0],"indices":[0,1,2, 0,1,2, 0,3,2])"), 422,
       "/objects/0/mesh/indices/7", "index 3"},
      {mesh(R"("positions":[0,0,0, 1,0,0, 0,1,0],"indices":[0,1,4e9])"), 422,
       "/objects/0/mesh/indices/2"},
      {mesh(R"("positions":[0,0,0, 1,0,0, 0,1,0],"indices":[0,1,4294967296])"), 422,
       "/objects/0/mesh/indices/2"},
      {mesh(R"("positions":[0,0,0, 1,0,0, 0,1,0],"indices":[0,1.5,2])"), 422,
       "/objects/0/mesh/indices/1", "integer"},
      {mesh(R"("positions":[0,0,0, 1,0,0, 0,1,0],"indices":[-1,1,2])"), 422,
       "/objects/0/mesh/indices/0"},
      {mesh(R"("positions":[0,0,0, 1,0,0, 0,1,0],"indices":["0",1,2])"), 422,
       "/objects/0/mesh/indices/0"},
      {mesh(R"("positions":[0,0,0, 1,0,0, 0,1,0, 1,1,0])"), 422, "/objects/0/mesh/positions",
       "multiple of 3"},
      {mesh(R"("positions":[0,0,0, 1,0,0, 0,1,0],"normals":[0,0,1])"), 422,
       "/objects/0/mesh/normals"},
      {mesh(R"("positions":[0,0,0, 1,0,0, 0,1,0],"colors":[1,1,1,1,1, 1,1,1,1,1, 1,1,1,1,1])"), 422,
       "/objects/0/mesh/colors"},
      {mesh(R"("positions":[0,0,0, 1,0,0, 0,1,1e39])"), 422, "/objects/0/mesh/positions/8"},
      {mesh(R"("positions":[0,0,0, 1,0,0, 0,1,true])"), 422, "/objects/0/mesh/positions/8"},
      {mesh(R"("positions":[0,0,0, 1,0,0, 0,1,0],"positions_b64":"")"), 422,
       "/objects/0/mesh/positions_b64", "not both"},
      {mesh(R"("positions_b64":"AAAAA*AAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA")"), 422,
       "/objects/0/mesh/positions_b64", "'*'"},
      {mesh(R"("positions_b64":"AAAAAAAAAAAAA")"), 422, "/objects/0/mesh/positions_b64",
       "multiple of 4"},
      {mesh(R"("positions_b64":"AAAAAAAA")"), 422, "/objects/0/mesh/positions_b64", "6 bytes"},
      {mesh(R"("positions_b64":"AAAAAAAAwH8AAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA")"), 422,
       "/objects/0/mesh/positions_b64", "non-finite"},  // (0, NaN, 0)
      {mesh(R"("positions_b64":"AAAAAAAAAAAAAIB/AACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA")"), 422,
       "/objects/0/mesh/positions_b64", "non-finite"},  // (0, 0, inf)
      {mesh(R"("positions":[0,0,0, 1,0,0, 0,1,0],"indices_b64":"AAAAAAEAAAADAAAA")"), 422,
       "/objects/0/mesh/indices_b64", "index 3"},
      {mesh(R"("positions_b64":7)"), 422, "/objects/0/mesh/positions_b64", "string"},
      {mesh(R"("positions":[0,0,0, 1,0,0, 0,1,0],"uvs":[])"), 422, "/objects/0/mesh/uvs"},
      // file
      {with_object(R"("file":{"format":"fbx","data":""})"), 422, "/objects/0/file/format"},
      {with_object(R"("file":{"data":"v 0 0 0"})"), 422, "/objects/0/file/format"},
      {with_object(R"("file":{"format":"obj","data":"","part":"p"})"), 422, "/objects/0/file/part"},
      {with_object(R"("file":{"format":"obj"})"), 422, "/objects/0/file"},
      // primitives
      {primitive(R"("radius":1)"), 422, "/objects/0/primitive/type"},
      {primitive(R"("type":"teapot")"), 422, "/objects/0/primitive/type"},
      {primitive(R"("type":"sphere","radius":0)"), 422, "/objects/0/primitive/radius"},
      {primitive(R"("type":"sphere","radius":-1)"), 422, "/objects/0/primitive/radius"},
      {primitive(R"("type":"sphere","segments":2)"), 422, "/objects/0/primitive/segments"},
      {primitive(R"("type":"sphere","rings":1)"), 422, "/objects/0/primitive/rings"},
      {primitive(R"("type":"sphere","height":1)"), 422, "/objects/0/primitive/height",
       "unknown field 'height'"},
      {primitive(R"("type":"torus","minor_radius":0)"), 422, "/objects/0/primitive/minor_radius"},
      {primitive(R"("type":"cylinder","height":0)"), 422, "/objects/0/primitive/height"},
      {primitive(R"("type":"cone","caps":1)"), 422, "/objects/0/primitive/caps"},
      {primitive(R"("type":"cone","rings":4)"), 422, "/objects/0/primitive/rings"},
      {primitive(R"("type":"plane","size":[1,0])"), 422, "/objects/0/primitive/size/1"},
      {primitive(R"("type":"plane","resolution":[0,1])"), 422, "/objects/0/primitive/resolution/0"},
      {primitive(R"("type":"plane","resolution":[1.5,1])"), 422,
       "/objects/0/primitive/resolution/0"},
      {primitive(R"("type":"box","size":[1,1])"), 422, "/objects/0/primitive/size"},
      {primitive(R"("type":"box","radius":1)"), 422, "/objects/0/primitive/radius"},
      {primitive(R"("type":"function","x":[3,-3])"), 422, "/objects/0/primitive/x"},
      {primitive(R"("type":"function","y":[1,1])"), 422, "/objects/0/primitive/y"},
      {primitive(R"("type":"function","z":"sin(")"), 422, "/objects/0/primitive/z"},
      {primitive(R"("type":"function","z":"x + q")"), 422, "/objects/0/primitive/z"},
      {primitive(R"("type":"function","size":[1,1])"), 422, "/objects/0/primitive/size"},
      {primitive(R"("type":"sphere","segments":100000,"rings":100000)"), 413,
       "/objects/0/primitive"},
      {primitive(R"("type":"sphere","segments":1e10)"), 413, "/objects/0/primitive/segments"},
      {primitive(R"("type":"plane","resolution":[1,3000000000])"), 413,
       "/objects/0/primitive/resolution/1"},
      // numbers simdjson refuses: located and reported with their path
      {camera(R"("position":[1e400,0,5])"), 422, "/camera/position/0", "out of range"},
      {image(R"("width":99999999999999999999)"), 422, "/image/width", "out of range"},
      {R"({"objects":[],"x":[-1e999]})", 422, "/x/0"},
      // not JSON
      {"", 400, ""},
      {"  \n\t ", 400, ""},
      {R"({"objects":[)", 400, ""},
      {R"({"objects":[]})"
       "}",
       400, ""},
      {R"({"objects":[] "lights":[]})", 400, ""},
      {R"({"objects":[00]})", 400, ""},
      {"{\"objects\":[],\"x\":\"\xff\xfe\"}", 400, "", "UTF-8"},  // raw bytes, not escapes
      {R"({"objects":[],"x":"\xff"})", 400, ""},                  // \x is no JSON escape
      {"{\"objects\":[],\"\xc3\x28\":1}", 400, "", "UTF-8"},
      {R"({'objects':[]})", 400, ""},
      {R"({"objects":[NaN]})", 400, ""},
  };
  EXPECT_GE(cases.size(), 50u);
  for (size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE("case " + std::to_string(i));
    expect_error(cases[i]);
  }
}

// ---------------------------------------------------------------------------------------------
// Limits

TEST(SceneParser, LightCountLimit) {
  std::string body = R"({"lights":[)";
  for (int i = 0; i < 65; ++i) body += i ? ",{}" : "{}";
  body += R"(],"objects":[]})";
  expect_error({body, 413, "/lights"});
  Limits limits;
  limits.max_lights = 65;
  EXPECT_EQ(parse_ok(body, limits).lights.size(), 65u);
}

TEST(SceneParser, ObjectCountLimit) {
  Limits limits;
  limits.max_objects = 2;
  const std::string box = R"({"primitive":{"type":"box"}})";
  expect_error({R"({"objects":[)" + box + "," + box + "," + box + "]}", 413, "/objects"}, limits);
  EXPECT_EQ(parse_ok(R"({"objects":[)" + box + "," + box + "]}", limits).objects.size(), 2u);
}

TEST(SceneParser, VertexLimitCountsAllObjects) {
  Limits limits;
  limits.max_vertices = 5;
  // 3 + 3 = 6 vertices: the second object's positions go over.
  expect_error({R"({"objects":[{)" + kTriangle + "},{" + kTriangle + "}]}", 413,
                "/objects/1/mesh/positions"},
               limits);
  limits.max_vertices = 6;
  EXPECT_EQ(
      parse_ok(R"({"objects":[{)" + kTriangle + "},{" + kTriangle + "}]}", limits).objects.size(),
      2u);
}

TEST(SceneParser, VertexLimitIsCheckedOnBase64Length) {
  Limits limits;
  limits.max_vertices = 2;
  // 48 characters = 36 bytes = 9 floats = 3 vertices.
  expect_error({mesh(R"("positions_b64":"AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA")"), 413,
                "/objects/0/mesh/positions_b64"},
               limits);
}

TEST(SceneParser, TriangleLimit) {
  Limits limits;
  limits.max_triangles = 1;
  expect_error({mesh(R"("positions":[0,0,0, 1,0,0, 0,1,0],"indices":[0,1,2, 2,1,0])"), 413,
                "/objects/0/mesh/indices"},
               limits);
  // A box is 12 triangles (6 faces, 2 each).
  limits.max_triangles = 11;
  expect_error({primitive(R"("type":"box")"), 413, "/objects/0/primitive"}, limits);
  limits.max_triangles = 12;
  EXPECT_EQ(parse_ok(primitive(R"("type":"box")"), limits).objects.size(), 1u);
}

TEST(SceneParser, ImageLimitsAreConfigurable) {
  Limits limits;
  limits.max_width = 100;
  limits.max_height = 100;
  limits.max_pixels = 5000;
  expect_error({image(R"("width":101,"height":10)"), 413, "/image/width"}, limits);
  expect_error({image(R"("width":100,"height":51)"), 413, "/image"}, limits);
  EXPECT_EQ(parse_ok(image(R"("width":100,"height":50)"), limits).image.height, 50);
  // The default size (640x480) is held to the limits too (found by fuzz/scene_json_fuzz: a
  // scene without an image rendered 640x480 under a limit of 64x64).
  expect_error({R"({"objects":[]})", 413, "/image", "the default image width 640"}, limits);
  expect_error({image(R"("height":5)"), 413, "/image", "the default image width 640"}, limits);
  expect_error({image(R"("width":5)"), 413, "/image", "the default image height 480"}, limits);
}

TEST(SceneParser, ArraysLongerThanSimdjsonCounts) {
  // simdjson 3.0 stores array lengths saturated at 16,777,215; 16,777,224 numbers (1,864,136
  // triangles without indices) must all be read, no more, no fewer.
  constexpr size_t kNumbers = 16'777'224;
  std::string body = R"({"objects":[{"mesh":{"positions":[)";
  body.reserve(body.size() + 2 * kNumbers + 8);
  for (size_t i = 0; i < kNumbers; ++i) body += i ? ",0" : "1";
  body += "]}}]}";
  const Scene s = parse_ok(body);
  ASSERT_EQ(s.objects.size(), 1u);
  const Mesh& m = std::get<Mesh>(s.objects[0].geometry);
  EXPECT_EQ(m.positions.size(), kNumbers);
  EXPECT_EQ(m.positions[0], 1.0f);
  EXPECT_EQ(m.triangle_count(), kNumbers / 9);
  // And the vertex limit sees the true count: 5,592,408 vertices.
  Limits limits;
  limits.max_vertices = kNumbers / 3 - 1;
  expect_error({body, 413, "/objects/0/mesh/positions"}, limits);
}

// ---------------------------------------------------------------------------------------------
// Hostile bodies

TEST(SceneParser, DeepNestingIsMalformedNotACrash) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  expect_error({deep, 400, "", "deeper"});
  const std::string deep_objects = [] {
    std::string s;
    for (int i = 0; i < 100000; ++i) s += R"({"a":)";
    s += "1";
    for (int i = 0; i < 100000; ++i) s += "}";
    return s;
  }();
  expect_error({deep_objects, 400, ""});
  // Unclosed: still an error, not a hang.
  expect_error({std::string(100000, '['), 400, ""});
}

TEST(SceneParser, HugeNumbers) {
  // A million-digit integer, a million-digit exponent overflow, and a million-digit fraction
  // (finite, but not an integer).
  const std::string digits(1'000'000, '7');
  expect_error({image(R"("width":)" + digits), 422, "/image/width"});
  expect_error({camera(R"("near":1)" + std::string(1'000'000, '0') + ".5"), 422, "/camera/near"});
  expect_error({image(R"("width":0.)" + digits), 422, "/image/width", "integer"});
}

TEST(SceneParser, NumberTooBigToRescanIsMalformed) {
  // Past 64 MB the out-of-range number is not looked for again; still an error, not a crash.
  const std::string body = R"({"objects":[],"x":)" + std::string(65u << 20, '9') + "}";
  expect_error({body, 400, ""});
}

TEST(SceneParser, RandomMutationsNeverCrash) {
  const std::string valid = R"({
    "camera": {"position": [1, 2, 5], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y": 50},
    "image": {"width": 64, "height": 48, "background": [0, 0, 0, 1], "samples": 2,
              "region": [0, 0, 32, 24]},
    "output": {"format": "png", "bit_depth": 16},
    "lighting": {"model": "opengl", "ambient": [0.2, 0.2, 0.2, 1], "two_side": true},
    "lights": [{"type": "directional", "direction": [0, 0, -1]},
               {"type": "spot", "position": [0, 3, 0], "spot_direction": [0, -1, 0],
                "spot_cutoff": 40, "spot_exponent": 4},
               {"position": [1, 1, 1, 1], "attenuation": {"constant": 1, "linear": 0.1}}],
    "materials": {"red": {"diffuse": [1, 0, 0], "shininess": 20}},
    "objects": [
      {"name": "tri", "mesh": {"positions": [0,0,0, 1,0,0, 0,1,0, 1,1,0],
                               "indices": [0,1,2, 2,1,3], "colors": [1,0,0, 0,1,0, 0,0,1, 1,1,1]},
       "material": "red", "normals": {"mode": "smooth", "smoothing_groups": [1, 1]},
       "transform": {"translate": [0, 0, 1], "rotate": [30, 0, 1, 0], "scale": [1, 2, 1]}},
      {"mesh": {"positions_b64": "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA",
                "indices_b64": "AAAAAAEAAAACAAAA"}, "cull": "back"},
      {"primitive": {"type": "function", "z": "x*y", "x": [-1, 1], "y": [-1, 1],
                     "resolution": [4, 4]}, "shading": "phong"},
      {"primitive": {"type": "sphere", "radius": 1, "segments": 8, "rings": 4}},
      {"file": {"format": "obj", "data": "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"}}]})";
  ASSERT_EQ(parse_ok(valid).objects.size(), 5u);

  std::mt19937 rng(20261214);
  const std::string specials = "{}[]\",:-+.eE0123456789 \\tfn\x80\xff";
  int errors = 0;
  for (int iteration = 0; iteration < 4000; ++iteration) {
    std::string body = valid;
    const int edits = 1 + int(rng() % 4);
    for (int e = 0; e < edits && !body.empty(); ++e) {
      const size_t at = rng() % body.size();
      switch (rng() % 5) {
        case 0:
          body[at] = static_cast<char>(rng());
          break;  // random byte
        case 1:
          body[at] = specials[rng() % specials.size()];
          break;  // JSON-ish byte
        case 2:
          body.resize(at);
          break;  // truncation
        case 3:
          body.erase(at, 1 + rng() % 16);
          break;  // deletion
        case 4:
          body.insert(at, body.substr(rng() % body.size(), rng() % 32));
          break;  // copy
      }
    }
    auto result = parse_scene(body, Limits{});
    if (const auto* error = std::get_if<ApiError>(&result)) {
      ++errors;
      ASSERT_TRUE(error->status == 400 || error->status == 413 || error->status == 422)
          << error->status << " " << error->message;
      ASSERT_FALSE(error->message.empty());
      // The error answer is always valid JSON.
      ASSERT_TRUE(nlohmann::json::accept(error_json(*error)));
    }
  }
  EXPECT_GT(errors, 2000);  // most mutations break something; the point is that none crashed
}

TEST(SceneParser, BufferRetentionDoesNotChangeResults) {
  const std::string body = with_object(kTriangle);
  set_parser_buffer_retention(0);  // every parse with fresh buffers
  EXPECT_EQ(std::get<Mesh>(parse_ok(body).objects[0].geometry).positions.size(), 9u);
  expect_error({image(R"("width":0)"), 422, "/image/width"});
  set_parser_buffer_retention(size_t{64} << 20);
  release_parser_buffers();
  EXPECT_EQ(std::get<Mesh>(parse_ok(body).objects[0].geometry).positions.size(), 9u);
  EXPECT_EQ(std::get<Mesh>(parse_ok(body).objects[0].geometry).positions.size(), 9u);
}

// The parsers are shared by all threads (a pool): threads parsing different bodies at once each
// get their own scene, whatever parser they are handed, and a parser that last parsed a large
// body parses a small one correctly.
TEST(SceneParser, ThreadsParsingAtOnceGetTheirOwnScenes) {
  constexpr int kThreads = 4, kRounds = 60;
  std::vector<std::string> bodies;
  for (int t = 0; t < kThreads; ++t) {
    std::string positions;
    const int vertices = 3 * (1 + 40 * t);  // bodies of different sizes
    for (int v = 0; v < vertices; ++v)
      positions += (v ? "," : "") + std::to_string(t) + "," + std::to_string(v) + ",0";
    bodies.push_back(with_object(R"("mesh":{"positions":[)" + positions + "]}"));
  }
  std::vector<int> wrong(kThreads, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      for (int r = 0; r < kRounds; ++r) {
        const int which = (t + r) % kThreads;
        auto parsed = parse_scene(bodies[which], Limits{});
        const Scene* scene = std::get_if<Scene>(&parsed);
        const auto* mesh = scene ? std::get_if<Mesh>(&scene->objects[0].geometry) : nullptr;
        if (!mesh || mesh->positions.size() != size_t(9 * (1 + 40 * which)) ||
            mesh->positions[0] != float(which) || mesh->positions.back() != 0.0f ||
            mesh->positions[mesh->positions.size() - 2] != float(3 * (1 + 40 * which) - 1))
          ++wrong[t];
      }
    });
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(wrong[t], 0) << "thread " << t;
}

TEST(ErrorJson, Shape) {
  const auto j = nlohmann::json::parse(
      error_json(ApiError{422, "invalid_scene", "bad \"x\"", "/lights/2/spot_cutoff"}));
  EXPECT_EQ(j.at("error").at("code"), "invalid_scene");
  EXPECT_EQ(j.at("error").at("message"), "bad \"x\"");
  EXPECT_EQ(j.at("error").at("path"), "/lights/2/spot_cutoff");
  EXPECT_EQ(j.size(), 1u);
  const auto k = nlohmann::json::parse(error_json(ApiError{400, "malformed_json", "no", ""}));
  EXPECT_FALSE(k.at("error").contains("path"));
  EXPECT_EQ(error_json(ApiError{400, "malformed_json", "no", ""}),
            R"({"error":{"code":"malformed_json","message":"no"}})");
}

}  // namespace
}  // namespace lightcast::api
