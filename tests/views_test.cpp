// Several views in one request (issue 14 part 6): every view's image is the bytes a request of
// that view alone answers, whether a list of views, a turntable or an animated PNG; the
// multipart/mixed answer split by Python's email package and the APNG by apngdis and pngcheck
// (independent readers), its chunk sequence checked against the APNG specification here.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "api/requests.h"
#include "api/scene_hash.h"
#include "api/scene_parser.h"

namespace lightcast {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// Torus and box under two lights, with a scene camera the views merge over.
json base_scene() {
  return json::parse(R"({
    "camera": {"position": [0, 0, 4], "target": [0, 0, 0], "fov_y": 40},
    "image": {"width": 64, "height": 48, "background": [0.1, 0.1, 0.1, 1]},
    "lights": [{"position": [1, 1, 1, 0]}, {"position": [-2, 1, 3, 1], "diffuse": [0.3, 0.3, 0.6, 1]}],
    "objects": [
      {"primitive": {"type": "torus", "segments": 32, "rings": 16},
       "material": {"diffuse": [0.8, 0.3, 0.2, 1], "specular": [1, 1, 1, 1], "shininess": 30}},
      {"primitive": {"type": "box", "size": [0.6, 0.6, 0.6]}, "shading": "phong",
       "transform": {"translate": [0.2, 0.1, 0.3]}}
    ]})");
}

api::Answer render(const json& scene) {
  return api::render_request(scene.dump(), api::Limits{});
}

