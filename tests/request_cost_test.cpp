// Admission by cost (api/request_cost.h): the counts a request will really make, worked out by
// hand from the tessellation and normals rules; 413s with the field that makes a request big,
// before anything is allocated for it; ordinary scenes admitted with the default limits; the
// answer bounds above the answers.
#include "api/request_cost.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "api/base64.h"
#include "api/requests.h"
#include "api/scene_parser.h"
#include "api/vertex_colors_answer.h"
#include "core/primitives.h"
#include "core/vertex_colors.h"

namespace lightcast::api {
namespace {

namespace fs = std::filesystem;

Scene parse_ok(const std::string& body, const Limits& limits = Limits{}) {
  auto parsed = parse_scene(body, limits);
  if (auto* e = std::get_if<ApiError>(&parsed)) {
    ADD_FAILURE() << e->status << " at '" << e->path << "': " << e->message;
    return Scene{};
  }
  return std::get<Scene>(std::move(parsed));
}

RequestCost cost_of(const std::string& body, Work work) {
  CostInputs in;
  in.work = work;
  return estimate_request(parse_ok(body), in);
}

std::string with_objects(const std::string& objects) {
  return R"({"lights":[{}],"objects":[)" + objects + "]}";
}

// An object holding a quad (4 vertices, 2 triangles sharing an edge), with the given normals
// options ("" for none) and, when `normals` is set, the mesh's own normals.
std::string quad(const std::string& options = "", bool normals = false) {
  return std::string(R"({"mesh":{"positions":[0,0,0, 1,0,0, 1,1,0, 0,1,0],)") +
         R"("indices":[0,1,2, 0,2,3])" +
         (normals ? R"(,"normals":[0,0,1, 0,0,1, 0,0,1, 0,0,1])" : "") + "}" +
         (options.empty() ? "" : R"(,"normals":)" + options) + "}";
}

TEST(RequestCost, PrimitiveCountsAreTheTessellations) {
  std::vector<Primitive> primitives = {Sphere{1, 8, 4},
                                       Sphere{1, 3, 2},
                                       Torus{1, 0.25f, 5, 3},
                                       Cylinder{1, 2, 6, true},
                                       Cylinder{1, 2, 3, false},
                                       Cone{1, 2, 7, true},
                                       Cone{1, 2, 4, false},
                                       Plane{{2, 2}, {3, 5}},
                                       Box{},
                                       FunctionSurface{"x*y", {-1, 1}, {-1, 1}, {4, 6}}};
  for (const Primitive& p : primitives) {
    const Mesh m = tessellate(p);
    EXPECT_EQ(primitive_vertex_count(p), m.vertex_count()) << "primitive " << p.index();
    EXPECT_EQ(primitive_triangle_count(p), m.triangle_count()) << "primitive " << p.index();
  }
  // Counts the tessellator refuses make nothing.
  EXPECT_EQ(primitive_vertex_count(Sphere{1, 2, 4}), 0u);
  EXPECT_EQ(primitive_vertex_count(Plane{{2, 2}, {0, 5}}), 0u);
}

TEST(RequestCost, ShadedVerticesByNormalsMode) {
  // By hand: a mesh keeps its 4 vertices in given and plain smooth mode; faceted makes 3 per
  // triangle (6); crease angles and smoothing groups may split up to that (6, the bound).
  const auto vertices = [](const std::string& object) {
    return cost_of(with_objects(object), Work::vertex_colors).shaded_vertices;
  };
  EXPECT_EQ(vertices(quad("", true)), 4u);  // auto = given
  EXPECT_EQ(vertices(quad()), 4u);          // auto = smooth
  EXPECT_EQ(vertices(quad(R"({"mode":"faceted"})")), 6u);
  EXPECT_EQ(vertices(quad(R"({"crease_angle":30})")), 6u);
  EXPECT_EQ(vertices(quad(R"({"smoothing_groups":[1,2]})")), 6u);
  // Given normals ignore the crease angle.
  EXPECT_EQ(vertices(quad(R"({"mode":"given","crease_angle":30})", true)), 4u);
  // Sphere of 8 segments and 4 rings: 2 poles + 8 x 3 ring vertices = 26; 2 x 8 x 3 = 48
  // triangles, faceted 144 vertices.
  EXPECT_EQ(vertices(R"({"primitive":{"type":"sphere","segments":8,"rings":4}})"), 26u);
  EXPECT_EQ(vertices(R"({"primitive":{"type":"sphere","segments":8,"rings":4},)"
                     R"("normals":{"mode":"faceted"}})"),
            144u);
  // Plane 3 x 5: 4 x 6 = 24 vertices, 30 triangles; smooth keeps 24, faceted 90.
  EXPECT_EQ(vertices(R"({"primitive":{"type":"plane","resolution":[3,5]},)"
                     R"("normals":{"mode":"smooth"}})"),
            24u);
  EXPECT_EQ(vertices(R"({"primitive":{"type":"plane","resolution":[3,5]},)"
                     R"("normals":{"mode":"faceted"}})"),
            90u);
  // Box 24 (4 a face); cylinder of 6 with caps 2 x 6 + 2 x 7 = 26; cone of 7 with a cap
  // 2 x 7 + 8 = 22; torus 5 x 3 = 15.
  EXPECT_EQ(vertices(R"({"primitive":{"type":"box"}})"), 24u);
  EXPECT_EQ(vertices(R"({"primitive":{"type":"cylinder","segments":6}})"), 26u);
  EXPECT_EQ(vertices(R"({"primitive":{"type":"cone","segments":7}})"), 22u);
  EXPECT_EQ(vertices(R"({"primitive":{"type":"torus","segments":5,"rings":3}})"), 15u);

  // All objects together, with triangles and pixels x samples.
  const RequestCost all = cost_of(R"({"image":{"width":10,"height":20,"samples":4},"objects":[)"
                                  R"({"primitive":{"type":"box"}},)" +
                                      quad(R"({"mode":"faceted"})") + "]}",
                                  Work::render);
  EXPECT_EQ(all.shaded_vertices, 24u + 6u);
  EXPECT_EQ(all.triangles, 12u + 2u);
  EXPECT_EQ(all.pixels, 200u);
  EXPECT_EQ(all.rays, 800u);
  const RequestCost region = cost_of(
      R"({"image":{"width":10,"height":20,"region":[2,3,7,5]},"objects":[]})", Work::render);
  EXPECT_EQ(region.pixels, 10u);
}

TEST(RequestCost, ModelFilesCountTheirLoadedVertices) {
  // An OBJ quad: smooth (no s) keeps its 4 vertices; with smoothing groups `s 1` / `s 2` on its
  // two faces the split bound is 3 per triangle.
  const auto obj = [](const std::string& text) {
    return with_objects(R"({"file":{"format":"obj","data":")" + base64_encode(text) + R"("}})");
  };
  const auto shaded = [](const std::string& body) {
    auto parsed = parse_request(RequestBody{body, false, nullptr, Work::vertex_colors}, Limits{});
    if (auto* e = std::get_if<ApiError>(&parsed)) {
      ADD_FAILURE() << e->message;
      return size_t{0};
    }
    CostInputs in;
    in.work = Work::vertex_colors;
    return estimate_request(std::get<Scene>(parsed), in).shaded_vertices;
  };
  EXPECT_EQ(shaded(obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n")), 4u);
  EXPECT_EQ(shaded(obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\ns 1\nf 1 2 3\ns 2\nf 1 3 4\n")), 6u);
}

TEST(RequestCost, TheIssuesPlaneIsRefusedAtOnce) {
  // 60 bytes asking for a 3200 x 3200 plane with faceted normals: 2 x 3200^2 = 20,480,000
  // triangles (under the limit of 20,971,520) and 3 x that = 61,440,000 shaded vertices, over
  // max_vertices; without faceting 3201^2 = 10,246,401 would be under it, so the faceting is
  // what is named. It used to peak at 4.3 GB before its 504.
  const std::string body = R"({"objects":[{"primitive":{"type":"plane","resolution":[3200,3200]},)"
                           R"("normals":{"mode":"faceted"}}]})";
  for (Work work : {Work::vertex_colors, Work::render, Work::unknown}) {
    const auto start = std::chrono::steady_clock::now();
    auto parsed = parse_request(RequestBody{body, false, nullptr, work}, Limits{});
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    ASSERT_TRUE(std::holds_alternative<ApiError>(parsed));
    const ApiError& e = std::get<ApiError>(parsed);
    EXPECT_EQ(e.status, 413);
    EXPECT_EQ(e.code, "too_large");
    EXPECT_EQ(e.path, "/objects/0/normals/mode");
    EXPECT_NE(e.message.find("61440000"), std::string::npos) << e.message;
    EXPECT_LT(ms, 100.0);  // nothing was tessellated
  }
  const Answer a = vertex_colors_request(body, Limits{});
  EXPECT_EQ(a.status, 413);
  EXPECT_EQ(a.error.path, "/objects/0/normals/mode");
  // Validate shades nothing: the scene itself is valid.
  EXPECT_EQ(validate_request(body, Limits{}).status, 200);

  // Analytic normals: 10,246,401 vertices pass the count, but the memory does not (about 3 GB
  // for the per-vertex answer, 4 GB for a render): the resolution is what makes it big.
  const std::string analytic =
      R"({"objects":[{"primitive":{"type":"plane","resolution":[3200,3200]}}]})";
  for (Work work : {Work::vertex_colors, Work::render}) {
    auto parsed = parse_request(RequestBody{analytic, false, nullptr, work}, Limits{});
    ASSERT_TRUE(std::holds_alternative<ApiError>(parsed));
    EXPECT_EQ(std::get<ApiError>(parsed).status, 413);
    EXPECT_EQ(std::get<ApiError>(parsed).path, "/objects/0/primitive/resolution")
        << std::get<ApiError>(parsed).message;
  }
}

TEST(RequestCost, MeshVertexLimitNamesTheObjectOrItsNormals) {
  Limits limits;
  limits.max_vertices = 5;
  // 4 + 4 input vertices would be over 5 anyway: the parser's own 413 at the positions.
  // One quad faceted: 6 shaded vertices > 5, its 4 input vertices would fit: the mode.
  auto parsed = parse_request(
      RequestBody{with_objects(quad(R"({"mode":"faceted"})")), false, nullptr, Work::render},
      limits);
  ASSERT_TRUE(std::holds_alternative<ApiError>(parsed));
  EXPECT_EQ(std::get<ApiError>(parsed).path, "/objects/0/normals/mode");
  parsed = parse_request(
      RequestBody{with_objects(quad(R"({"crease_angle":10})")), false, nullptr, Work::render},
      limits);
  ASSERT_TRUE(std::holds_alternative<ApiError>(parsed));
  EXPECT_EQ(std::get<ApiError>(parsed).path, "/objects/0/normals/crease_angle");
  // A sphere's tessellation counts: 8 x 4 makes 26.
  limits.max_vertices = 25;
  parsed = parse_request(RequestBody{with_objects(R"({"primitive":{"type":"sphere","segments":8,)"
                                                  R"("rings":4}})"),
                                     false, nullptr, Work::vertex_colors},
                         limits);
  ASSERT_TRUE(std::holds_alternative<ApiError>(parsed));
  EXPECT_EQ(std::get<ApiError>(parsed).path, "/objects/0/primitive/segments");
  limits.max_vertices = 26;
  EXPECT_TRUE(std::holds_alternative<Scene>(
      parse_request(RequestBody{with_objects(R"({"primitive":{"type":"sphere","segments":8,)"
                                             R"("rings":4}})"),
                                false, nullptr, Work::vertex_colors},
                    limits)));
}

TEST(RequestCost, AnswerEncodingIsNamedWhenBase64WouldFit) {
  const std::string json = R"({"objects":[{"primitive":{"type":"plane","resolution":[400,400]}}]})";
  const std::string b64 = R"({"vertex_output":{"encoding":"base64-f32"},)"
                          R"("objects":[{"primitive":{"type":"plane","resolution":[400,400]}}]})";
  const size_t as_json = cost_of(json, Work::vertex_colors).bytes;
  const size_t as_base64 = cost_of(b64, Work::vertex_colors).bytes;
  ASSERT_LT(as_base64, as_json);
  Limits limits;
  limits.max_request_memory = (as_json + as_base64) / 2;
  auto parsed = parse_request(RequestBody{json, false, nullptr, Work::vertex_colors}, limits);
  ASSERT_TRUE(std::holds_alternative<ApiError>(parsed));
  EXPECT_EQ(std::get<ApiError>(parsed).path, "/vertex_output/encoding");
  EXPECT_TRUE(std::holds_alternative<Scene>(
      parse_request(RequestBody{b64, false, nullptr, Work::vertex_colors}, limits)));
}

TEST(RequestCost, LargeImagesNameTheirSize) {
  Limits limits;
  limits.max_request_memory = size_t{256} << 20;
  // 5000 x 4000 floats are 320 MB before encoding.
  const auto status_path = [&](const std::string& image) {
    const Answer a = render_request(
        R"({"image":)" + image + R"(,"objects":[{"primitive":{"type":"box"}}]})", limits);
    return std::to_string(a.status) + " " + a.error.path;
  };
  EXPECT_EQ(status_path(R"({"width":5000,"height":4000})"), "413 /image/width");
  EXPECT_EQ(status_path(R"({"width":4000,"height":5000})"), "413 /image/height");
  EXPECT_EQ(status_path(R"({"width":5000,"height":4000,"region":[0,0,10,10]})"), "200 ");
  EXPECT_EQ(status_path(R"({"width":64,"height":64,"samples":64})"), "200 ");
}

TEST(RequestCost, DomBoundByHand) {
  // "[0,0]" (5 bytes), scanned (budget 0): 2 opening separators ([ ,), 1 closing, 2 values.
  // Copy 5 + 64; structurals min(64 + 9, 2 + 1 + 2 + 64) = 69, 4 B each; tape min(64,
  // 2 x 2 + 72) = 64 entries of 8 B; no quotes: 64 B of strings; 64 KiB of parser state.
  EXPECT_EQ(json_parse_bytes("[0,0]", false, 0), 69u + 4 * 69 + 8 * 64 + 64 + 65536);
  EXPECT_EQ(json_parse_bytes("[0,0]", true, 0), 4u * 69 + 8 * 64 + 64 + 65536);
  // Not scanned (within the budget): what simdjson allocates for 5 bytes: 73 structural slots,
  // 64 tape entries, round_up(8 + 64, 64) = 128 string bytes.
  EXPECT_EQ(json_parse_bytes("[0,0]", false, SIZE_MAX), 69u + 4 * 73 + 8 * 64 + 128 + 65536);
  // A million numbers "0," (2 MB): 2 tape entries and 2 structurals (the digit, the comma) each.
  std::string numbers = "[0";
  for (int i = 1; i < 1'000'000; ++i) numbers += ",0";
  numbers += "]";
  const size_t n = numbers.size();  // 2,000,001
  // The tape bound 2 x 1,000,000 + 72 is over simdjson's own tape of round_up(n + 3, 64) =
  // 2,000,064 entries: that is the bound.
  EXPECT_EQ(json_parse_bytes(numbers, true, 0),
            4 * (1'000'000 + 1 + 1'000'000 + 64) + 8 * 2'000'064 + 64 + 65536u);
  // A base64 string of the same size: its bytes and a few entries.
  const std::string b64 = R"({"a":")" + std::string(n, 'A') + R"("})";
  EXPECT_LT(json_parse_bytes(b64, true, 0), 2 * n);
}

TEST(RequestCost, BodiesTooBigToParseAreRefusedFirst) {
  Limits limits;
  limits.max_request_memory = size_t{8} << 20;
  // 500,000 numbers in 1 MB: about 12 MB of DOM.
  std::string numbers = R"({"objects":[{"mesh":{"positions":[0)";
  for (int i = 1; i < 500'001; ++i) numbers += ",0";
  numbers += "]}}]}";
  auto parsed = parse_scene(numbers, limits);
  ASSERT_TRUE(std::holds_alternative<ApiError>(parsed));
  EXPECT_EQ(std::get<ApiError>(parsed).status, 413);
  EXPECT_EQ(std::get<ApiError>(parsed).path, "");
  EXPECT_NE(std::get<ApiError>(parsed).message.find("parsing"), std::string::npos);
  // Half as many numbers as base64 (1.3 MB of text, more than the 1 MB above): its DOM is its
  // string, about 1.3 MB; with the body, its copy, the mesh and the canonical answer about 6 MB:
  // admitted.
  std::vector<float> zeros(249'993, 0.0f);  // 27,777 triangles without indices
  const std::string b64 = R"({"objects":[{"mesh":{"positions_b64":")" +
                          base64_encode(zeros.data(), zeros.size() * 4) + R"("}}]})";
  EXPECT_EQ(validate_request(b64, limits).status, 200);
}

TEST(RequestCost, FilesLoadOnlyWhatTheBudgetLeaves) {
  // 20,000 OBJ vertices cost at least 68 B each to load and shade: 1.36 MB. With 1 MB left the
  // loader stops at its vertex limit (413 at the file), naming the budget.
  std::string obj;
  for (int i = 0; i < 20000; ++i) obj += "v " + std::to_string(i) + " 0 0\n";
  for (int i = 1; i + 2 <= 20000; i += 3)
    obj +=
        "f " + std::to_string(i) + " " + std::to_string(i + 1) + " " + std::to_string(i + 2) + "\n";
  const std::string body =
      with_objects(R"({"file":{"format":"obj","data":")" + base64_encode(obj) + R"("}})");
  // What the request uses before its file is loaded (body, parse, the file's text), plus 600 KB:
  // room for 8,800 vertices at 68 B.
  size_t parse_bytes = 0;
  const Scene before = std::get<Scene>(parse_scene(body, Limits{}, false, &parse_bytes));
  CostInputs in;
  in.work = Work::render;
  in.parse_bytes = parse_bytes;
  Limits limits;
  limits.max_request_memory = estimate_request(before, in).bytes + 600'000;
  auto parsed = parse_request(RequestBody{body, false, nullptr, Work::render}, limits);
  ASSERT_TRUE(std::holds_alternative<ApiError>(parsed));
  const ApiError& e = std::get<ApiError>(parsed);
  EXPECT_EQ(e.status, 413);
  EXPECT_EQ(e.path, "/objects/0/file/data") << e.message;
  EXPECT_NE(e.message.find("max_request_memory"), std::string::npos) << e.message;
  limits.max_request_memory = size_t{64} << 20;
  EXPECT_TRUE(std::holds_alternative<Scene>(
      parse_request(RequestBody{body, false, nullptr, Work::render}, limits)));
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(RequestCost, ExamplesAreAdmittedWithTheDefaultLimits) {
  for (const auto& entry : fs::directory_iterator(fs::path(LIGHTCAST_SOURCE_DIR) / "examples")) {
    if (entry.path().extension() != ".json") continue;
    FileParts parts;
    fs::path parts_file = entry.path();
    parts_file.replace_extension(".parts");
    std::ifstream list(parts_file);
    for (std::string line; std::getline(list, line);) {
      const size_t eq = line.find('=');
      if (eq != std::string::npos)
        parts.emplace(line.substr(0, eq), read_file(line.substr(eq + 1)));
    }
    const std::string body = read_file(entry.path());
    for (Work work : {Work::render, Work::vertex_colors, Work::unknown}) {
      auto parsed = parse_request(RequestBody{body, false, &parts, work}, Limits{});
      if (auto* e = std::get_if<ApiError>(&parsed))
        ADD_FAILURE() << entry.path() << ": " << e->status << " " << e->path << ": " << e->message;
    }
    EXPECT_EQ(validate_request(RequestBody{body, false, &parts}, Limits{}).status, 200)
        << entry.path();
  }
}

TEST(RequestCost, AnswerBoundsHoldForRealAnswers) {
  // The per-vertex answer is never longer than its bound (which the estimate counts and the
  // writer reserves): JSON and base64, meshes, faceted primitives, two-sided lighting.
  const std::vector<std::string> bodies = {
      with_objects(R"({"primitive":{"type":"sphere","segments":40,"rings":20}})"),
      with_objects(R"({"primitive":{"type":"torus"},"normals":{"mode":"faceted"}})"),
      R"({"lighting":{"two_side":true,"separate_specular":true},"lights":[{"position":[1,2,3]}],)"
      R"("objects":[{"primitive":{"type":"function","z":"sin(3*x)*y/7","resolution":[30,20]},)"
      R"("material":{"diffuse":[0.3,0.2,0.1,0.123456789]},"transform":{"scale":[1e-7,3e9,1]}}]})",
      with_objects(quad() + "," + quad(R"({"mode":"faceted"})")),
      R"({"vertex_output":{"encoding":"base64-f32"},"lights":[{}],"objects":[)"
      R"({"primitive":{"type":"cone","segments":33}}]})",
      R"({"vertex_output":{"encoding":"base64-unorm8"},"lighting":{"two_side":true},)"
      R"("lights":[{}],"objects":[{"primitive":{"type":"cone","segments":33}},)" +
          quad(R"({"mode":"faceted"})") + "]}",
      R"({"vertex_output":{"encoding":"base64-unorm8","fields":["colors"]},"lights":[{}],)"
      R"("objects":[{"primitive":{"type":"sphere","segments":40,"rings":20}}]})",
      R"({"vertex_output":{"fields":["colors","indices"]},"lights":[{}],"objects":[)" +
          quad(R"({"mode":"faceted"})") + "]}",
      R"({"vertex_output":{"fields":[]},"objects":[)" + quad(R"({"mode":"faceted"})") + "]}"};
  for (const std::string& body : bodies) {
    const RequestCost cost = cost_of(body, Work::vertex_colors);
    const Answer a = vertex_colors_request(body, Limits{});
    ASSERT_EQ(a.status, 200) << a.body;
    EXPECT_LE(a.body.size(), cost.answer_bytes) << body;
    EXPECT_LE(cost.answer_bytes, 4 * a.body.size() + 4096) << body;
  }
}

TEST(RequestCost, SmallerAnswersAreCountedSmaller) {
  // The memory estimate follows vertex_output: a faceted plane's full base64-f32 answer is
  // colours (16 bytes a vertex), positions and normals (12 each), indices and source_vertex (4
  // each) in base64; its colours as unorm8 are 4 bytes a vertex.
  const auto answer_bytes = [](const std::string& vertex_output) {
    return cost_of(R"({"vertex_output":)" + vertex_output +
                       R"(,"objects":[{"primitive":{"type":"plane","resolution":[100,100]},)"
                       R"("normals":{"mode":"faceted"}}]})",
                   Work::vertex_colors)
        .answer_bytes;
  };
  const double full = double(answer_bytes(R"({"encoding":"base64-f32"})"));
  const double colours = double(answer_bytes(R"({"encoding":"base64-f32","fields":["colors"]})"));
  const double unorm8 = double(answer_bytes(R"({"encoding":"base64-unorm8","fields":["colors"]})"));
  EXPECT_NEAR(colours / full, 16.0 / 44.0, 0.01);
  EXPECT_NEAR(unorm8 / full, 4.0 / 44.0, 0.01);
  EXPECT_LT(answer_bytes(R"({"fields":[]})"), 200u);
}

TEST(RequestCost, AnswerNamesMayBeAnyBytes) {
  // Piece names come from model files (here an OBJ's usemtl names, bytes that are not UTF-8):
  // the answer replaces them (U+FFFD) rather than failing with an internal error.
  const std::string obj =
      "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl \xff\xfe\nf 1 2 3\nusemtl b\nf 1 3 2\n";
  const std::string mtl = "newmtl \xff\xfe\nKd 1 0 0\nnewmtl b\nKd 0 1 0\n";
  FileParts parts;
  parts.emplace("m", mtl);
  const std::string body = with_objects(R"({"name":"o","file":{"format":"obj","data":")" +
                                        base64_encode(obj) + R"(","mtl_part":"m"}})");
  const Answer a = vertex_colors_request(body, parts, Limits{});
  EXPECT_EQ(a.status, 200) << a.body;
  EXPECT_NE(a.body.find("o/\xef\xbf\xbd"), std::string::npos);
}

}  // namespace
}  // namespace lightcast::api
