// camera.fit (issue 14): the fitting's math against values worked out by hand, the request
// pipeline (parse, validate, errors, hash) and a render whose silhouette touches the frame.
#include "core/camera_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>
#include <string>

#include "api/geometry_store.h"
#include "api/requests.h"
#include "api/scene_dump.h"
#include "api/scene_hash.h"
#include "api/scene_parser.h"
#include "core/camera.h"
#include "core/error.h"
#include "core/render.h"

namespace lightcast {
namespace {

using nlohmann::json;

const float kSqrt2 = std::sqrt(2.0f);

Camera fit_camera(CameraFit fit, ProjectionKind projection = ProjectionKind::perspective,
                  float fov_y = 90.0f) {
  Camera c;
  c.projection = projection;
  c.fov_y = fov_y;
  c.fit = fit;
  return c;
}

CameraFit no_margin(float azimuth = 0.0f, float elevation = 0.0f) {
  CameraFit f;
  f.azimuth = azimuth;
  f.elevation = elevation;
  f.margin = 0.0f;
  return f;
}

void expect_vec(const glm::vec3& got, const glm::vec3& want, float eps = 1e-5f) {
  EXPECT_NEAR(got.x, want.x, eps) << "x";
  EXPECT_NEAR(got.y, want.y, eps) << "y";
  EXPECT_NEAR(got.z, want.z, eps) << "z";
}

const BoundingSphere kUnit{{0, 0, 0}, 1.0f};

// d = r / sin(fov/2): the sphere tangent to the four planes of a 90-degree square frustum.
TEST(CameraFit, UnitSphereFov90IsSqrt2Away) {
  const Camera c = fitted_camera(fit_camera(no_margin()), kUnit, 1.0f);
  EXPECT_FALSE(c.fit);
  EXPECT_FALSE(c.view_matrix);
  expect_vec(c.position, {0, 0, kSqrt2});
  expect_vec(c.target, {0, 0, 0});
  expect_vec(c.up, {0, 1, 0});
  EXPECT_EQ(c.fov_y, 90.0f);
  // Halfway from the eye to the sphere; half a radius behind it.
  EXPECT_NEAR(c.near, (kSqrt2 - 1.0f) / 2.0f, 1e-6f);
  EXPECT_NEAR(c.far, kSqrt2 + 1.5f, 1e-6f);
  EXPECT_FALSE(check_camera(c));
}

TEST(CameraFit, WideAspectUsesTheVerticalFovTallTheHorizontal) {
  // Aspect 2: the horizontal half-angle atan(2) > 45 degrees, the vertical one binds.
  expect_vec(fitted_camera(fit_camera(no_margin()), kUnit, 2.0f).position, {0, 0, kSqrt2});
  // Aspect 0.5: the horizontal half-angle is atan(0.5), sin of it 1/sqrt(5).
  expect_vec(fitted_camera(fit_camera(no_margin()), kUnit, 0.5f).position, {0, 0, std::sqrt(5.0f)});
  // fov_y 60, aspect 1: 1 / sin(30) = 2.
  expect_vec(fitted_camera(fit_camera(no_margin(), ProjectionKind::perspective, 60.0f), kUnit, 1.0f)
                 .position,
             {0, 0, 2});
}

TEST(CameraFit, MarginFitsASphereOfRadiusROnePlusMargin) {
  CameraFit f = no_margin();
  f.margin = 0.25f;
  expect_vec(fitted_camera(fit_camera(f), kUnit, 1.0f).position, {0, 0, 1.25f * kSqrt2});
  EXPECT_NEAR(fitted_camera(fit_camera(f, ProjectionKind::orthographic), kUnit, 1.0f).height, 2.5f,
              1e-6f);
  // The default margin is 0.05.
  expect_vec(fitted_camera(fit_camera(CameraFit{}), {{0, 0, 0}, 2.0f}, 1.0f).position,
             {0, 0, 2.0f * 1.05f * kSqrt2});
}

TEST(CameraFit, OrthographicHeightIsTheDiameterOnTheTightSide) {
  const Camera c =
      fitted_camera(fit_camera(no_margin(), ProjectionKind::orthographic), kUnit, 1.0f);
  EXPECT_NEAR(c.height, 2.0f, 1e-6f);
  // Two radii in front of the eye; near and far as for perspective.
  expect_vec(c.position, {0, 0, 2});
  EXPECT_NEAR(c.near, 0.5f, 1e-6f);
  EXPECT_NEAR(c.far, 3.5f, 1e-6f);
  // Wide: still 2. Tall (aspect 0.5): the width is the diameter, the height twice that.
  EXPECT_NEAR(
      fitted_camera(fit_camera(no_margin(), ProjectionKind::orthographic), kUnit, 2.0f).height,
      2.0f, 1e-6f);
  EXPECT_NEAR(
      fitted_camera(fit_camera(no_margin(), ProjectionKind::orthographic), kUnit, 0.5f).height,
      4.0f, 1e-6f);
}

TEST(CameraFit, AzimuthAndElevationPlaceTheCamera) {
  auto at = [](float az, float el) {
    return fitted_camera(fit_camera(no_margin(az, el)), kUnit, 1.0f);
  };
  expect_vec(at(90, 0).position, {kSqrt2, 0, 0});  // counter-clockwise seen from +y
  EXPECT_EQ(at(90, 0).position.z, 0.0f);           // exactly: the multiples of 90 are exact
  expect_vec(at(-90, 0).position, {-kSqrt2, 0, 0});
  expect_vec(at(180, 0).position, {0, 0, -kSqrt2});
  expect_vec(at(450, 0).position, {kSqrt2, 0, 0});
  expect_vec(at(0, 30).position, {0, kSqrt2 * 0.5f, kSqrt2 * std::sqrt(3.0f) / 2});
  expect_vec(at(0, -30).position, {0, -kSqrt2 * 0.5f, kSqrt2 * std::sqrt(3.0f) / 2});
  expect_vec(at(0, 30).up, {0, 1, 0});
  // Straight down: up is then the camera's own, toward -z (the azimuth-0 side at the bottom).
  const Camera top = at(0, 90);
  expect_vec(top.position, {0, kSqrt2, 0});
  expect_vec(top.up, {0, 0, -1});
  EXPECT_FALSE(check_camera(top));
  const Camera bottom = at(90, -90);
  expect_vec(bottom.position, {0, -kSqrt2, 0});
  expect_vec(bottom.up, {1, 0, 0});
  EXPECT_FALSE(check_camera(bottom));
}

TEST(CameraFit, UpDefinesTheOrbitFrame) {
  // Up +z: the shortest turn from +y to +z takes azimuth 0 (+z) to -y, azimuth 90 to +x.
  Camera c = fit_camera(no_margin());
  c.up = {0, 0, 2};
  expect_vec(fitted_camera(c, kUnit, 1.0f).position, {0, -kSqrt2, 0});
  expect_vec(fitted_camera(c, kUnit, 1.0f).up, {0, 0, 1});
  c.fit->azimuth = 90;
  expect_vec(fitted_camera(c, kUnit, 1.0f).position, {kSqrt2, 0, 0});
  c.fit->azimuth = 0;
  c.fit->elevation = 90;
  expect_vec(fitted_camera(c, kUnit, 1.0f).position, {0, 0, kSqrt2});
}

TEST(CameraFit, OffCentreSphereAndGivenTarget) {
  expect_vec(fitted_camera(fit_camera(no_margin()), {{1, 2, 3}, 2.0f}, 1.0f).position,
             {1, 2, 3 + 2 * kSqrt2});
  // Target 0.5 to the right of the centre: the left plane binds; the centre at depth D with
  // (0.5 cos 45 + 1) / sin 45 = 0.5 + sqrt(2).
  Camera c = fit_camera(no_margin());
  c.target = {0.5f, 0, 0};
  c.fit->target_given = true;
  const Camera f = fitted_camera(c, kUnit, 1.0f);
  expect_vec(f.target, {0.5f, 0, 0});
  expect_vec(f.position, {0.5f, 0, 0.5f + kSqrt2});
  // The sphere is tangent to the left plane x = z of the view (signed distance 1).
  const glm::vec4 centre = view_matrix(f) * glm::vec4(0, 0, 0, 1);
  EXPECT_NEAR((centre.x - centre.z) / kSqrt2, 1.0f, 1e-5f);
  // A target far behind the sphere: the camera would stand behind it.
  c.target = {0, 0, -100};
  EXPECT_THROW(fitted_camera(c, kUnit, 1.0f), SceneError);
}

Object mesh_object(std::vector<float> positions, glm::mat4 model = glm::mat4(1.0f)) {
  Object o;
  Mesh m;
  m.positions = std::move(positions);
  o.geometry = std::move(m);
  o.model = model;
  return o;
}

TEST(CameraFit, BoundsOfTransformedAndSeveralObjects) {
  Scene s;
  EXPECT_FALSE(scene_bounds(s));
  s.objects.push_back(mesh_object({}));
  EXPECT_FALSE(scene_bounds(s));

  // A sphere primitive's tessellation has its extremes on the axes: the unit sphere.
  Object sphere;
  sphere.geometry = Primitive{Sphere{}};
  s.objects = {sphere};
  auto b = scene_bounds(s);
  ASSERT_TRUE(b);
  expect_vec(b->center, {0, 0, 0});
  EXPECT_NEAR(b->radius, 1.0f, 1e-5f);

  // Scaled by 2 and moved to x = 3.
  s.objects[0].model = glm::scale(glm::translate(glm::mat4(1.0f), {3, 0, 0}), glm::vec3(2.0f));
  b = scene_bounds(s);
  expect_vec(b->center, {3, 0, 0});
  EXPECT_NEAR(b->radius, 2.0f, 1e-5f);

  // Two meshes: points x = -3 and (translated by 4) x = 1 + 4 = 5; the box's centre x = 1, and
  // the farthest point (1, 3, 0) of the second mesh at distance 5 from it.
  s.objects = {
      mesh_object({-3, 0, 0, -3, 0, 0, -3, 0, 0}),
      mesh_object({1, 0, 0, -3, 3, 0, 1, 0, 0}, glm::translate(glm::mat4(1.0f), {4, 0, 0}))};
  b = scene_bounds(s);
  expect_vec(b->center, {1, 1.5f, 0});
  EXPECT_NEAR(b->radius, std::sqrt(16.0f + 2.25f), 1e-5f);
}

// ---------------------------------------------------------------------------------------------
// Through the request pipeline.

Scene prepared(const std::string& body) {
  auto r = api::parse_request(api::RequestBody{body}, api::Limits{});
  if (auto* e = std::get_if<api::ApiError>(&r)) {
    ADD_FAILURE() << e->status << " at " << e->path << ": " << e->message;
    return Scene{};
  }
  return std::get<Scene>(std::move(r));
}

const char* kSphereObjects = R"("objects":[{"primitive":{"type":"sphere","radius":1}}])";

TEST(CameraFitRequest, ParseFitsTheCameraOnceTheGeometryIsKnown) {
  const Scene s = prepared(std::string(R"({"image":{"width":200,"height":100},)") +
                           R"("camera":{"fov_y":90,"fit":{"azimuth":90,"margin":0}},)" +
                           R"("objects":[{"primitive":{"type":"sphere","radius":1},)" +
                           R"("transform":{"translate":[0,5,0]}}]})");
  EXPECT_FALSE(s.camera.fit);
  expect_vec(s.camera.target, {0, 5, 0});
  expect_vec(s.camera.position, {kSqrt2, 5, 0});  // wide: the vertical fov binds
}

TEST(CameraFitRequest, ModelFileIsLoadedForTheFit) {
  // A triangle of an OBJ file: its box's centre (0, 0.5, 0), the corners (+-2, 0, 0) at
  // sqrt(4.25) from it.
  const std::string body =
      R"({"camera":{"projection":"orthographic","fit":{"margin":0}},"image":{"width":100,)"
      R"("height":100},"objects":[{"file":{"format":"obj","data":"v -2 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\n"}}]})";
  const Scene s = prepared(body);
  EXPECT_NEAR(s.camera.height, 2 * std::sqrt(4.25f), 1e-5f);
  expect_vec(s.camera.target, {0, 0.5f, 0});
  // /v1/validate shows that camera, the objects as written.
  const api::Answer a = api::validate_request(body, api::Limits{});
  ASSERT_EQ(a.status, 200) << a.body;
  const json v = json::parse(a.body)["scene"];
  EXPECT_FALSE(v["camera"].contains("fit"));
  EXPECT_NEAR(v["camera"]["height"].get<double>(), 2 * std::sqrt(4.25), 1e-5);
  EXPECT_NEAR(v["camera"]["target"][1].get<double>(), 0.5, 1e-6);
  EXPECT_TRUE(v["objects"][0].contains("file"));
}

TEST(CameraFitRequest, ValidateShowsTheChosenCameraAndItRendersTheSame) {
  const std::string body =
      std::string(R"({"camera":{"fov_y":90,"fit":{"azimuth":0,"elevation":0,"margin":0}},)") +
      R"("image":{"width":100,"height":100},)" + kSphereObjects + "}";
  const api::Answer a = api::validate_request(body, api::Limits{});
  ASSERT_EQ(a.status, 200) << a.body;
  const json scene = json::parse(a.body)["scene"];
  const json& cam = scene["camera"];
  EXPECT_FALSE(cam.contains("fit"));
  EXPECT_NEAR(cam["position"][2].get<double>(), std::sqrt(2.0), 1e-6);
  EXPECT_EQ(cam["target"], json::parse("[0,0,0]"));
  EXPECT_EQ(cam["up"], json::parse("[0,1,0]"));
  EXPECT_EQ(cam["fov_y"], 90);
  EXPECT_NEAR(cam["near"].get<double>(), (std::sqrt(2.0) - 1) / 2, 1e-6);
  EXPECT_NEAR(cam["far"].get<double>(), std::sqrt(2.0) + 1.5, 1e-6);
  // The canonical scene sent back is the same frame: the same hash as the fit's (the ETag).
  EXPECT_EQ(api::scene_hash(prepared(body), "t"), api::scene_hash(prepared(scene.dump()), "t"));
  // Another fit, another hash.
  std::string other = body;
  other.replace(other.find("\"margin\":0"), 10, "\"margin\":0.5");
  EXPECT_NE(api::scene_hash(prepared(body), "t"), api::scene_hash(prepared(other), "t"));
}

// Stored geometry (a mesh and an OBJ file): the fit sees it as a render does, validate too
// (which keeps the refs).
TEST(CameraFitRequest, StoredGeometryIsFramed) {
  api::GeometryStore store(size_t{64} << 20);
  auto stored = [&](const std::string& body) {
    auto r = api::upload_geometry(body, false, {}, api::Limits{}, store);
    if (auto* e = std::get_if<api::ApiError>(&r)) {
      ADD_FAILURE() << e->path << ": " << e->message;
      return std::string();
    }
    return std::get<api::Upload>(r).stored->id;
  };
  // Box centre (0, 1, 0), farthest corners (+-2, 0, 0) at sqrt(5); the file's along z.
  const std::string mesh = stored(R"({"mesh":{"positions":[-2,0,0, 2,0,0, 0,2,0]}})");
  const std::string file =
      stored(R"({"file":{"format":"obj","data":"v 0 0 -2\nv 0 0 2\nv 0 2 0\nf 1 2 3\n"}})");
  for (const auto& [id, radius] :
       {std::pair{mesh, std::sqrt(5.0f)}, std::pair{file, std::sqrt(5.0f)}}) {
    const std::string body =
        R"({"camera":{"projection":"orthographic","fit":{"margin":0}},"image":{"width":10,)"
        R"("height":10},"objects":[{"ref":")" +
        id + R"(","transform":{"translate":[0,0,7]}}]})";
    api::RequestBody request{body};
    request.store = &store;
    auto r = api::parse_request(request, api::Limits{});
    ASSERT_TRUE(std::holds_alternative<Scene>(r)) << std::get<api::ApiError>(r).message;
    const Camera& c = std::get<Scene>(r).camera;
    EXPECT_NEAR(c.height, 2 * radius, 1e-5f);
    expect_vec(c.target, {0, 1, 7});
    const api::Answer v = api::validate_request(request, api::Limits{});
    ASSERT_EQ(v.status, 200) << v.body;
    const json scene = json::parse(v.body)["scene"];
    EXPECT_EQ(scene["objects"][0]["ref"], id);
    EXPECT_NEAR(scene["camera"]["height"].get<double>(), 2 * radius, 1e-5);
  }
}