std::string temp_path(const std::string& name) {
  return (fs::temp_directory_path() /
          ("lightcast_views_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

std::string run(const std::string& command) {
  std::string out;
  FILE* p = ::popen(command.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  EXPECT_EQ(::pclose(p), 0) << command;
  return out;
}

struct Part {
  std::string content_type, view, filename, body;
};

// The parts of a multipart/mixed answer as Python's email package reads them.
std::vector<Part> split_multipart(const api::Answer& a) {
  const std::string dir = temp_path("parts");
  fs::create_directories(dir);
  write_file(dir + "/body", a.body);
  const std::string listing =
      run("python3 " LIGHTCAST_SOURCE_DIR "/tests/views/parse_multipart.py '" + a.content_type +
          "' " + dir + "/body " + dir);
  std::vector<Part> parts;
  std::istringstream lines(listing);
  std::string line;
  for (size_t n = 0; std::getline(lines, line); ++n) {
    Part p;
    std::istringstream fields(line);
    std::getline(fields, p.content_type, '\t');
    std::getline(fields, p.view, '\t');
    std::getline(fields, p.filename, '\t');
    p.body = read_file(dir + "/" + std::to_string(n) + ".bin");
    parts.push_back(std::move(p));
  }
  fs::remove_all(dir);
  return parts;
}

// The scene with `camera` and `image` (replacing the scene's), as a request of one view.
std::string single(json camera, json image = nullptr) {
  json s = base_scene();
  s["camera"] = std::move(camera);
  if (!image.is_null()) s["image"] = std::move(image);
  const api::Answer a = render(s);
  EXPECT_TRUE(a.ok()) << a.body;
  EXPECT_EQ(a.content_type, "image/png");
  return a.body;
}

TEST(Views, EachViewIsTheSingleRequestOfItsMergedCameraAndImage) {
  json s = base_scene();
  s["views"] = json::parse(R"([
    {"camera": {"position": [3, 2, 4]}},
    {"camera": {"projection": "orthographic", "height": 3, "position": [0, 4, 0.5]},
     "image": {"width": 50, "height": 30, "samples": 4}},
    {"image": {"background": [0, 0, 1, 0.5]}},
    {"camera": {"fit": {"azimuth": 30, "elevation": 20}}}
  ])");
  const api::Answer a = render(s);
  ASSERT_TRUE(a.ok()) << a.body;
  ASSERT_EQ(a.content_type.rfind("multipart/mixed; boundary=", 0), 0u) << a.content_type;
  const std::vector<Part> parts = split_multipart(a);
  ASSERT_EQ(parts.size(), 4u);
  // Each view's camera and image spelled out: the scene's with the view's fields over them.
  const json image = base_scene()["image"];
  json image1 = image;
  image1["width"] = 50, image1["height"] = 30, image1["samples"] = 4;
  json image2 = image;
  image2["background"] = {0, 0, 1, 0.5};
  const std::vector<std::string> want = {
      single(json::parse(R"({"position": [3, 2, 4], "target": [0, 0, 0], "fov_y": 40})")),
      single(json::parse(R"({"position": [0, 4, 0.5], "target": [0, 0, 0],
                             "projection": "orthographic", "height": 3})"),
             image1),
      single(json::parse(R"({"position": [0, 0, 4], "target": [0, 0, 0], "fov_y": 40})"), image2),
      single(json::parse(R"({"fit": {"azimuth": 30, "elevation": 20}, "fov_y": 40})"))};
  for (size_t i = 0; i < parts.size(); ++i) {
    EXPECT_EQ(parts[i].content_type, "image/png") << i;
    EXPECT_EQ(parts[i].view, std::to_string(i));
    EXPECT_EQ(parts[i].filename, "view-" + std::to_string(i) + ".png");
    EXPECT_TRUE(parts[i].body == want[i]) << "view " << i << " differs from its single request";
  }
  // The views differ from one another (the comparison above is not of one image four times).
  EXPECT_NE(want[0], want[2]);
  EXPECT_NE(want[0], want[3]);
}

TEST(Views, TurntableOrbitsTheTargetFromTheCamerasDistance) {
  // From (0, 0, 4) about +y, 4 frames: azimuth 0, 90, 180, 270 put the camera on +z, +x, -z, -x
  // (camera.fit's convention), 4 from the target.
  json s = base_scene();
  s["turntable"] = {{"frames", 4}};
  const api::Answer a = render(s);
  ASSERT_TRUE(a.ok()) << a.body;
  const std::vector<Part> parts = split_multipart(a);
  ASSERT_EQ(parts.size(), 4u);
  const std::vector<std::vector<float>> positions = {{0, 0, 4}, {4, 0, 0}, {0, 0, -4}, {-4, 0, 0}};
  for (size_t k = 0; k < 4; ++k) {
    const std::string want =
        single(json{{"position", positions[k]}, {"target", {0, 0, 0}}, {"fov_y", 40}});
    EXPECT_TRUE(parts[k].body == want) << "frame " << k;
  }
  EXPECT_NE(parts[0].body, parts[1].body);
}

TEST(Views, TurntableWithElevationAndAxis) {
  // About +x: azimuth 0 looks from the shortest rotation of +z that takes +y to +x, which is +z
  // itself (about -z); azimuth 90 from up x front = x x z = -y, 270 from +y; up is the axis.
  json s = base_scene();
  s["camera"]["up"] = {0, 1, 0};
  s["turntable"] = {{"frames", 2}, {"axis", {1, 0, 0}}, {"elevation", 0}, {"azimuth", 90}};
  const api::Answer a = render(s);
  ASSERT_TRUE(a.ok()) << a.body;
  const std::vector<Part> parts = split_multipart(a);
  ASSERT_EQ(parts.size(), 2u);
  EXPECT_TRUE(
      parts[0].body ==
      single(
          json{{"position", {0, -4, 0}}, {"target", {0, 0, 0}}, {"up", {1, 0, 0}}, {"fov_y", 40}}));
  EXPECT_TRUE(
      parts[1].body ==
      single(
          json{{"position", {0, 4, 0}}, {"target", {0, 0, 0}}, {"up", {1, 0, 0}}, {"fov_y", 40}}));
}

TEST(Views, TurntableOfAFittedCameraIsFitFromEachAzimuth) {
  json s = base_scene();
  s["camera"] =
      json::parse(R"({"fit": {"elevation": 10, "margin": 0.1}, "projection": "orthographic"})");
  s["turntable"] = {{"frames", 3}, {"elevation", 25}};
  const api::Answer a = render(s);
  ASSERT_TRUE(a.ok()) << a.body;
  const std::vector<Part> parts = split_multipart(a);
  ASSERT_EQ(parts.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const json camera = {{"fit", {{"azimuth", 120 * k}, {"elevation", 25}, {"margin", 0.1}}},
                         {"projection", "orthographic"}};
    EXPECT_TRUE(parts[size_t(k)].body == single(camera)) << "frame " << k;
  }
}

// The chunks of a PNG file: type and data.
std::vector<std::pair<std::string, std::string>> chunks(const std::string& png) {
  std::vector<std::pair<std::string, std::string>> out;
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  size_t at = 8;
  const auto u32 = [&](size_t p) {
    return uint32_t(uint8_t(png[p])) << 24 | uint32_t(uint8_t(png[p + 1])) << 16 |
           uint32_t(uint8_t(png[p + 2])) << 8 | uint32_t(uint8_t(png[p + 3]));
  };
  while (at + 12 <= png.size()) {
    const uint32_t length = u32(at);
    out.emplace_back(png.substr(at + 4, 4), png.substr(at + 8, length));
    at += 12 + length;
  }
  EXPECT_EQ(at, png.size());
  return out;
}

uint32_t be32(const std::string& s, size_t at) {
  return uint32_t(uint8_t(s[at])) << 24 | uint32_t(uint8_t(s[at + 1])) << 16 |
         uint32_t(uint8_t(s[at + 2])) << 8 | uint32_t(uint8_t(s[at + 3]));
}

std::vector<uint8_t> pixels(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) return {};
  const OIIO::ImageSpec& spec = in->spec();
  std::vector<uint8_t> p(spec.image_pixels() * size_t(spec.nchannels));
  in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, p.data());
  return p;
}

