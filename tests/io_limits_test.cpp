// The model file loaders against hostile files (issue 11): work near-linear in the file whatever
// its counts claim (a vertex in 10^6 smoothing groups, 10^6 facets welded, an element of 2^64 - 1
// empty rows, a node graph naming a mesh of many primitives many times), counts checked against
// the limits and the bytes there are before anything is allocated for them, and a glTF's JSON
// nesting bounded before the glTF reader (which recurses per level) sees it. The loaders are
// called directly (model_files_test.cpp goes through the request path).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>
#include <vector>

#include "io/model.h"

namespace lightcast::io {
namespace {

using nlohmann::json;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

LoadOptions smooth() {
  LoadOptions o;
  o.mode = NormalsMode::smooth;
  return o;
}

// The FileError `load` throws (a failure when it throws none or another exception).
template <class Load>
FileError error_of(Load&& load) {
  try {
    load();
  } catch (const FileError& e) {
    return e;
  }
  ADD_FAILURE() << "no FileError";
  return FileError("none");
}

template <class T>
void put(std::string& out, T value) {  // little-endian, as the host (load_files checks)
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  out.append(b, sizeof(T));
}

// ---------------------------------------------------------------------------------------------
// OBJ

TEST(ObjLimits, AVertexInAMillionSmoothingGroupsOrWithAMillionNormalsIsNearLinear) {
  // Face i (1..n) is (1, i + 1, i + 2) in smoothing group i: vertex 1 is in n groups, so it
  // becomes n mesh vertices, as does every corner (3n). Looking a key up in a chain of all of
  // vertex 1's keys made this O(n^2).
  const uint32_t n = 1000000;
  std::string groups = "v 0 0 0\n", normals = "v 0 0 0\n";
  for (uint32_t i = 0; i <= n; ++i) {
    const std::string v = "v " + std::to_string(i % 7) + " " + std::to_string(i % 5) + " 1\n";
    groups += v, normals += v;
  }
  for (uint32_t i = 1; i <= n; ++i) normals += "vn 0 0 1\n";
  for (uint32_t i = 1; i <= n; ++i) {
    const std::string a = std::to_string(i + 1), b = std::to_string(i + 2), k = std::to_string(i);
    groups += "s " + k + "\nf 1 " + a + " " + b + "\n";
    normals += "f 1//" + k + " " + a + "//" + k + " " + b + "//" + k + "\n";
  }
  auto start = std::chrono::steady_clock::now();
  Model m = load_obj(groups, LoadOptions{});
  std::printf("OBJ, a vertex in 10^6 smoothing groups: %.2f s\n", seconds_since(start));
  ASSERT_EQ(m.pieces.size(), 1u);
  EXPECT_EQ(m.pieces[0].mesh.mesh.vertex_count(), size_t{3} * n);
  EXPECT_EQ(m.pieces[0].mesh.file_vertex[0], 0u);
  EXPECT_EQ(m.pieces[0].mesh.file_vertex[3], 0u);  // face 2's first corner: vertex 1 again
  EXPECT_EQ(m.pieces[0].mesh.smoothing_groups, std::vector<uint32_t>(n, 1u));
  start = std::chrono::steady_clock::now();
  m = load_obj(normals, LoadOptions{});
  std::printf("OBJ, a vertex with 10^6 normals: %.2f s\n", seconds_since(start));
  EXPECT_EQ(m.pieces[0].mesh.mesh.vertex_count(), size_t{3} * n);
  EXPECT_EQ(m.pieces[0].mesh.mesh.indices[3], 3u);  // face 2's (1, normal 2): made 4th
}

TEST(ObjLimits, VertexKeysAreTheSameWithFewOrManyKeysPerVertex) {
  // Vertex 1 in groups 1..40 and back (the map takes over after 16 keys): a key made before
  // the move is found after it, and mesh vertices are numbered in first-use order.
  std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  for (int pass = 0; pass < 2; ++pass)
    for (int g = 1; g <= 40; ++g) obj += "s " + std::to_string(g) + "\nf 1 2 3\n";
  const Model m = load_obj(obj, LoadOptions{});
  const auto& indices = m.pieces[0].mesh.mesh.indices;
  ASSERT_EQ(indices.size(), 240u);
  for (uint32_t t = 0; t < 40; ++t) {
    for (uint32_t k = 0; k < 3; ++k) {
      EXPECT_EQ(indices[3 * t + k], 3 * t + k);
      EXPECT_EQ(indices[120 + 3 * t + k], 3 * t + k);  // the second pass reuses them
    }
  }
}

TEST(ObjLimits, CountsAreCheckedBeforeTheParseBuffersAreMade) {
  std::string obj;
  for (int i = 0; i < 1001; ++i) obj += "v 0 0 0\n";
  LoadOptions o;
  o.max_vertices = 1000;
  FileError e = error_of([&] { load_obj(obj, o); });
  EXPECT_TRUE(e.too_large()) << e.what();
  o.max_vertices = 1001;
  for (int i = 0; i < 11; ++i) obj += "f 1 2 3\n";
  o.max_triangles = 10;
  e = error_of([&] { load_obj(obj, o); });
  EXPECT_TRUE(e.too_large()) << e.what();
  o.max_triangles = 11;
  EXPECT_EQ(load_obj(obj, o).triangles, 11u);
  // The memory the parse would take: 10^5 vertices are ~2.4 MB.
  std::string big;
  for (int i = 0; i < 100000; ++i) big += "v 0 0 0\n";
  big += "f 1 2 3\n";
  o = LoadOptions{};
  o.max_memory = size_t{1} << 20;
  e = error_of([&] { load_obj(big, o); });
  EXPECT_TRUE(e.too_large());
  EXPECT_NE(std::string(e.what()).find("memory"), std::string::npos) << e.what();
  o.max_memory = size_t{16} << 20;
  EXPECT_EQ(load_obj(big, o).vertices, 100000u);
}

// ---------------------------------------------------------------------------------------------
// PLY

std::string ply_header(const std::string& format, const std::string& elements) {
  return "ply\nformat " + format + " 1.0\n" + elements + "end_header\n";
}

TEST(PlyLimits, AnElementOfEmptyRowsIsSkippedWhateverItsCount) {
  // Rows of no properties take no bytes: 2^64 - 1 of them passed the byte check and were read
  // one by one (forever).
  const std::string empty = "element nothing 18446744073709551615\n";
  const std::string vertex =
      "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string face = "element face 1\nproperty list uchar int vertex_indices\n";
  const auto start = std::chrono::steady_clock::now();
  const Model ascii = load_ply(
      ply_header("ascii", empty + vertex + empty + face + empty) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
      LoadOptions{});
  EXPECT_EQ(ascii.triangles, 1u);
  std::string binary = ply_header("binary_little_endian", empty + vertex + face + empty);
  for (float x : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put(binary, x);
  put(binary, uint8_t(3));
  for (int32_t i : {0, 1, 2}) put(binary, i);
  EXPECT_EQ(load_ply(binary, LoadOptions{}).triangles, 1u);
  EXPECT_LT(seconds_since(start), 1.0);
}

TEST(PlyLimits, AFaceCountIsCheckedAgainstThreeIndicesPerFace) {
  // 10^6 faces claimed with 10^6 bytes: each face needs its count and at least 3 indices, 13
  // bytes here; the check counted 1, and the corner buffers were made for 3 * 10^6 indices.
  std::string ply =
      ply_header("binary_little_endian",
                 "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                 "element face 1000000\nproperty list uchar int vertex_indices\n");
  for (float x : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put(ply, x);
  ply.append(1000000, '\3');
  const FileError e = error_of([&] { load_ply(ply, LoadOptions{}); });
  EXPECT_FALSE(e.too_large());
  EXPECT_NE(std::string(e.what()).find("claims 1000000 rows"), std::string::npos) << e.what();
  // ASCII: the last value needs no separator after it (a file without a final line end).
  const std::string ascii =
      ply_header("ascii",
                 "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                 "element face 1\nproperty list uchar int vertex_indices\n");
  EXPECT_EQ(load_ply(ascii + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2", LoadOptions{}).triangles, 1u);
  EXPECT_EQ(load_ply(ascii + "0 0 0 1 0 0 0 1 0 3 0 1 2", LoadOptions{}).triangles, 1u);
  // And against the memory left: 10^5 vertices with normals are ~4 MB.
  std::string big =
      ply_header("binary_little_endian",
                 "element vertex 100000\nproperty float x\nproperty float y\nproperty float z\n"
                 "property float nx\nproperty float ny\nproperty float nz\n"
                 "element face 1\nproperty list uchar int vertex_indices\n");
  big.append(100000 * 24, '\0');
  put(big, uint8_t(3));
  for (int32_t i : {0, 1, 2}) put(big, i);
  LoadOptions o;
  o.max_memory = size_t{1} << 20;
  EXPECT_TRUE(error_of([&] { load_ply(big, o); }).too_large());
  o.max_memory = size_t{16} << 20;
  EXPECT_EQ(load_ply(big, o).vertices, 100000u);
}

// ---------------------------------------------------------------------------------------------
// STL

std::string binary_stl(const std::vector<float>& corners) {  // 9 floats per facet
  std::string out(80, ' ');
  put(out, uint32_t(corners.size() / 9));
  for (size_t t = 0; t < corners.size() / 9; ++t) {
    for (int k = 0; k < 3; ++k) put(out, 0.0f);  // the facet normal, unused
    for (int k = 0; k < 9; ++k) put(out, corners[9 * t + k]);
    put(out, uint16_t(0));
  }
  return out;
}

TEST(StlLimits, WeldingAMillionFacetsIsNearLinear) {
  // Every facet has the corner (0,0,0) (one vertex shared by 10^6 facets) and two of its own.
  const uint32_t n = 1000000;
  std::vector<float> corners;
  corners.reserve(9 * n);
  for (uint32_t t = 0; t < n; ++t) {
    const float x = float(t + 1);
    corners.insert(corners.end(), {0, t % 2 ? -0.0f : 0.0f, 0, x, 0, 0, x, 1, 0});
  }
  const std::string stl = binary_stl(corners);
  const auto start = std::chrono::steady_clock::now();
  const Model m = load_stl(stl, smooth());
  std::printf("STL, welding 10^6 facets: %.2f s\n", seconds_since(start));
  const LoadedFileMesh& mesh = m.pieces[0].mesh;
  ASSERT_EQ(mesh.mesh.vertex_count(), 1u + 2u * n);  // -0 and +0 are one point
  for (uint32_t t : {0u, 1u, 2u, n - 1}) {
    EXPECT_EQ(mesh.mesh.indices[3 * t], 0u);
    EXPECT_EQ(mesh.mesh.indices[3 * t + 1], 1 + 2 * t);  // numbered in first-corner order
    EXPECT_EQ(mesh.mesh.indices[3 * t + 2], 2 + 2 * t);
  }
  EXPECT_EQ(mesh.file_vertex[0], 0u);
  EXPECT_EQ(mesh.file_vertex[3], 4u);  // facet 1's second corner
}

TEST(StlLimits, WeldingNumbersVerticesByTheirFirstCorner) {
  // Few distinct positions in a random order, against a map in corner order.
  std::vector<float> corners;
  uint64_t state = 5;
  for (int c = 0; c < 3 * 500; ++c) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    const int p = int(state >> 60);  // 16 draws of 12 positions, some with -0 for 0
    const float zero = p > 8 ? -0.0f : 0.0f;
    corners.insert(corners.end(),
                   {p % 3 ? float(p % 3) : zero, p / 3 % 2 ? 1.0f : zero, float(p / 6 % 2)});
  }
  const Model m = load_stl(binary_stl(corners), smooth());
  std::map<std::tuple<float, float, float>, uint32_t> seen;  // -0 == +0 as keys too
  std::vector<uint32_t> first;
  for (uint32_t c = 0; c < 1500; ++c) {
    const auto key = std::make_tuple(corners[3 * c] + 0.0f, corners[3 * c + 1] + 0.0f,
                                     corners[3 * c + 2] + 0.0f);
    auto [it, made] = seen.emplace(key, uint32_t(seen.size()));
    if (made) first.push_back(c);
    EXPECT_EQ(m.pieces[0].mesh.mesh.indices[c], it->second) << "corner " << c;
  }
  EXPECT_EQ(m.pieces[0].mesh.file_vertex, first);
}

// ---------------------------------------------------------------------------------------------
// glTF

// A glTF of one triangle (3 float positions in a GLB's binary chunk, or a data: URI).
std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < in.size(); i += 3) {
    uint32_t v = uint32_t(uint8_t(in[i])) << 16;
    if (i + 1 < in.size()) v |= uint32_t(uint8_t(in[i + 1])) << 8;
    if (i + 2 < in.size()) v |= uint32_t(uint8_t(in[i + 2]));
    out += k[v >> 18], out += k[(v >> 12) & 63];
    out += i + 1 < in.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < in.size() ? k[v & 63] : '=';
  }
  return out;
}

std::string triangle_bin() {
  std::string b;
  for (float x : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put(b, x);
  return b;
}

json triangle_gltf(bool embedded) {
  json buffer = {{"byteLength", 36}};
  if (embedded) buffer["uri"] = "data:application/octet-stream;base64," + base64(triangle_bin());
  return {{"asset", {{"version", "2.0"}}},
          {"scene", 0},
          {"scenes", {{{"nodes", {0}}}}},
          {"nodes", {{{"name", "tri"}, {"mesh", 0}}}},
          {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}}}}}}},
          {"accessors",
           {{{"bufferView", 0},
             {"componentType", 5126},
             {"count", 3},
             {"type", "VEC3"},
             {"min", {0, 0, 0}},
             {"max", {1, 1, 0}}}}},
          {"bufferViews", {{{"buffer", 0}, {"byteLength", 36}}}},
          {"buffers", {buffer}}};
}