// A scene dumped before its fit (requests fit first) keeps the fit and what it does not
// compute, and reads back as the same.
TEST(CameraFitRequest, UnfittedSceneDumpsTheFitAndReadsBack) {
  const std::string body =
      R"({"camera":{"target":[1,2,3],"up":[0,0,1],"fov_y":30,"fit":{"azimuth":10,"margin":0.5}},)"
      R"("objects":[]})";
  auto parsed = api::parse_scene(body, api::Limits{});
  ASSERT_TRUE(std::holds_alternative<Scene>(parsed));
  const json cam = json::parse(api::scene_json(std::get<Scene>(parsed)))["camera"];
  EXPECT_EQ(cam, json::parse(R"({"fit":{"azimuth":10,"elevation":0,"margin":0.5},)"
                             R"("target":[1,2,3],"up":[0,0,1],"projection":"perspective",)"
                             R"("fov_y":30})"));
  auto again =
      api::parse_scene(json{{"camera", cam}, {"objects", json::array()}}.dump(), api::Limits{});
  ASSERT_TRUE(std::holds_alternative<Scene>(again));
  const Camera& c = std::get<Scene>(again).camera;
  ASSERT_TRUE(c.fit);
  EXPECT_EQ(c.fit->azimuth, 10.0f);
  EXPECT_EQ(c.fit->margin, 0.5f);
  EXPECT_TRUE(c.fit->target_given);
}

