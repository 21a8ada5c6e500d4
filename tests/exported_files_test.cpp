// Files as real exporters write them: glmark2's horse (glmark2-data) converted by assimp
// (assimp-utils; tools/install-deps.sh installs both) into every format the loaders read, then
// loaded through the request path (parse, attach_parts with multipart parts, load_files) and
// rendered. Every format must give the same triangles and nearly the same image.
//
// assimp writes, from the one 3DS mesh: OBJ + MTL (`illum 1`, `Ks 1 1 1`, no `Ns`), ASCII and
// binary PLY and STL, glTF with its buffer in a separate .bin (the "glTF separate" layout), GLB.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "api/file_parts.h"
#include "api/geometry_store.h"
#include "api/requests.h"
#include "core/render.h"

namespace lightcast {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const char* kHorse = "/usr/share/glmark2/models/horse.3ds";
constexpr size_t kHorseTriangles = 7172;  // assimp's count for horse.3ds (`assimp info`)

std::string read_all(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The horse converted once for all tests, in a temporary directory.
class Exported : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("lightcast-exported-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    if (!fs::exists(kHorse) || std::system("command -v assimp > /dev/null 2>&1") != 0) return;
    // assimp's export format ids: obj, ply / plyb, stl / stlb, gltf2 (.gltf + .bin), glb2.
    const std::vector<std::pair<std::string, std::string>> exports = {
        {"obj", "horse.obj"}, {"ply", "horse.ply"},         {"plyb", "horse-binary.ply"},
        {"stl", "horse.stl"}, {"stlb", "horse-binary.stl"}, {"gltf2", "horse.gltf"},
        {"glb2", "horse.glb"}};
    for (const auto& [id, name] : exports) {
      const std::string command = "cd '" + dir_.string() + "' && assimp export '" + kHorse + "' '" +
                                  name + "' -f" + id + " > /dev/null 2>&1";
      if (std::system(command.c_str()) != 0) return;
    }
    converted_ = true;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

 public:
  static const fs::path& dir() { return dir_; }

 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists(kHorse)) << kHorse << " is missing: run tools/install-deps.sh";
    ASSERT_TRUE(converted_) << "assimp export failed or assimp is missing (assimp-utils): run "
                               "tools/install-deps.sh";
  }

  static fs::path dir_;
  static bool converted_;
};
fs::path Exported::dir_;
bool Exported::converted_ = false;

std::string file(const std::string& name) {
  return read_all(Exported::dir() / name);
}

// One format's request: the file object and its parts.
struct Source {
  std::string label;
  json file;
  api::FileParts parts;
};

// The scene every format is rendered in: the object's own material is the MTL's and the glTF's
// diffuse (0.752941251, from the 3DS), so that PLY and STL (which carry none) look the same;
// the global ambient is 0, since the formats' ambient differs by their mappings (MTL Ka is half
// the diffuse, glTF's ambient is its base colour: docs/API.md) and is not what is compared.
json horse_scene(const json& file, const std::string& normals) {
  const double kd = 0.752941251;
  return {
      {"camera", {{"position", {0.4, 0.6, 2.6}}, {"target", {0, 0, 0}}, {"fov_y", 40}}},
      {"image", {{"width", 160}, {"height", 160}}},
      {"lighting", {{"ambient", {0, 0, 0, 1}}}},
      {"lights",
       {{{"type", "directional"}, {"direction", {0.3, 0.5, 1}}},
        {{"type", "directional"}, {"direction", {-1, 0.2, 0.3}}, {"diffuse", {0.3, 0.3, 0.4}}}}},
      {"objects",
       {{{"name", "horse"},
         {"file", file},
         {"normals", {{"mode", normals}}},
         {"material", {{"diffuse", {kd, kd, kd}}, {"specular", {0, 0, 0}}}}}}}};
}

struct Rendered {
  size_t triangles = 0;
  Image image;
};