std::string glb(const std::string& text_json, const std::string& bin) {
  std::string text = text_json;
  while (text.size() % 4) text += ' ';
  std::string out = "glTF";
  put(out, uint32_t(2));
  put(out, uint32_t(12 + 8 + text.size() + 8 + bin.size()));
  put(out, uint32_t(text.size()));
  put(out, uint32_t(0x4E4F534A));  // JSON
  out += text;
  put(out, uint32_t(bin.size()));
  put(out, uint32_t(0x004E4942));  // BIN
  out += bin;
  return out;
}

// `text` with `value` put in place of the string "HERE".
std::string with(const json& j, const std::string& value) {
  std::string text = j.dump();
  const size_t at = text.find("\"HERE\"");
  EXPECT_NE(at, std::string::npos);
  return text.replace(at, 6, value);
}

std::string nested(size_t depth, char open = '[', char close = ']') {
  std::string s(depth, open);
  if (open == '{') {  // {"a":{"a":...{}}}
    s.clear();
    for (size_t i = 0; i + 1 < depth; ++i) s += "{\"a\":";
    return s + "{}" + std::string(depth - 1, '}');
  }
  return s + std::string(depth, close);
}

TEST(GltfLimits, JsonNestedDeeperThan64LevelsIsRefusedBeforeTheReader) {
  // 10^5 levels crashed the process (a stack overflow in the reader's recursion).
  const std::string deep = nested(100000), deep_objects = nested(100000, '{', '}');
  std::vector<std::pair<std::string, std::string>> files;
  json j = triangle_gltf(true);
  j["asset"]["extras"] = "HERE";
  files.emplace_back("asset extras", with(j, deep));
  files.emplace_back("asset extras (objects)", with(j, deep_objects));
  j = triangle_gltf(true);
  j["nodes"][0]["extras"] = "HERE";
  files.emplace_back("node extras", with(j, deep));
  j = triangle_gltf(true);
  j["meshes"][0]["primitives"][0]["extensions"] = {{"EXT_whatever", "HERE"}};
  files.emplace_back("primitive extension", with(j, deep_objects));
  j = triangle_gltf(true);
  j["unknown"] = "HERE";
  files.emplace_back("unknown key", with(j, deep));
  files.emplace_back("bare", deep);
  for (const auto& [what, text] : files) {
    const FileError e = error_of([&] { load_gltf(text, false, LoadOptions{}); });
    EXPECT_FALSE(e.too_large()) << what;
    EXPECT_EQ(std::string(e.what()), "the glTF's JSON is nested deeper than 64 levels") << what;
    EXPECT_NE(e.where().find("(byte "), std::string::npos) << what;
  }
  // The JSON chunk of a GLB.
  j = triangle_gltf(false);
  j["asset"]["extras"] = "HERE";
  const FileError e =
      error_of([&] { load_gltf(glb(with(j, deep), triangle_bin()), true, LoadOptions{}); });
  EXPECT_EQ(std::string(e.what()), "the glTF's JSON is nested deeper than 64 levels");
  // At byte 20 (the chunk's start) + the 63rd bracket of extras' (the root and asset are the
  // first two levels).
  EXPECT_EQ(e.where(), at_byte(20 + with(j, deep).find("[[[[") + 62));
}