void expect_422(const std::string& camera, const std::string& path,
                const std::string& objects = kSphereObjects) {
  const std::string body = R"({"camera":)" + camera + "," + objects + "}";
  for (const api::Answer& a : {api::render_request(api::RequestBody{body}, api::Limits{}),
                               api::validate_request(body, api::Limits{})}) {
    EXPECT_EQ(a.status, 422) << camera << ": " << a.body;
    EXPECT_EQ(a.error.path, path) << camera << ": " << a.error.message;
  }
}

TEST(CameraFitRequest, InvalidValuesAreRefusedAtTheirPointer) {
  expect_422(R"({"fit":{"elevation":90.5}})", "/camera/fit/elevation");
  expect_422(R"({"fit":{"elevation":-91}})", "/camera/fit/elevation");
  expect_422(R"({"fit":{"margin":-0.01}})", "/camera/fit/margin");
  expect_422(R"({"fit":{"margin":1}})", "/camera/fit/margin");
  expect_422(R"({"fit":{"azimuth":1e39}})", "/camera/fit/azimuth");  // not a float
  expect_422(R"({"fit":{"azimuth":"front"}})", "/camera/fit/azimuth");
  expect_422(R"({"fit":{"zoom":2}})", "/camera/fit/zoom");
  expect_422(R"({"fit":[0,0]})", "/camera/fit");
  // What fit computes cannot be given with it.
  expect_422(R"({"fit":{},"position":[0,0,5]})", "/camera/position");
  expect_422(R"({"fit":{},"view_matrix":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1]})",
             "/camera/view_matrix");
  expect_422(R"({"position":[0,0,5],"fit":{}})", "/camera/position");
  expect_422(R"({"fit":{},"near":0.5})", "/camera/near");
  expect_422(R"({"fit":{},"projection":"orthographic","height":3})", "/camera/height");
  expect_422(R"({"fit":{},"projection_matrix":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1]})",
             "/camera/projection_matrix");
  expect_422(R"({"fit":{},"up":[0,0,0]})", "/camera/up");
  expect_422(R"({"fit":{},"fov_y":180})", "/camera/fov_y");
  // Nothing to frame.
  expect_422(R"({"fit":{}})", "/camera/fit", R"("objects":[])");
  expect_422(R"({"fit":{}})", "/camera/fit", R"("objects":[{"mesh":{"positions":[]}}])");
  // A target behind the geometry.
  expect_422(R"({"fit":{},"target":[0,0,-100]})", "/camera/target");
}