Rendered render_source(const Source& s, const std::string& normals) {
  const std::string body = horse_scene(s.file, normals).dump();
  auto result = api::prepare_scene(body, s.parts, api::Limits{});
  if (auto* e = std::get_if<api::ApiError>(&result)) {
    ADD_FAILURE() << s.label << ": " << e->status << " " << e->path << ": " << e->message;
    return {};
  }
  const Scene& scene = std::get<Scene>(result);
  Rendered r;
  for (const Object& o : scene.objects)
    if (const auto* f = std::get_if<FileGeometry>(&o.geometry); f && f->loaded)
      r.triangles += f->loaded->mesh.triangle_count();
  r.image = render(scene);
  return r;
}

struct Difference {
  double mean = 0;       // mean absolute difference per channel (RGB), in 8-bit levels
  double differing = 0;  // fraction of pixels with a channel more than 8 levels apart
  double covered = 0;    // fraction of pixels the model covers in `a` (not the black clear)
};

Difference compare(const Image& a, const Image& b) {
  Difference d;
  const size_t n = size_t(a.width) * size_t(a.height);
  if (n == 0 || a.width != b.width || a.height != b.height) return {255, 1, 0};
  double sum = 0;
  size_t differing = 0, covered = 0;
  for (size_t p = 0; p < n; ++p) {
    float worst = 0;
    bool any = false;
    for (int c = 0; c < 3; ++c) {
      const float x = a.rgba[4 * p + size_t(c)] * 255.0f, y = b.rgba[4 * p + size_t(c)] * 255.0f;
      sum += std::abs(x - y);
      worst = std::max(worst, std::abs(x - y));
      any = any || x > 0.5f;
    }
    if (worst > 8.0f) ++differing;
    if (any) ++covered;
  }
  d.mean = sum / double(3 * n);
  d.differing = double(differing) / double(n);
  d.covered = double(covered) / double(n);
  return d;
}

// The sources, the .gltf's buffer as the part of the name its URI gives ("horse.bin").
std::vector<Source> horse_sources(std::string (*file)(const std::string&), bool with_stl) {
  std::vector<Source> out;
  out.push_back({"obj+mtl",
                 {{"format", "obj"}, {"part", "horse.obj"}, {"mtl_part", "horse.mtl"}},
                 {{"horse.obj", file("horse.obj")}, {"horse.mtl", file("horse.mtl")}}});
  out.push_back({"ply (ascii)",
                 {{"format", "ply"}, {"part", "horse.ply"}},
                 {{"horse.ply", file("horse.ply")}}});
  out.push_back({"ply (binary)",
                 {{"format", "ply"}, {"part", "horse.ply"}},
                 {{"horse.ply", file("horse-binary.ply")}}});
  out.push_back({"gltf + bin",
                 {{"format", "gltf"}, {"part", "horse.gltf"}},
                 {{"horse.gltf", file("horse.gltf")}, {"horse.bin", file("horse.bin")}}});
  out.push_back(
      {"glb", {{"format", "glb"}, {"part", "horse.glb"}}, {{"horse.glb", file("horse.glb")}}});
  if (with_stl) {
    out.push_back({"stl (ascii)",
                   {{"format", "stl"}, {"part", "horse.stl"}},
                   {{"horse.stl", file("horse.stl")}}});
    out.push_back({"stl (binary)",
                   {{"format", "stl"}, {"part", "horse.stl"}},
                   {{"horse.stl", file("horse-binary.stl")}}});
  }
  return out;
}

// How close "closely matching" is. The formats hold the same float positions and normals
// (assimp prints them with enough digits to read back as the same floats, or writes the floats
// as they are), and here the images come out identical, bit for bit. The bounds leave room for
// what rounding could move without anything being wrong: a vertex a float ulp away puts a
// silhouette pixel's sample on the other side of an edge. At 160x160 with the model on ~1/10
// of the pixels, even a few dozen such pixels are < 1% of the image and < 1 level averaged over
// it. A real mismatch changes most of the model's pixels by tens of levels, far over both: the
// MTL's white highlight (before illum was honoured) measured 15.6 levels mean and 10% of the
// pixels differing; a mirrored, unrotated or missing model is worse.
constexpr double kMaxMeanLevels = 1.0;
constexpr double kMaxDifferingFraction = 0.01;