TEST(GltfLimits, DepthCountsBracketsOutsideStringsUpTo64) {
  // The file's own levels: the root object (1), "asset" (2), "extras" (3), and then 61 more.
  json j = triangle_gltf(true);
  j["asset"]["extras"] = "HERE";
  EXPECT_EQ(load_gltf(with(j, nested(62)), false, LoadOptions{}).triangles, 1u);
  const FileError e = error_of([&] { load_gltf(with(j, nested(63)), false, LoadOptions{}); });
  EXPECT_NE(std::string(e.what()).find("deeper than 64"), std::string::npos) << e.what();
  // Brackets in strings (escaped quotes too) are not nesting.
  j["asset"]["extras"] = {{"note", "\\\"" + std::string(100000, '[') + "\"{"}};
  EXPECT_EQ(load_gltf(j.dump(), false, LoadOptions{}).triangles, 1u);
  EXPECT_EQ(
      load_gltf(glb(triangle_gltf(false).dump(), triangle_bin()), true, LoadOptions{}).triangles,
      1u);
}

TEST(GltfLimits, OnlyAGlbsFirstBufferMayBeItsBinaryChunk) {
  // tinygltf copies the BIN chunk into every buffer without a uri: 10^4 of them in 200 KB of
  // JSON would make 10^4 copies of the chunk (here 1 MB: 10 GB).
  json j = triangle_gltf(false);
  const std::string bin = triangle_bin() + std::string(1 << 20, '\0');
  for (int i = 0; i < 10000; ++i) j["buffers"].push_back({{"byteLength", 1 << 20}});
  const FileError e = error_of([&] { load_gltf(glb(j.dump(), bin), true, LoadOptions{}); });
  EXPECT_FALSE(e.too_large());
  EXPECT_EQ(std::string(e.what()),
            "buffer 1 has no uri: in a GLB only the first buffer may be the binary chunk");
  // A second buffer of its own (a data: URI) is fine; so is the first alone.
  j = triangle_gltf(false);
  j["buffers"].push_back(
      {{"byteLength", 36},
       {"uri", "data:application/octet-stream;base64," + base64(bin.substr(0, 36))}});
  EXPECT_EQ(load_gltf(glb(j.dump(), bin), true, LoadOptions{}).triangles, 1u);
}