TEST(CameraFitRequest, UpAlongTheDefaultViewIsNoProblemWithFit) {
  // Without fit, up +z with the default position (0,0,5) is parallel to the view: refused.
  EXPECT_EQ(
      api::validate_request(R"({"camera":{"up":[0,0,1]},"objects":[]})", api::Limits{}).status,
      422);
  const Scene s = prepared(std::string(R"({"camera":{"up":[0,0,1],"fit":{"margin":0}},)") +
                           R"("image":{"width":100,"height":100},)" + kSphereObjects + "}");
  // fov_y 45: 1 / sin(22.5 degrees), from -y.
  expect_vec(s.camera.position, {0, -1.0f / std::sin(glm::radians(22.5f)), 0}, 1e-4f);
}

// The fitted sphere touches the frame's tight side and does not cross it: the same camera with
// twice the field (twice the image) shows the sphere inside the middle window only, reaching its
// top and bottom rows.
TEST(CameraFitRender, SilhouetteTouchesTheTightSideAndStaysInside) {
  for (const char* projection : {"perspective", "orthographic"}) {
    SCOPED_TRACE(projection);
    const int w = 64, h = 48;
    Scene s = prepared(std::string(R"({"camera":{"projection":")") + projection +
                       R"(","fit":{"azimuth":30,"elevation":20,"margin":0}},)" +
                       R"("image":{"width":64,"height":48,"background":[0,0,0,0]},)" +
                       R"("objects":[{"primitive":{"type":"sphere","radius":1.5},)" +
                       R"("transform":{"translate":[1,2,3],"rotate":[40,1,1,0]}}]})");
    if (s.camera.projection == ProjectionKind::perspective) {
      s.camera.fov_y = 2.0f * glm::degrees(std::atan(2.0f * std::tan(glm::radians(45.0f) / 2)));
    } else {
      s.camera.height *= 2.0f;
    }
    s.image.width = 2 * w;
    s.image.height = 2 * h;
    const Image img = render(s);
    int top = 1 << 30, bottom = -1, left = 1 << 30, right = -1;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x)
        if (img.pixel(x, y)[3] > 0.0f) {
          top = std::min(top, y), bottom = std::max(bottom, y);
          left = std::min(left, x), right = std::max(right, x);
        }
    // The window of the fitted frame: x in [32, 96), y in [24, 72).
    EXPECT_GE(top, h / 2);
    EXPECT_LE(top, h / 2 + 1);
    EXPECT_LE(bottom, h / 2 + h - 1);
    EXPECT_GE(bottom, h / 2 + h - 2);
    EXPECT_GT(left, w / 2 + 2);  // the wide sides have room
    EXPECT_LT(right, w / 2 + w - 3);
  }
}

}  // namespace
}  // namespace lightcast