void expect_close(const Rendered& a, const Rendered& b, const std::string& what) {
  const Difference d = compare(a.image, b.image);
  EXPECT_GT(d.covered, 0.05) << what << ": the model is not in the image";
  EXPECT_LT(d.mean, kMaxMeanLevels) << what;
  EXPECT_LT(d.differing, kMaxDifferingFraction) << what;
}

// Every source in `normals` mode: the same triangle count, and each image close to the first's.
void expect_all_alike(const std::vector<Source>& list, const std::string& normals) {
  std::vector<Rendered> images;
  for (const Source& s : list) {
    images.push_back(render_source(s, normals));
    EXPECT_EQ(images.back().triangles, kHorseTriangles) << s.label;
  }
  for (size_t k = 1; k < list.size(); ++k)
    expect_close(images[0], images[k],
                 list[k].label + " vs " + list[0].label + " (" + normals + ")");
}

TEST_F(Exported, EveryFormatHasTheSameTrianglesAndNearlyTheSameImage) {
  // With the files' normals (OBJ vn, PLY nx ny nz, glTF NORMAL; all assimp's smooth normals),
  // every format but STL, which has only facet normals.
  expect_all_alike(horse_sources(file, false), "auto");
}

TEST_F(Exported, EveryFormatWithStlIsTheSameFaceted) {
  // STL shares no vertices and its normals are facet normals: compared with every other format
  // faceted (each triangle lit with its own plane's normal, whatever the file's are).
  expect_all_alike(horse_sources(file, true), "faceted");
}

TEST_F(Exported, ObjIsNotBlownOutWhereTheGlbIsShaded) {
  // The MTL's own colours in the default GL scene (global ambient 0.2): `illum 1` means no
  // highlight, so its Ks 1 1 1 with no Ns (tinyobjloader's shininess 1) is not a white wash
  // over every lit pixel. The GLB's base colour is its diffuse (and ambient): the same diffuse.
  json obj =
      horse_scene({{"format", "obj"}, {"part", "horse.obj"}, {"mtl_part", "horse.mtl"}}, "auto");
  json glb = horse_scene({{"format", "glb"}, {"part", "horse.glb"}}, "auto");
  obj.erase("lighting");
  glb.erase("lighting");
  const api::FileParts parts = {{"horse.obj", file("horse.obj")},
                                {"horse.mtl", file("horse.mtl")},
                                {"horse.glb", file("horse.glb")}};
  auto image = [&](const json& scene) {
    auto result = api::prepare_scene(scene.dump(), parts, api::Limits{});
    EXPECT_TRUE(std::holds_alternative<Scene>(result));
    return std::holds_alternative<Scene>(result) ? render(std::get<Scene>(result)) : Image{};
  };
  const Image a = image(obj), b = image(glb);
  ASSERT_EQ(a.rgba.size(), b.rgba.size());
  size_t white = 0, covered = 0;
  for (size_t p = 0; p < size_t(a.width) * size_t(a.height); ++p) {
    if (b.rgba[4 * p] > 0.002f) ++covered;
    if (a.rgba[4 * p] > 0.99f && a.rgba[4 * p + 1] > 0.99f && a.rgba[4 * p + 2] > 0.99f) ++white;
  }
  ASSERT_GT(covered, 1000u);
  EXPECT_LT(double(white) / double(covered), 0.02) << "the OBJ is blown out white";
  // They differ by the ambient term alone: the global 0.2 times the GLB's ambient (its base
  // colour, 0.752941251) less the MTL's Ka (0.376470625), 0.0752941 (19.2 levels), on every
  // pixel of the model; elsewhere both are the black clear colour. The diffuse is the same.
  const float ambient = 0.2f * (0.752941251f - 0.376470625f);
  double off = 0;
  for (size_t p = 0; p < size_t(a.width) * size_t(a.height); ++p) {
    const bool model = b.rgba[4 * p] > 0.002f;
    for (int c = 0; c < 3; ++c) {
      const float d = b.rgba[4 * p + size_t(c)] - a.rgba[4 * p + size_t(c)];
      off += std::abs(d - (model ? ambient : 0.0f));
    }
  }
  EXPECT_LT(off * 255.0 / double(3 * covered), 0.25) << "levels off the ambient difference";
  // And the whole answer as the server sends it.
  const api::Answer answer =
      api::render_request(obj.dump(), parts, api::Limits{}, ImageFormat::png);
  EXPECT_TRUE(answer.ok()) << answer.body;
}