TEST(Views, AnimatedPngHoldsEveryViewAsAFrame) {
  json s = base_scene();
  s["turntable"] = {{"frames", 5}};
  s["output"] = {{"animated", true}, {"frame_delay_ms", 40}};
  const api::Answer a = render(s);
  ASSERT_TRUE(a.ok()) << a.body;
  EXPECT_EQ(a.content_type, "image/apng");
  const std::string path = temp_path("anim.png");
  write_file(path, a.body);
  // pngcheck knows the APNG chunks' layout and checks every CRC.
  ASSERT_TRUE(fs::exists("/usr/bin/pngcheck")) << "pngcheck not installed";
  EXPECT_EQ(std::system(("/usr/bin/pngcheck -q " + path + " > /dev/null").c_str()), 0);

  // The APNG specification: acTL before the first IDAT with the frame count and plays (0:
  // forever); one fcTL per frame, fcTL and fdAT numbered 0, 1, 2, ... in file order; frame 0's
  // data in IDAT; each frame's fcTL gives the full size at offset 0, the delay 40/1000.
  const auto c = chunks(a.body);
  ASSERT_GE(c.size(), 3u);
  EXPECT_EQ(c[0].first, "IHDR");
  EXPECT_EQ(c[1].first, "acTL");
  EXPECT_EQ(be32(c[1].second, 0), 5u);
  EXPECT_EQ(be32(c[1].second, 4), 0u);
  uint32_t next = 0, frames = 0;
  bool seen_idat = false;
  for (const auto& [type, data] : c) {
    if (type == "fcTL") {
      ASSERT_EQ(data.size(), 26u);
      EXPECT_EQ(be32(data, 0), next++);
      EXPECT_EQ(be32(data, 4), 64u);
      EXPECT_EQ(be32(data, 8), 48u);
      EXPECT_EQ(be32(data, 12), 0u);
      EXPECT_EQ(be32(data, 16), 0u);
      EXPECT_EQ((uint8_t(data[20]) << 8) | uint8_t(data[21]), 40);
      EXPECT_EQ((uint8_t(data[22]) << 8) | uint8_t(data[23]), 1000);
      EXPECT_EQ(data[25], 0) << "blend source: each frame replaces the canvas";
      ++frames;
    } else if (type == "fdAT") {
      EXPECT_EQ(be32(data, 0), next++);
      EXPECT_GE(frames, 2u) << "fdAT only after frame 0";
    } else if (type == "IDAT") {
      EXPECT_EQ(frames, 1u) << "IDAT is frame 0's";
      seen_idat = true;
    }
  }
  EXPECT_TRUE(seen_idat);
  EXPECT_EQ(frames, 5u);
  EXPECT_EQ(c.back().first, "IEND");

  // apngdis (Debian's APNG disassembler) takes the frames apart; each decodes to the pixels of
  // the single request of its camera.
  ASSERT_TRUE(fs::exists("/usr/bin/apngdis")) << "apngdis not installed";
  const std::string dir = temp_path("frames");
  fs::create_directories(dir);
  // (apngdis writes the frames beside its input.)
  fs::copy_file(path, dir + "/anim.png");
  run("/usr/bin/apngdis " + dir + "/anim.png frame > /dev/null");
  // The same turntable as multipart/mixed (each part its single request's bytes: above).
  json one = base_scene();
  one["turntable"] = {{"frames", 5}};
  const std::vector<Part> parts = split_multipart(render(one));
  ASSERT_EQ(parts.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    const std::string frame = dir + "/frame" + std::to_string(k + 1) + ".png";
    ASSERT_TRUE(fs::exists(frame)) << frame;
    EXPECT_EQ(read_file(dir + "/frame" + std::to_string(k + 1) + ".txt"), "delay=40/1000\n");
    const std::string single_path = temp_path("single.png");
    write_file(single_path, parts[size_t(k)].body);
    const std::vector<uint8_t> want = pixels(single_path);
    ASSERT_FALSE(want.empty());
    EXPECT_TRUE(pixels(frame) == want) << "frame " << k;
    fs::remove(single_path);
  }
  // A decoder that knows no APNG shows frame 0: the default image is view 0.
  json first = base_scene();
  const std::string first_path = temp_path("first.png");
  write_file(first_path, render(first).body);
  EXPECT_TRUE(pixels(path) == pixels(first_path));
  fs::remove(first_path);
  fs::remove_all(dir);
  fs::remove(path);
}