TEST(GltfLimits, PiecesAreCountedBeforeTheyAreMade) {
  // A mesh of 1000 primitives (no vertices of their own: an empty accessor) named by 2000
  // nodes: 2 * 10^6 pieces from 100 KB of JSON.
  json j = triangle_gltf(true);
  j["accessors"].push_back(
      {{"bufferView", 0}, {"componentType", 5126}, {"count", 0}, {"type", "VEC3"}});
  json primitives = json::array();
  for (int p = 0; p < 1000; ++p) primitives.push_back({{"attributes", {{"POSITION", 1}}}});
  j["meshes"].push_back({{"primitives", primitives}});
  json nodes = json::array(), roots = json::array();
  for (int n = 0; n < 2000; ++n) nodes.push_back({{"mesh", 1}}), roots.push_back(n);
  j["nodes"] = nodes;
  j["scenes"][0]["nodes"] = roots;
  const auto start = std::chrono::steady_clock::now();
  FileError e = error_of([&] { load_gltf(j.dump(), false, LoadOptions{}); });
  EXPECT_TRUE(e.too_large()) << e.what();
  EXPECT_NE(std::string(e.what()).find("2000000 objects"), std::string::npos) << e.what();
  std::printf("glTF of 2 * 10^6 pieces refused in %.2f s\n", seconds_since(start));
  EXPECT_LT(seconds_since(start), 2.0);
  // Against what is left of the request's objects.
  LoadOptions o;
  o.max_pieces = 999;
  j["nodes"] = {{{"mesh", 1}}};
  j["scenes"][0]["nodes"] = {0};
  e = error_of([&] { load_gltf(j.dump(), false, o); });
  EXPECT_TRUE(e.too_large()) << e.what();
  // 1000 are within the limit; as they have no triangle, none is kept (the one piece left is
  // the empty one that keeps the file's place among the objects).
  o.max_pieces = 1000;
  const auto loaded = load_gltf(j.dump(), false, o);
  EXPECT_EQ(loaded.pieces.size(), 1u);
  EXPECT_EQ(loaded.triangles, 0u);
  // Vertices and triangles over all nodes, before any is read: the triangle named by 10 nodes.
  j = triangle_gltf(true);
  j["nodes"] = json::array();
  for (int n = 0; n < 10; ++n) j["nodes"].push_back({{"mesh", 0}});
  j["scenes"][0]["nodes"] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
  o = LoadOptions{};
  o.max_triangles = 9;
  e = error_of([&] { load_gltf(j.dump(), false, o); });
  EXPECT_TRUE(e.too_large());
  EXPECT_NE(std::string(e.what()).find("at least 10 triangles"), std::string::npos) << e.what();
  o.max_triangles = 10;
  EXPECT_EQ(load_gltf(j.dump(), false, o).pieces.size(), 10u);
}