TEST_F(Exported, TheGltfBufferComesFromItsPartAndNeverFromTheFilesystem) {
  const std::string gltf = file("horse.gltf");
  const json scene = horse_scene({{"format", "gltf"}, {"part", "horse.gltf"}}, "auto");
  // Without the .bin part: 422 at the file object, naming the URI. The .bin is next to the
  // .gltf in dir_, and the working directory is moved there: it must not be read.
  const fs::path cwd = fs::current_path();
  fs::current_path(dir_);
  auto result = api::prepare_scene(scene.dump(), {{"horse.gltf", gltf}}, api::Limits{});
  fs::current_path(cwd);
  ASSERT_TRUE(std::holds_alternative<api::ApiError>(result));
  const auto& e = std::get<api::ApiError>(result);
  EXPECT_EQ(e.status, 422);
  EXPECT_EQ(e.path, "/objects/0/file");
  EXPECT_NE(e.message.find("buffer 0's uri \"horse.bin\" names no multipart part"),
            std::string::npos)
      << e.message;
  // The same file inline (its JSON as text), the .bin a part.
  json inline_scene = horse_scene({{"format", "gltf"}, {"data", gltf}}, "auto");
  result =
      api::prepare_scene(inline_scene.dump(), {{"horse.bin", file("horse.bin")}}, api::Limits{});
  EXPECT_TRUE(std::holds_alternative<Scene>(result)) << std::get<api::ApiError>(result).message;
}

TEST_F(Exported, AStoredGltfKeepsItsBufferPart) {
  // Uploaded with its .bin as a part, then rendered by ref: the stored file keeps the part's
  // bytes (its id covers them), and the image is the inline one's.
  const api::FileParts parts = {{"horse.gltf", file("horse.gltf")},
                                {"horse.bin", file("horse.bin")}};
  const json f = {{"format", "gltf"}, {"part", "horse.gltf"}};
  api::GeometryStore store(size_t{64} << 20);
  auto up = api::upload_geometry(json{{"file", f}}.dump(), false, parts, api::Limits{}, store);
  ASSERT_TRUE(std::holds_alternative<api::Upload>(up)) << std::get<api::ApiError>(up).message;
  const auto stored = std::get<api::Upload>(up).stored;
  EXPECT_EQ(stored->triangles, kHorseTriangles);
  json by_ref = horse_scene(f, "auto");
  by_ref["objects"][0].erase("file");
  by_ref["objects"][0]["ref"] = stored->id;
  const std::string inline_body = horse_scene(f, "auto").dump(), ref_body = by_ref.dump();
  const api::FileParts none;
  api::RequestBody body{ref_body, false, &none};
  body.store = &store;
  const api::Answer a = api::render_request(body, api::Limits{}, ImageFormat::png);
  const api::Answer b = api::render_request(inline_body, parts, api::Limits{}, ImageFormat::png);
  ASSERT_TRUE(a.ok()) << a.body;
  ASSERT_TRUE(b.ok()) << b.body;
  EXPECT_EQ(a.body, b.body);
  // Another .bin (the lowest bit of the first position's x flipped) is other geometry.
  std::string bin = file("horse.bin");
  bin[0] = char(bin[0] ^ 1);
  auto other = api::upload_geometry(json{{"file", f}}.dump(), false,
                                    {{"horse.gltf", file("horse.gltf")}, {"horse.bin", bin}},
                                    api::Limits{}, store);
  ASSERT_TRUE(std::holds_alternative<api::Upload>(other));
  EXPECT_NE(std::get<api::Upload>(other).stored->id, stored->id);
}

}  // namespace
}  // namespace lightcast