api::ApiError error_of(const json& scene) {
  const api::Answer a = render(scene);
  EXPECT_FALSE(a.ok());
  return a.error;
}

TEST(Views, InvalidViewsAreRefusedAtTheirPointer) {
  json s = base_scene();
  s["views"] = json::array();
  EXPECT_EQ(error_of(s).path, "/views");
  s["views"] = json::parse(R"([{}, {"camera": {"fov": 3}}])");
  EXPECT_EQ(error_of(s).path, "/views/1/camera/fov");
  s["views"] = json::parse(R"([{"lights": []}])");
  EXPECT_EQ(error_of(s).path, "/views/0/lights");
  s["views"] = json::parse(R"([{"camera": {"projection": "orthographic", "fov_y": 30}}])");
  EXPECT_EQ(error_of(s).path, "/views/0/camera/fov_y");
  s["views"] = json::parse(R"([{"image": {"width": 0}}])");
  EXPECT_EQ(error_of(s).path, "/views/0/image/width");
  s["views"] = json::parse(R"([{"camera": {"position": [0, 0, 0]}}])");  // on the target
  EXPECT_EQ(error_of(s).status, 422);
  s["views"] = json::parse(R"([{}, {"image": {"width": 32}}])");
  s["output"] = {{"animated", true}};
  const api::ApiError sizes = error_of(s);
  EXPECT_EQ(sizes.path, "/views/1/image");
  EXPECT_EQ(sizes.status, 422);
  s.erase("views");
  EXPECT_EQ(error_of(s).path, "/output/animated");
  s.erase("output");
  s["views"] = json::parse(R"([{}])");
  s["turntable"] = json::object();
  EXPECT_EQ(error_of(s).path, "/turntable");
  s.erase("views");
  s["turntable"] = {{"frames", 0}};
  EXPECT_EQ(error_of(s).path, "/turntable/frames");
  s["turntable"] = {{"axis", {0, 0, 0}}};
  EXPECT_EQ(error_of(s).path, "/turntable/axis");
  s["turntable"] = {{"elevation", 91}};
  EXPECT_EQ(error_of(s).path, "/turntable/elevation");
  s["turntable"] = json::object();
  s["camera"] = {{"view_matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -4, 1}}};
  EXPECT_EQ(error_of(s).path, "/camera/view_matrix");
  // Views are a render's: the per-vertex answer has one camera.
  s = base_scene();
  s["views"] = json::parse(R"([{}])");
  const api::Answer v = api::vertex_colors_request(s.dump(), api::Limits{});
  EXPECT_EQ(v.status, 422);
  EXPECT_EQ(v.error.path, "/views");
}

TEST(Views, CountAndPixelsAreLimited) {
  api::Limits limits;
  limits.max_views = 3;
  json s = base_scene();
  s["views"] = json::parse(R"([{}, {}, {}, {}])");
  api::Answer a = api::render_request(s.dump(), limits);
  EXPECT_EQ(a.status, 413);
  EXPECT_EQ(a.error.path, "/views");
  s.erase("views");
  s["turntable"] = {{"frames", 4}};
  a = api::render_request(s.dump(), limits);
  EXPECT_EQ(a.status, 413);
  EXPECT_EQ(a.error.path, "/turntable/frames");
  s["turntable"] = json::object();  // the default 36 frames
  a = api::render_request(s.dump(), limits);
  EXPECT_EQ(a.status, 413);
  EXPECT_EQ(a.error.path, "/turntable");
  // 64 x 48 = 3072 pixels a view: three views are 9216.
  limits.max_views = 360;
  limits.max_view_pixels = 9215;
  s["turntable"] = {{"frames", 3}};
  a = api::render_request(s.dump(), limits);
  EXPECT_EQ(a.status, 413);
  EXPECT_EQ(a.error.path, "/turntable/frames");
  limits.max_view_pixels = 9216;
  a = api::render_request(s.dump(), limits);
  EXPECT_TRUE(a.ok()) << a.body;
  EXPECT_EQ(a.pixels, 9216u);
}

TEST(Views, HashAndValidateShowTheViews) {
  json s = base_scene();
  s["views"] = json::parse(R"([{"camera": {"position": [3, 2, 4]}}])");
  const auto parse = [](const json& j) {
    return std::get<Scene>(api::parse_scene(j.dump(), api::Limits{}));
  };
  json other = s;
  other["views"][0]["camera"]["position"] = {3, 2, 5};
  EXPECT_NE(api::scene_hash(parse(s), ""), api::scene_hash(parse(other), ""));
  json animated = s;
  animated["output"] = {{"animated", true}};
  EXPECT_NE(api::scene_hash(parse(s), ""), api::scene_hash(parse(animated), ""));
  // /v1/validate: each view's camera in full, merged over the scene's.
  const api::Answer v = api::validate_request(s.dump(), api::Limits{});
  ASSERT_TRUE(v.ok()) << v.body;
  const json scene = json::parse(v.body)["scene"];
  ASSERT_EQ(scene["views"].size(), 1u);
  EXPECT_EQ(scene["views"][0]["camera"]["position"], json({3, 2, 4}));
  EXPECT_EQ(scene["views"][0]["camera"]["fov_y"], 40);
  EXPECT_EQ(scene["views"][0]["image"]["width"], 64);
  EXPECT_EQ(scene["output"]["animated"], false);
  // A turntable is shown as its frames' views, which render the same when sent back.
  json t = base_scene();
  t["turntable"] = {{"frames", 2}};
  const api::Answer tv = api::validate_request(t.dump(), api::Limits{});
  ASSERT_TRUE(tv.ok()) << tv.body;
  const json dumped = json::parse(tv.body)["scene"];
  ASSERT_EQ(dumped["views"].size(), 2u);
  EXPECT_FALSE(dumped.contains("turntable"));
  EXPECT_EQ(render(t).body, render(dumped).body);
}

TEST(Views, CliWritesOneFilePerViewOrOneAnimation) {
  json s = base_scene();
  s["turntable"] = {{"frames", 3}};
  const std::string dir = temp_path("cli");
  fs::create_directories(dir);
  write_file(dir + "/scene.json", s.dump());
  run(std::string(LIGHTCAST_CLI) + " render " + dir + "/scene.json -o " + dir + "/out.png");
  const std::vector<Part> parts = split_multipart(render(s));
  ASSERT_EQ(parts.size(), 3u);
  for (size_t k = 0; k < 3; ++k)
    EXPECT_TRUE(read_file(dir + "/out-" + std::to_string(k) + ".png") == parts[k].body) << k;
  EXPECT_FALSE(fs::exists(dir + "/out.png"));
  s["output"] = {{"animated", true}};
  write_file(dir + "/scene.json", s.dump());
  run(std::string(LIGHTCAST_CLI) + " render " + dir + "/scene.json -o " + dir + "/anim.png");
  EXPECT_TRUE(read_file(dir + "/anim.png") == render(s).body);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace lightcast