TEST(GltfLimits, AStripsTrianglesAreCheckedBeforeTheyAreMade) {
  json j = triangle_gltf(true);
  j["meshes"][0]["primitives"][0]["mode"] = 5;  // a strip of 3 vertices: 1 triangle
  LoadOptions o;
  o.max_triangles = 0;
  EXPECT_TRUE(error_of([&] { load_gltf(j.dump(), false, o); }).too_large());
  o.max_triangles = 1;
  EXPECT_EQ(load_gltf(j.dump(), false, o).triangles, 1u);
}

TEST(GltfLimits, ALongChainOfNodesIsWalkedWithoutRecursion) {
  // 10^5 nodes, each the only child of the one before, the triangle at the end: deep in the
  // node tree, flat in the JSON.
  json j = triangle_gltf(true);
  const int n = 100000;
  json nodes = json::array();
  for (int i = 0; i + 1 < n; ++i)
    nodes.push_back({{"children", {i + 1}}, {"translation", {0, 0, 1.0 / 1024}}});
  nodes.push_back({{"mesh", 0}, {"name", "end"}});
  j["nodes"] = nodes;
  const Model m = load_gltf(j.dump(), false, LoadOptions{});
  ASSERT_EQ(m.pieces.size(), 1u);
  EXPECT_EQ(m.pieces[0].label, "end");
  EXPECT_EQ(m.pieces[0].transform[3][2], 99999.0f / 1024);  // exact in float, step by step
}

}  // namespace
}  // namespace lightcast::io
