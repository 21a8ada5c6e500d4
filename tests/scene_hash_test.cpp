// The ETag fingerprint: equal for scenes that parse the same, different for any change.
#include "api/scene_hash.h"

#include <gtest/gtest.h>

#include <string>
#include <variant>

#include "api/base64.h"
#include "api/scene_parser.h"

namespace lightcast::api {
namespace {

std::string hash_of(const std::string& json) {
  auto parsed = parse_scene(json, Limits{});
  if (auto* e = std::get_if<ApiError>(&parsed)) {
    ADD_FAILURE() << json << ": " << e->message;
    return "";
  }
  return scene_hash(std::get<Scene>(parsed), "salt");
}

const std::string kBase =
    R"({"camera":{"position":[1,2,5]},"image":{"width":64,"height":48},"lights":[{"type":"point","position":[1,1,1]}],
        "objects":[{"mesh":{"positions":[0,0,0,1,0,0,0,1,0]},"material":{"diffuse":[1,0,0]}}]})";

TEST(SceneHash, SameSceneWrittenDifferentlyHashesTheSame) {
  const std::string base = hash_of(kBase);
  EXPECT_EQ(base.size(), 32u);
  // Whitespace, key order, number spelling, defaults spelled out.
  EXPECT_EQ(
      hash_of(
          R"({ "objects":[{"material":{"diffuse":[1.0,0,0,1]},"mesh":{"positions":[0,0,0,1e0,0,0,0,1,0]}}],
                        "lights":[{"position":[1,1,1,1]}], "image":{"height":48,"width":64,"samples":1},
                        "camera":{"target":[0,0,0],"position":[1,2,5]}, "shading":"gouraud" })"),
      base);
  // Arrays and base64 of the same floats.
  const float positions[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::string b64 = base64_encode(positions, sizeof positions);
  std::string with_b64 = kBase;
  with_b64.replace(with_b64.find(R"("positions":[0,0,0,1,0,0,0,1,0])"),
                   std::string(R"("positions":[0,0,0,1,0,0,0,1,0])").size(),
                   "\"positions_b64\":\"" + b64 + "\"");
  EXPECT_EQ(hash_of(with_b64), base);
  // vertex_output.fields is a set: its order does not matter, and all of it is the default.
  const auto with_fields = [&](const std::string& fields) {
    return hash_of(R"({"vertex_output":{"fields":)" + fields + "}," + kBase.substr(1));
  };
  EXPECT_EQ(with_fields(R"(["normals","colors"])"), with_fields(R"(["colors","normals"])"));
  EXPECT_EQ(with_fields(R"(["source_vertex","indices","normals","positions","back_colors",)"
                        R"("colors"])"),
            base);
}

TEST(SceneHash, EveryKindOfChangeChangesIt) {
  const std::string base = hash_of(kBase);
  const std::pair<std::string, std::string> edits[] = {
      {R"("position":[1,2,5])", R"("position":[1,2,5.0001])"},
      {R"("width":64)", R"("width":65)"},
      {R"("height":48})", R"("height":48,"samples":2})"},
      {R"("height":48})", R"("height":48,"background":[0,0,0,0]})"},
      {R"("type":"point")", R"("type":"point","diffuse":[1,1,0.5])"},
      {R"("position":[1,1,1])", R"("position":[1,1,1],"attenuation":{"linear":0.1})"},
      {R"("diffuse":[1,0,0])", R"("diffuse":[1,0,0.01])"},
      {R"("diffuse":[1,0,0]})", R"("diffuse":[1,0,0]},"cull":"back")"},
      {R"("diffuse":[1,0,0]})", R"("diffuse":[1,0,0]},"front_face":"cw")"},
      {R"("diffuse":[1,0,0]})", R"("diffuse":[1,0,0]},"shading":"phong")"},
      {R"("diffuse":[1,0,0]})", R"("diffuse":[1,0,0]},"normals":{"mode":"faceted"})"},
      {R"("diffuse":[1,0,0]})", R"("diffuse":[1,0,0]},"transform":{"scale":[1,2,1]})"},
      {R"("diffuse":[1,0,0]})", R"("diffuse":[1,0,0]},"back_material":{"diffuse":[0,1,0]})"},
      {R"("diffuse":[1,0,0]})", R"("diffuse":[1,0,0]},"name":"other")"},
      {R"(0,1,0]})", R"(0,1,0],"indices":[0,2,1]})"},
      {R"("image":)", R"("lighting":{"two_side":true},"image":)"},
      {R"("image":)", R"("lighting":{"local_viewer":true},"image":)"},
      {R"("image":)", R"("output":{"format":"jpeg"},"image":)"},
      {R"("image":)", R"("output":{"format":"webp"},"image":)"},
      {R"("image":)", R"("output":{"color_space":"srgb"},"image":)"},
      {R"("image":)", R"("vertex_output":{"color_space":"srgb"},"image":)"},
      {R"("image":)", R"("interpolation":"screen","image":)"},
      {R"("image":)", R"("vertex_output":{"encoding":"base64-f32"},"image":)"},
      {R"("image":)", R"("vertex_output":{"encoding":"base64-unorm8"},"image":)"},
      {R"("image":)", R"("vertex_output":{"fields":["colors"]},"image":)"},
      {R"("image":)", R"("vertex_output":{"fields":[]},"image":)"},
  };
  for (const auto& [from, to] : edits) {
    std::string s = kBase;
    const size_t at = s.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    EXPECT_NE(hash_of(s), base) << to;
  }
  // And the salt (the server's version and endpoint).
  auto parsed = parse_scene(kBase, Limits{});
  EXPECT_NE(scene_hash(std::get<Scene>(parsed), "a"), scene_hash(std::get<Scene>(parsed), "b"));
}

// quality changes the answer of the lossy formats only: the ETag says so.
TEST(SceneHash, QualityCountsForJpegAndWebpOnly) {
  const auto with = [](const std::string& output) {
    std::string s = kBase;
    s.replace(s.find(R"("image":)"), 8, R"("output":)" + output + R"(,"image":)");
    return hash_of(s);
  };
  EXPECT_NE(with(R"({"format":"webp"})"), with(R"({"format":"webp","quality":80})"));
  EXPECT_NE(with(R"({"format":"jpeg"})"), with(R"({"format":"jpeg","quality":80})"));
  EXPECT_NE(with(R"({"format":"webp","quality":70})"), with(R"({"format":"webp","quality":80})"));
  EXPECT_EQ(with(R"({"format":"png"})"), with(R"({"format":"png","quality":80})"));
  EXPECT_EQ(with(R"({"format":"exr"})"), with(R"({"format":"exr","quality":null})"));
}

}  // namespace
}  // namespace lightcast::api
