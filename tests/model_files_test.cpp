// Model files (OBJ, PLY, STL, glTF/GLB) through the request path: parse, attach_parts,
// load_files, then the same normals and lighting as inline meshes. Expected values are worked
// out by hand in the comments; the bunny is compared with the same mesh sent as JSON arrays.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "api/base64.h"
#include "api/file_parts.h"
#include "api/requests.h"
#include "core/camera.h"
#include "core/lighting.h"
#include "core/shade_geometry.h"

namespace lightcast {
namespace {

using nlohmann::json;

// A scene of one file object (plus whatever `extra` sets on the object).
std::string file_scene(const json& file, const json& extra = json::object()) {
  json object = {{"name", "model"}, {"file", file}};
  for (auto it = extra.begin(); it != extra.end(); ++it) object[it.key()] = it.value();
  return json{{"objects", json::array({object})}}.dump();
}

Scene prepared(const std::string& body, const api::FileParts& parts = {},
               const api::Limits& limits = {}) {
  auto result = api::prepare_scene(body, parts, limits);
  if (auto* e = std::get_if<api::ApiError>(&result)) {
    ADD_FAILURE() << e->status << " " << e->path << ": " << e->message;
    return {};
  }
  return std::get<Scene>(std::move(result));
}

api::ApiError refused(const std::string& body, const api::FileParts& parts = {},
                      const api::Limits& limits = {}) {
  auto result = api::prepare_scene(body, parts, limits);
  if (auto* e = std::get_if<api::ApiError>(&result)) return *e;
  ADD_FAILURE() << "accepted: " << body.substr(0, 200);
  return {};
}

glm::vec3 vec3_at(const std::vector<float>& v, size_t i) {
  return {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
}

void expect_near(glm::vec3 a, glm::vec3 b, float tol, const std::string& what) {
  EXPECT_NEAR(a.x, b.x, tol) << what;
  EXPECT_NEAR(a.y, b.y, tol) << what;
  EXPECT_NEAR(a.z, b.z, tol) << what;
}

// ---------------------------------------------------------------------------------------------
// OBJ

// The unit cube [-1,1]^3: v 1..8 at (+-1,+-1,+-1), six quads counter-clockwise seen from
// outside. Sides (+-x, +-y) in smoothing group 1, top and bottom (+-z) in group 2.
const char* kCubeObj = R"(# cube with two smoothing groups
v -1 -1 -1
v  1 -1 -1
v  1  1 -1
v -1  1 -1
v -1 -1  1
v  1 -1  1
v  1  1  1
v -1  1  1
s 1
f 2 3 7 6
f 4 1 5 8
f 3 4 8 7
f 1 2 6 5
s 2
f 5 6 7 8
f 1 4 3 2
)";

TEST(ObjFile, CubeWithTwoSmoothingGroupsHasExactlyTheSharedAndSplitNormals) {
  // Angle weighting: each quad adds 90 degrees at each of its corners however it is split in
  // two, so by hand: a side vertex at (sx, sy, z) is the mean of its two side faces,
  // (sx, sy, 0)/sqrt(2); a top or bottom vertex has its face's normal (0, 0, sz). Group 1 has
  // the 8 corners once, group 2 the 4 top and 4 bottom corners: 16 shaded vertices.
  const Scene scene = prepared(
      file_scene({{"format", "obj"}, {"data", kCubeObj}}, {{"normals", {{"weighting", "angle"}}}}));
  ASSERT_EQ(scene.objects.size(), 1u);
  const ShadedMesh s = shade_geometry(scene.objects[0]);
  ASSERT_EQ(s.vertex_count(), 16u);
  ASSERT_EQ(s.triangle_count(), 12u);
  const float r = 1.0f / std::sqrt(2.0f);
  std::vector<int> side(16, -1);  // 1: used by a side triangle, 0: by a top/bottom one
  for (size_t t = 0; t < s.triangle_count(); ++t) {
    const glm::vec3 a = vec3_at(s.positions, s.indices[3 * t]);
    const glm::vec3 b = vec3_at(s.positions, s.indices[3 * t + 1]);
    const glm::vec3 c = vec3_at(s.positions, s.indices[3 * t + 2]);
    const int is_side = (a.z == b.z && b.z == c.z) ? 0 : 1;
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = s.indices[3 * t + k];
      EXPECT_TRUE(side[v] == -1 || side[v] == is_side) << "vertex " << v << " in both groups";
      side[v] = is_side;
    }
  }
  // The file's vertex k (1-based in the OBJ) is at the k-th position listed above.
  const float file_positions[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                      {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
  std::set<std::pair<uint32_t, int>> seen;
  for (size_t v = 0; v < 16; ++v) {
    const glm::vec3 p = vec3_at(s.positions, v);
    const glm::vec3 n = vec3_at(s.normals, v);
    ASSERT_LT(s.source_vertex[v], 8u);
    const float* fp = file_positions[s.source_vertex[v]];
    EXPECT_EQ(p, glm::vec3(fp[0], fp[1], fp[2])) << "source_vertex of " << v;
    seen.insert({s.source_vertex[v], side[v]});
    if (side[v] == 1) {
      expect_near(n, glm::vec3(p.x * r, p.y * r, 0.0f), 1e-6f, "side vertex " + std::to_string(v));
    } else {
      ASSERT_EQ(side[v], 0);
      EXPECT_EQ(n, glm::vec3(0.0f, 0.0f, p.z)) << "top/bottom vertex " << v;
    }
  }
  EXPECT_EQ(seen.size(), 16u);  // every file vertex once per group
}

TEST(ObjFile, SmoothingOffFaceIsFacetedAndTheRestStaySmooth) {
  // As the cube above, with the +x face "s off": its 4 corners get (1,0,0) alone; at those
  // corners the remaining group-1 face (+y or -y) has its own normal (0, sy, 0), and at the 4
  // corners with x = -1 the two group-1 faces still meet: (-1, sy, 0)/sqrt(2).
  std::string obj = kCubeObj;
  obj.replace(obj.find("s 1\nf 2 3 7 6\n"), 14, "s off\nf 2 3 7 6\ns 1\n");
  const Scene scene = prepared(
      file_scene({{"format", "obj"}, {"data", obj}}, {{"normals", {{"weighting", "angle"}}}}));
  const ShadedMesh s = shade_geometry(scene.objects[0]);
  // +x face: its 2 triangles' 6 corners, all with the normal (1,0,0); build_normals keeps one
  // vertex per (file vertex, normal), so 4. Group 1 (-x, +y, -y): the 8 corners once; group 2: 8.
  ASSERT_EQ(s.vertex_count(), 20u);
  const float r = 1.0f / std::sqrt(2.0f);
  size_t facet = 0;
  for (size_t t = 0; t < s.triangle_count(); ++t) {
    const glm::vec3 a = vec3_at(s.positions, s.indices[3 * t]);
    const glm::vec3 b = vec3_at(s.positions, s.indices[3 * t + 1]);
    const glm::vec3 c = vec3_at(s.positions, s.indices[3 * t + 2]);
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = s.indices[3 * t + k];
      const glm::vec3 p = vec3_at(s.positions, v), n = vec3_at(s.normals, v);
      if (a.x == 1 && b.x == 1 && c.x == 1) {
        EXPECT_EQ(n, glm::vec3(1, 0, 0));
        ++facet;
      } else if (a.z == b.z && b.z == c.z) {
        EXPECT_EQ(n, glm::vec3(0, 0, p.z));
      } else if (a.y == b.y && b.y == c.y && p.x == 1) {
        EXPECT_EQ(n, glm::vec3(0, p.y, 0));
      } else if (p.x == -1) {
        expect_near(n, glm::vec3(-r, p.y * r, 0), 1e-6f, "x=-1 corner");
      } else {
        ADD_FAILURE() << "unexpected triangle corner";
      }
    }
  }
  EXPECT_EQ(facet, 6u);
}

TEST(ObjFile, ObjectSmoothingGroupsReplaceTheFiles) {
  // All 12 triangles in one mask: the file's groups are ignored, every corner is shared by its
  // three faces (8 vertices), normal (sx, sy, sz)/sqrt(3) with angle weighting.
  const Scene scene = prepared(file_scene(
      {{"format", "obj"}, {"data", kCubeObj}},
      {{"normals", {{"weighting", "angle"}, {"smoothing_groups", std::vector<int>(12, 1)}}}}));
  const ShadedMesh s = shade_geometry(scene.objects[0]);
  ASSERT_EQ(s.vertex_count(), 8u);
  for (size_t v = 0; v < 8; ++v)
    expect_near(vec3_at(s.normals, v), vec3_at(s.positions, v) / std::sqrt(3.0f), 1e-6f, "corner");
  const auto e = refused(file_scene({{"format", "obj"}, {"data", kCubeObj}},
                                    {{"normals", {{"smoothing_groups", std::vector<int>(6, 1)}}}}));
  EXPECT_EQ(e.path, "/objects/0/normals/smoothing_groups");
}

TEST(ObjFile, GivenNormalsAndConcaveNGonTriangulated) {
  // An L-shaped hexagon in z = 0 (area 3: a 2x2 square minus a 1x1 corner), concave at (1,1),
  // with one vn: ear clipping makes 4 counter-clockwise triangles covering exactly the L.
  const char* obj =
      "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nvn 0 0 1\n"
      "f 1//1 2//1 3//1 4//1 5//1 6//1\n";
  const Scene scene = prepared(file_scene({{"format", "obj"}, {"data", obj}}));
  const ShadedMesh s = shade_geometry(scene.objects[0]);
  ASSERT_EQ(s.triangle_count(), 4u);
  double area = 0;
  for (size_t t = 0; t < 4; ++t) {
    const glm::vec3 a = vec3_at(s.positions, s.indices[3 * t]);
    const glm::vec3 b = vec3_at(s.positions, s.indices[3 * t + 1]);
    const glm::vec3 c = vec3_at(s.positions, s.indices[3 * t + 2]);
    const double z = 0.5 * glm::cross(b - a, c - a).z;
    EXPECT_GT(z, 0.0) << "triangle " << t << " is not counter-clockwise (or is flat)";
    // No triangle covers the missing square's centre (1.5, 1.5).
    const glm::vec2 q(1.5f, 1.5f);
    const auto side = [&](glm::vec3 u, glm::vec3 w) {
      return (w.x - u.x) * (q.y - u.y) - (w.y - u.y) * (q.x - u.x);
    };
    EXPECT_FALSE(side(a, b) > 0 && side(b, c) > 0 && side(c, a) > 0) << "triangle " << t;
    area += z;
  }
  EXPECT_DOUBLE_EQ(area, 3.0);
  for (size_t v = 0; v < s.vertex_count(); ++v)
    EXPECT_EQ(vec3_at(s.normals, v), glm::vec3(0, 0, 1));
  EXPECT_EQ(s.source_vertex, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
}

const char* kTwoMaterialObj = R"(mtllib two.mtl
v 0 0 0
v 1 0 0
v 0 1 0
v 1 1 0
o first
usemtl red
f 1 2 3
o second
g part
usemtl blue
f 2 4 3
)";
const char* kTwoMaterialMtl = R"(newmtl red
Ka 0.1 0 0
Kd 0.9 0.1 0.1
Ks 0.5 0.5 0.5
Ke 0 0 0.2
Ns 250
d 0.5
newmtl blue
Ka 0 0 0.1
Kd 0.1 0.1 0.9
Ks 0 0 0
Ns 10
)";

TEST(ObjFile, UsemtlMaterialsBecomeObjectsWithTheMtlColours) {
  for (bool as_part : {false, true}) {
    json file = {{"format", "obj"}, {"data", kTwoMaterialObj}};
    api::FileParts parts;
    if (as_part) {
      file["mtl_part"] = "two.mtl";
      parts["two.mtl"] = kTwoMaterialMtl;
    } else {
      file["mtl"] = kTwoMaterialMtl;
    }
    const Scene scene = prepared(file_scene(file), parts);
    ASSERT_EQ(scene.objects.size(), 2u);
    EXPECT_EQ(scene.objects[0].name, "model/red");
    EXPECT_EQ(scene.objects[1].name, "model/blue");
    const Material& red = scene.objects[0].material;
    EXPECT_EQ(red.ambient, Color(0.1f, 0, 0, 1));
    EXPECT_EQ(red.diffuse, Color(0.9f, 0.1f, 0.1f, 0.5f));  // d -> diffuse alpha
    EXPECT_EQ(red.specular, Color(0.5f, 0.5f, 0.5f, 1));
    EXPECT_EQ(red.emission, Color(0, 0, 0.2f, 1));
    EXPECT_EQ(red.shininess, 128.0f);  // Ns 250 clamped to GL's 128
    EXPECT_EQ(scene.objects[0].back_material.diffuse, red.diffuse);
    const Material& blue = scene.objects[1].material;
    EXPECT_EQ(blue.diffuse, Color(0.1f, 0.1f, 0.9f, 1));
    EXPECT_EQ(blue.shininess, 10.0f);
    // Each object holds its own triangle; source_vertex is the OBJ's v number - 1.
    const ShadedMesh a = shade_geometry(scene.objects[0]);
    const ShadedMesh b = shade_geometry(scene.objects[1]);
    EXPECT_EQ(a.source_vertex, (std::vector<uint32_t>{0, 1, 2}));
    EXPECT_EQ(b.source_vertex, (std::vector<uint32_t>{1, 3, 2}));
  }
}

TEST(ObjFile, BadInputIsAClearError) {
  struct Case {
    json file;
    std::string path, message;
  };
  const std::vector<Case> cases = {
      {{{"format", "obj"}, {"data", kTwoMaterialObj}},
       "/objects/0/file/data",
       "inline data: the OBJ names the material library \"two.mtl\", but no MTL was given "
       "(file.mtl or file.mtl_part), or remove the mtllib line (line 1)"},
      {{{"format", "obj"}, {"data", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 3\nf 1 2 4\n"}},
       "/objects/0/file/data",
       "inline data: face 2 uses vertex 4, but the file has 3 (v) vertices (line 6)"},
      {{{"format", "obj"}, {"data", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//2 3//1\n"}},
       "/objects/0/file/data",
       "inline data: face 1 uses normal 2, but the file has 1 (vn) normals (line 5)"},
      {{{"format", "obj"}, {"data", "v 0 0 0\nv 1 0 0\nf 1 2\n"}},
       "/objects/0/file/data",
       "inline data: a face has fewer than 3 vertices (line 3)"},
      {{{"format", "obj"},
        {"data", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl green\nf 1 2 3\n"},
        {"mtl", "newmtl red\nKd 1 0 0\n"}},
       "/objects/0/file/data",
       "inline data: usemtl \"green\": the MTL defines no material of that name (line 5)"},
      {{{"format", "obj"}, {"data", "v 0 0 0\n"}, {"mtl", "newmtl red\n"}},
       "/objects/0/file/data",
       "inline data: an MTL was given, but the OBJ has no mtllib statement that uses it"},
  };
  for (const Case& c : cases) {
    const auto e = refused(file_scene(c.file));
    EXPECT_EQ(e.status, 422);
    EXPECT_EQ(e.code, "invalid_scene");
    EXPECT_EQ(e.path, c.path);
    EXPECT_EQ(e.message, c.message);
  }
}

// ---------------------------------------------------------------------------------------------
// Parts and the file object's keys

TEST(FileParts, PartsAreAttachedAndMissingOnesNamed) {
  const std::string body = file_scene({{"format", "obj"}, {"part", "cube"}});
  const Scene scene = prepared(body, {{"cube", kCubeObj}, {"scene", "{}"}});
  EXPECT_EQ(shade_geometry(scene.objects[0]).triangle_count(), 12u);
  auto e = refused(body, {{"cub", kCubeObj}});
  EXPECT_EQ(e.path, "/objects/0/file/part");
  EXPECT_EQ(e.message, "no multipart part is named \"cube\" (the request's parts are \"cub\")");
  e = refused(body);
  EXPECT_EQ(e.path, "/objects/0/file/part");
  e = refused(file_scene({{"format", "obj"}, {"data", kTwoMaterialObj}, {"mtl_part", "m"}}));
  EXPECT_EQ(e.path, "/objects/0/file/mtl_part");
  // A file error names the part.
  e = refused(body, {{"cube", "v 0 0 0\nf 1 2 3\n"}});
  EXPECT_EQ(e.path, "/objects/0/file/part");
  EXPECT_EQ(e.message.rfind("part \"cube\": face 1 uses vertex 2", 0), 0u) << e.message;
}

TEST(FileParts, FileKeysAreStrict) {
  const auto bad = [](const json& file, const std::string& path) {
    const auto e = refused(file_scene(file));
    EXPECT_EQ(e.status, 422);
    EXPECT_EQ(e.path, path) << e.message;
  };
  bad({{"format", "obj"}, {"data", "v 0 0 0\n"}, {"mtl_text", "x"}}, "/objects/0/file/mtl_text");
  bad({{"format", "ply"}, {"data", "ply\n"}, {"mtl", "x"}}, "/objects/0/file/mtl");
  bad({{"format", "stl"}, {"data", "solid\n"}, {"mtl_part", "x"}}, "/objects/0/file/mtl_part");
  bad({{"format", "obj"}, {"data", "v 0 0 0\n"}, {"mtl", "x"}, {"mtl_part", "y"}},
      "/objects/0/file/mtl_part");
  bad({{"format", "obj"}, {"data", "v 0 0 0\n"}, {"mtl_part", ""}}, "/objects/0/file/mtl_part");
  bad({{"format", "obj"}, {"data", ""}}, "/objects/0/file/data");
}

// ---------------------------------------------------------------------------------------------
// PLY

// A unit square in z = 0 of two triangles (one convex quad face, fanned from its first corner:
// (0,1,2) and (0,2,3)), normals (0,0,1), uchar colours.
const char* kPlyAscii = R"(ply
format ascii 1.0
comment a quad
element vertex 4
property float x
property float y
property float z
property float nx
property float ny
property float nz
property uchar red
property uchar green
property uchar blue
element face 1
property list uchar int vertex_indices
end_header
0 0 0 0 0 1 255 0 0
1 0 0 0 0 1 0 255 0
1 1 0 0 0 1 0 0 255
0 1 0 0 0 1 51 102 204
4 0 1 2 3
)";

// Found by fuzz/ply_fuzz: without faces the vertices were handed on without indices, which
// reads as a triangle list of them.
TEST(PlyFile, AFileWithoutFacesIsRefused) {
  const std::string vertices =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\n";
  for (const std::string& faces :
       {std::string(), std::string("element face 0\nproperty list uchar int vertex_indices\n")}) {
    const auto e = refused(file_scene(
        {{"format", "ply"}, {"data", vertices + faces + "end_header\n0 0 0\n1 0 0\n0 1 0\n"}}));
    EXPECT_EQ(e.status, 422);
    EXPECT_EQ(e.path, "/objects/0/file/data");
    EXPECT_EQ(e.message, "inline data: the file has no faces: nothing to light");
  }
}

template <class T>
void put(std::string& out, T value, bool big) {
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  if (big) std::reverse(b, b + sizeof(T));
  out.append(b, sizeof(T));
}

std::string binary_ply(bool big, uint32_t claimed_vertices = 4) {
  std::string out = std::string("ply\nformat ") +
                    (big ? "binary_big_endian" : "binary_little_endian") + " 1.0\nelement vertex " +
                    std::to_string(claimed_vertices) +
                    "\nproperty float x\nproperty float y\nproperty float z\n"
                    "property float nx\nproperty float ny\nproperty float nz\n"
                    "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const float p[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const uint8_t c[4][3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {51, 102, 204}};
  for (int v = 0; v < 4; ++v) {
    for (float x : p[v]) put(out, x, big);
    for (float x : {0.0f, 0.0f, 1.0f}) put(out, x, big);
    for (uint8_t x : c[v]) put(out, x, big);
  }
  put(out, uint8_t(4), big);
  for (int32_t i : {0, 1, 2, 3}) put(out, i, big);
  return out;
}

// Found by fuzz/ply_fuzz: a double of 1e300 is finite, and was stored as the float inf.
TEST(PlyFile, VertexValuesBeyondFloatAreRefused) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
      "property double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "1e300 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const auto e = refused(file_scene({{"format", "ply"}, {"data", ply}}));
  EXPECT_EQ(e.status, 422);
  EXPECT_EQ(e.message, "inline data: vertex 0 has a non-finite x (line 10)");
}

// Found by fuzz/ply_fuzz: the vertex rows of a binary file were read in place where the header
// check had counted the lists before them at their fewest entries (a face of 3 corners), so
// longer faces before the vertices put the rows' end past the file's.
TEST(PlyFile, BinaryVertexRowsAfterLongerFacesAreCheckedAgainstTheFile) {
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement face 1\nproperty list uchar int "
      "vertex_indices\nelement vertex 3\nproperty float x\nproperty float y\nproperty float "
      "z\nend_header\n";
  put(ply, uint8_t(4), false);
  for (int32_t i : {0, 1, 2, 0}) put(ply, i, false);
  for (float x : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f}) put(ply, x, false);  // a float short
  const auto e = refused(file_scene({{"format", "ply"}, {"part", "m.ply"}}), {{"m.ply", ply}});
  EXPECT_EQ(e.status, 422);
  EXPECT_NE(e.message.find("the file ends in the middle of its data (truncated?)"),
            std::string::npos)
      << e.message;
}

// Found by fuzz/ply_fuzz: float-typed indices of a binary face element with only its list (the
// fast path) turned an index of 1e25 into an int64 for its message (undefined behaviour), and
// read 2.5 as vertex 2 where the other path refuses it. Both paths now refuse an index that is
// not a whole number in [0, 2^32) with the same message, and name its byte.
TEST(PlyFile, FloatIndicesMustBeWholeNumbers) {
  const std::string vertices =
      "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  for (const bool only_the_list : {true, false}) {
    std::string header = "ply\nformat binary_little_endian 1.0\n" + vertices +
                         "element face 1\nproperty list uchar float vertex_indices\n" +
                         (only_the_list ? "" : "property uchar flags\n") + "end_header\n";
    std::string body;
    for (float x : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put(body, x, false);
    const auto with_face = [&](uint8_t count, std::vector<float> indices) {
      std::string ply = header + body;
      put(ply, count, false);
      for (float i : indices) put(ply, i, false);
      if (!only_the_list) put(ply, uint8_t(0), false);
      return ply;
    };
    const size_t list_at = header.size() + body.size();  // the count (1 byte), then 4 per index
    const auto message_of = [&](const std::string& ply) {
      return refused(file_scene({{"format", "ply"}, {"part", "m.ply"}}), {{"m.ply", ply}}).message;
    };
    EXPECT_EQ(message_of(with_face(3, {0, 1, 2.5f})),
              "part \"m.ply\": a vertex index must be a whole number >= 0 (byte " +
                  std::to_string(list_at + 9) + ")")
        << only_the_list;
    EXPECT_EQ(message_of(with_face(3, {0, 1e25f, 2})),
              "part \"m.ply\": a vertex index must be a whole number >= 0 (byte " +
                  std::to_string(list_at + 5) + ")")
        << only_the_list;
    EXPECT_EQ(message_of(with_face(3, {0, -1, 2})),
              "part \"m.ply\": a vertex index must be a whole number >= 0 (byte " +
                  std::to_string(list_at + 5) + ")")
        << only_the_list;
    EXPECT_EQ(message_of(with_face(3, {0, 1, 7})),
              "part \"m.ply\": face 0 uses vertex 7, but the file has 3 vertices (byte " +
                  std::to_string(list_at + 9) + ")")
        << only_the_list;
    const Scene scene = prepared(file_scene({{"format", "ply"}, {"part", "m.ply"}}),
                                 {{"m.ply", with_face(3, {0, 1, 2})}});
    const auto& file = std::get<FileGeometry>(scene.objects[0].geometry);
    EXPECT_EQ(file.loaded->mesh.indices, (std::vector<uint32_t>{0, 1, 2})) << only_the_list;
  }
}

void expect_square(const ShadedMesh& s) {
  ASSERT_EQ(s.vertex_count(), 4u);
  EXPECT_EQ(s.positions, (std::vector<float>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}));
  EXPECT_EQ(s.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  for (size_t v = 0; v < 4; ++v) EXPECT_EQ(vec3_at(s.normals, v), glm::vec3(0, 0, 1));
  EXPECT_EQ(s.source_vertex, (std::vector<uint32_t>{0, 1, 2, 3}));
  ASSERT_EQ(s.colors.size(), 16u);
  EXPECT_EQ(s.colors[0], 1.0f);
  EXPECT_EQ(s.colors[5], 1.0f);
  EXPECT_EQ(s.colors[12], 51.0f / 255.0f);
  EXPECT_EQ(s.colors[13], 102.0f / 255.0f);
  EXPECT_EQ(s.colors[14], 204.0f / 255.0f);
  EXPECT_EQ(s.colors[15], 1.0f);
}

TEST(PlyFile, AsciiAndBothBinariesGiveTheSameMesh) {
  expect_square(
      shade_geometry(prepared(file_scene({{"format", "ply"}, {"data", kPlyAscii}})).objects[0]));
  for (bool big : {false, true}) {
    const std::string bytes = binary_ply(big);
    // Inline as base64, and as a part of raw bytes.
    expect_square(shade_geometry(
        prepared(file_scene({{"format", "ply"}, {"data", api::base64_encode(bytes)}})).objects[0]));
    expect_square(shade_geometry(
        prepared(file_scene({{"format", "ply"}, {"part", "p"}}), {{"p", bytes}}).objects[0]));
  }
}

TEST(PlyFile, SmoothIgnoresTheFilesNormals) {
  // Mode smooth: normals computed from the winding, (0,0,1) too, but the mesh is rebuilt
  // without the file's normals (replace them with (1,0,0) to see that they are unused).
  std::string ply = kPlyAscii;
  for (const char* row : {"0 0 0 0 0 1 ", "1 0 0 0 0 1 ", "1 1 0 0 0 1 ", "0 1 0 0 0 1 "}) {
    std::string replaced = row;
    replaced.replace(6, 5, "1 0 0");
    ply.replace(ply.find(row), replaced.size(), replaced);
  }
  const ShadedMesh given =
      shade_geometry(prepared(file_scene({{"format", "ply"}, {"data", ply}})).objects[0]);
  for (size_t v = 0; v < 4; ++v) ASSERT_EQ(vec3_at(given.normals, v), glm::vec3(1, 0, 0));
  const Scene scene =
      prepared(file_scene({{"format", "ply"}, {"data", ply}}, {{"normals", {{"mode", "smooth"}}}}));
  const ShadedMesh s = shade_geometry(scene.objects[0]);
  for (size_t v = 0; v < 4; ++v) EXPECT_EQ(vec3_at(s.normals, v), glm::vec3(0, 0, 1));
}

TEST(PlyFile, BadInputIsAClearErrorBeforeAnyAllocation) {
  const auto error = [](const std::string& bytes, const api::Limits& limits = {}) {
    return refused(file_scene({{"format", "ply"}, {"part", "m.ply"}}), {{"m.ply", bytes}}, limits);
  };
  // 2^31 vertices claimed in a file of a few hundred bytes: refused from the header alone.
  auto e = error(binary_ply(false, 1u << 31));
  EXPECT_EQ(e.status, 422);
  EXPECT_EQ(e.path, "/objects/0/file/part");
  EXPECT_EQ(e.message.rfind("part \"m.ply\": element vertex claims 2147483648 rows, but the", 0),
            0u)
      << e.message;
  // Truncated: the last index is cut off.
  std::string cut = binary_ply(false);
  cut.resize(cut.size() - 2);
  e = error(cut);
  EXPECT_EQ(e.status, 422);
  EXPECT_NE(e.message.find("truncated"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("(byte "), std::string::npos) << e.message;
  // Wrong magic.
  e = error("plx\nformat ascii 1.0\nend_header\n");
  EXPECT_EQ(e.message,
            "part \"m.ply\": not a PLY file: it must begin with the line \"ply\" (byte 0)");
  // Index out of range, with the line.
  std::string bad = kPlyAscii;
  bad.replace(bad.find("4 0 1 2 3"), 9, "4 0 1 2 4");
  e = error(bad);
  EXPECT_EQ(e.message,
            "part \"m.ply\": face 0 uses vertex 4, but the file has 4 vertices (line 21)");
  // The same in binary (both byte orders): the byte offset of the bad index, by hand: after the
  // header, 4 vertices of 27 bytes (6 floats, 3 uchars), the face's count byte, 3 indices.
  for (bool big : {false, true}) {
    std::string bytes = binary_ply(big);
    const size_t header = bytes.size() - (4 * 27 + 1 + 16);
    const size_t at = header + 4 * 27 + 1 + 3 * 4;
    const int32_t four = 4;
    std::memcpy(&bytes[at], &four, 4);
    if (big) std::reverse(bytes.begin() + long(at), bytes.begin() + long(at) + 4);
    e = error(bytes);
    EXPECT_EQ(e.message,
              "part \"m.ply\": face 0 uses vertex 4, but the file has 4 vertices (byte " +
                  std::to_string(at) + ")");
  }
  // Within the data, over the request's limits: 413.
  api::Limits limits;
  limits.max_vertices = 3;
  e = error(kPlyAscii, limits);
  EXPECT_EQ(e.status, 413);
  EXPECT_EQ(e.code, "too_large");
}

// ---------------------------------------------------------------------------------------------
// STL

// One triangle (0,0,0) (1,0,0) (0,1,0) with a stored facet normal (0,0,1), and a second facet
// (1,0,0) (1,1,0) (0,1,0) sharing an edge, stored normal (0,0,0) as some exporters write.
const char* kStlAscii = R"(solid two
facet normal 0 0 1
  outer loop
    vertex 0 0 0
    vertex 1 0 0
    vertex 0 1 0
  endloop
endfacet
facet normal 0 0 0
  outer loop
    vertex 1 0 0
    vertex 1 1 0
    vertex 0 1 0
  endloop
endfacet
endsolid two
)";

std::string binary_stl(uint32_t claimed = 2, const std::string& header = "binary") {
  std::string out = header;
  out.resize(80, '\0');
  put(out, claimed, false);
  const float facets[2][12] = {{0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0},
                               {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}};
  for (const auto& f : facets) {
    for (float x : f) put(out, x, false);
    put(out, uint16_t(0), false);
  }
  return out;
}

TEST(StlFile, AsciiAndBinaryAreFacetedUnlessAskedToSmooth) {
  const std::vector<std::string> files = {kStlAscii, binary_stl(),
                                          binary_stl(2, "solid but binary")};
  for (const std::string& bytes : files) {
    const auto load = [&](const char* mode) {
      return shade_geometry(
          prepared(file_scene({{"format", "stl"}, {"part", "s"}}, {{"normals", {{"mode", mode}}}}),
                   {{"s", bytes}})
              .objects[0]);
    };
    // auto: faceted from the winding, 6 corners, source_vertex the file's corner numbers.
    const ShadedMesh f = load("auto");
    ASSERT_EQ(f.vertex_count(), 6u);
    EXPECT_EQ(f.source_vertex, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
    for (size_t v = 0; v < 6; ++v) EXPECT_EQ(vec3_at(f.normals, v), glm::vec3(0, 0, 1));
    // given: the stored facet normals, zero included.
    const ShadedMesh g = load("given");
    EXPECT_EQ(vec3_at(g.normals, 0), glm::vec3(0, 0, 1));
    EXPECT_EQ(vec3_at(g.normals, 3), glm::vec3(0, 0, 0));
    // smooth: equal corners welded, 4 vertices; each is the first corner at its position.
    const ShadedMesh s = load("smooth");
    ASSERT_EQ(s.vertex_count(), 4u);
    EXPECT_EQ(s.source_vertex, (std::vector<uint32_t>{0, 1, 2, 4}));
    EXPECT_EQ(s.indices, (std::vector<uint32_t>{0, 1, 2, 1, 3, 2}));
  }
}

TEST(StlFile, BadInputIsAClearError) {
  const auto error = [](const std::string& bytes) {
    return refused(file_scene({{"format", "stl"}, {"part", "s.stl"}}), {{"s.stl", bytes}});
  };
  std::string cut = binary_stl();
  cut.resize(cut.size() - 1);
  auto e = error(cut);
  EXPECT_EQ(e.status, 422);
  EXPECT_EQ(e.message,
            "part \"s.stl\": the header claims 2 facets, which take 184 bytes, but the file has "
            "183 (truncated?) (byte 80)");
  e = error(binary_stl(1u << 31));
  EXPECT_EQ(e.status, 422);
  EXPECT_NE(e.message.find("claims 2147483648 facets"), std::string::npos) << e.message;
  std::string ascii = kStlAscii;
  e = error(ascii.substr(0, ascii.find("endloop")));
  EXPECT_EQ(
      e.message,
      "part \"s.stl\": expected \"endloop\", found the end of the file (truncated?) (line 7)");
  e = error("solid x\nfacet normal 0 0 1\n outer loop\n vertex 0 0 nan\n");
  EXPECT_EQ(e.message, "part \"s.stl\": expected a finite number, found \"nan\" (line 4)");
}

// ---------------------------------------------------------------------------------------------
// glTF / GLB

// Buffer: 3 positions, 3 normals (float VEC3), 3 uint16 indices (+2 bytes of padding).
std::string gltf_buffer() {
  std::string b;
  for (float x : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put(b, x, false);
  for (int i = 0; i < 3; ++i)
    for (float x : {0.f, 0.f, 1.f}) put(b, x, false);
  for (uint16_t i : {0, 1, 2}) put(b, i, false);
  put(b, uint16_t(0), false);
  return b;  // 80 bytes
}

// root (translation (1,0,0), rotation 90 degrees about +y) with two children: "tri" (translation
// (0,1,0), scale 2, the mesh) and "lamp" (translation (0,0,2), a spot light).
json gltf_json(const std::string& buffer_uri, size_t position_count = 3) {
  const double h = std::sqrt(0.5);
  json buffer = {{"byteLength", 80}};
  if (!buffer_uri.empty()) buffer["uri"] = buffer_uri;
  return {
      {"asset", {{"version", "2.0"}}},
      {"extensionsUsed", {"KHR_lights_punctual"}},
      {"extensions",
       {{"KHR_lights_punctual",
         {{"lights",
           {{{"type", "spot"},
             {"color", {1.0, 0.5, 0.25}},
             {"intensity", 3.0},
             {"range", 10.0},
             {"spot", {{"innerConeAngle", 0.25}, {"outerConeAngle", 0.5}}}}}}}}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes",
       {{{"name", "root"},
         {"translation", {1, 0, 0}},
         {"rotation", {0, h, 0, h}},
         {"children", {1, 2}}},
        {{"name", "tri"}, {"translation", {0, 1, 0}}, {"scale", {2, 2, 2}}, {"mesh", 0}},
        {{"name", "lamp"},
         {"translation", {0, 0, 2}},
         {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}}}},
      {"meshes",
       {{{"name", "triangle"},
         {"primitives",
          {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}}, {"indices", 2}, {"material", 0}}}}}}},
      {"materials",
       {{{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.25, 1.0, 0.75}}}},
         {"emissiveFactor", {0.1, 0.2, 0.3}}}}},
      {"accessors",
       {{{"bufferView", 0},
         {"componentType", 5126},
         {"count", position_count},
         {"type", "VEC3"},
         {"min", {0, 0, 0}},
         {"max", {1, 1, 0}}},
        {{"bufferView", 0},
         {"byteOffset", 36},
         {"componentType", 5126},
         {"count", 3},
         {"type", "VEC3"}},
        {{"bufferView", 1}, {"componentType", 5123}, {"count", 3}, {"type", "SCALAR"}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 72}},
        {{"buffer", 0}, {"byteOffset", 72}, {"byteLength", 6}}}},
      {"buffers", {buffer}}};
}

std::string glb(const json& j, const std::string& bin) {
  std::string text = j.dump();
  while (text.size() % 4) text += ' ';
  std::string out = "glTF";
  put(out, uint32_t(2), false);
  put(out, uint32_t(12 + 8 + text.size() + 8 + bin.size()), false);
  put(out, uint32_t(text.size()), false);
  put(out, uint32_t(0x4E4F534A), false);  // JSON
  out += text;
  put(out, uint32_t(bin.size()), false);
  put(out, uint32_t(0x004E4942), false);  // BIN
  out += bin;
  return out;
}

void expect_gltf_scene(const Scene& scene) {
  ASSERT_EQ(scene.objects.size(), 1u);
  const Object& o = scene.objects[0];
  EXPECT_EQ(o.name, "model");
  // By hand, object transform T(0,0,-1): file vertex (1,0,0) -> S2 (2,0,0) -> T(0,1,0) (2,1,0)
  // -> Ry(90) (x' = z, z' = -x) (0,1,-2) -> T(1,0,0) (1,1,-2) -> T(0,0,-1) (1,1,-3).
  expect_near(glm::vec3(o.model * glm::vec4(1, 0, 0, 1)), glm::vec3(1, 1, -3), 1e-6f, "vertex 1");
  // (0,1,0) -> (0,2,0) -> (0,3,0) -> (0,3,0) (on the axis) -> (1,3,0) -> (1,3,-1).
  expect_near(glm::vec3(o.model * glm::vec4(0, 1, 0, 1)), glm::vec3(1, 3, -1), 1e-6f, "vertex 2");
  // Base colour -> ambient (alpha 1) and diffuse; emissive -> emission; GL's specular.
  EXPECT_EQ(o.material.diffuse, Color(0.5f, 0.25f, 1.0f, 0.75f));
  EXPECT_EQ(o.material.ambient, Color(0.5f, 0.25f, 1.0f, 1.0f));
  EXPECT_EQ(o.material.emission, Color(0.1f, 0.2f, 0.3f, 1.0f));
  EXPECT_EQ(o.material.specular, Color(0, 0, 0, 1));
  const ShadedMesh s = shade_geometry(o);
  EXPECT_EQ(s.source_vertex, (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_EQ(vec3_at(s.normals, 0), glm::vec3(0, 0, 1));  // given, object space
  // The lamp: T(0,0,-1) T(1,0,0) Ry(90) T(0,0,2): (0,0,2) -> (2,0,0) -> (3,0,0) -> (3,0,-1);
  // its -z axis -> Ry(90) -> (-1,0,0).
  ASSERT_EQ(scene.lights.size(), 1u);
  const Light& l = scene.lights[0];
  expect_near(glm::vec3(l.position), glm::vec3(3, 0, -1), 1e-6f, "light position");
  EXPECT_EQ(l.position.w, 1.0f);
  expect_near(l.spot_direction, glm::vec3(-1, 0, 0), 1e-6f, "spot direction");
  EXPECT_EQ(l.diffuse, Color(3.0f, 1.5f, 0.75f, 1.0f));  // colour * intensity
  EXPECT_EQ(l.specular, l.diffuse);
  EXPECT_EQ(l.ambient, Color(0, 0, 0, 1));
  EXPECT_EQ(l.attenuation.constant, 0.0f);  // inverse square
  EXPECT_EQ(l.attenuation.linear, 0.0f);
  EXPECT_EQ(l.attenuation.quadratic, 1.0f);
  EXPECT_NEAR(l.spot_cutoff, 0.5 * 180 / std::numbers::pi, 1e-4);  // 28.6479 degrees
  // cos(0.25) = 0.9689124, cos(0.5) = 0.8775826, mean 0.9232475: e = ln 0.5 / ln 0.9232475
  // = -0.6931472 / -0.0798571 = 8.679753.
  EXPECT_NEAR(l.spot_exponent, 8.679753f, 2e-5f);
  // In eye space (camera at (0,0,5) looking down -z: view = T(0,0,-5)): (3,0,-6), (-1,0,0).
  const LightingContext ctx =
      prepare_lighting(scene.lighting, scene.lights, view_matrix(scene.camera));
  expect_near(ctx.lights[0].position, glm::vec3(3, 0, -6), 1e-5f, "eye position");
  expect_near(ctx.lights[0].spot_direction, glm::vec3(-1, 0, 0), 1e-6f, "eye spot direction");
}

TEST(GltfFile, NodeHierarchyMaterialAndSpotLight) {
  const std::string bin = gltf_buffer();
  const json extra = {{"transform", {{"translate", {0, 0, -1}}}}};
  const json gltf = gltf_json("data:application/octet-stream;base64," + api::base64_encode(bin));
  expect_gltf_scene(prepared(file_scene({{"format", "gltf"}, {"data", gltf.dump()}}, extra)));
  const std::string g = glb(gltf_json(""), bin);
  expect_gltf_scene(
      prepared(file_scene({{"format", "glb"}, {"data", api::base64_encode(g)}}, extra)));
  expect_gltf_scene(
      prepared(file_scene({{"format", "glb"}, {"part", "m.glb"}}, extra), {{"m.glb", g}}));
}

TEST(GltfFile, BadInputIsAClearError) {
  const std::string bin = gltf_buffer();
  const std::string uri = "data:application/octet-stream;base64," + api::base64_encode(bin);
  const auto error = [](const std::string& format, const std::string& bytes) {
    return refused(file_scene({{"format", format}, {"part", "g"}}), {{"g", bytes}});
  };
  // An accessor of 7 positions (84 bytes) in a 72-byte buffer view.
  auto e = error("gltf", gltf_json(uri, 7).dump());
  EXPECT_EQ(e.status, 422);
  EXPECT_EQ(e.path, "/objects/0/file/part");
  EXPECT_EQ(e.message,
            "part \"g\": mesh \"triangle\" primitive 0 POSITION (accessor 0) (7 elements of 12 "
            "bytes from byte 0, stride 12) runs past its buffer view of 72 bytes");
  // A buffer view past its buffer.
  json j = gltf_json(uri);
  j["bufferViews"][1]["byteLength"] = 10;
  e = error("gltf", j.dump());
  EXPECT_NE(e.message.find("buffer view 1 (bytes 72 + 10) runs past its buffer of 80 bytes"),
            std::string::npos)
      << e.message;
  // Wrong magic, truncated GLB, an external buffer, an index out of range.
  std::string g = glb(gltf_json(""), bin);
  g[0] = 'x';
  e = error("glb", g);
  EXPECT_EQ(e.status, 422);
  EXPECT_NE(e.message.find("magic"), std::string::npos) << e.message;
  g = glb(gltf_json(""), bin);
  e = error("glb", g.substr(0, g.size() - 10));
  EXPECT_EQ(e.status, 422) << e.message;
  e = error("gltf", gltf_json("/etc/hostname").dump());
  EXPECT_EQ(e.status, 422);
  EXPECT_EQ(e.path, "/objects/0/file");
  EXPECT_EQ(e.message,
            "buffer 0's uri \"/etc/hostname\": an absolute path is not a part of the request");
  std::string bad = bin;
  bad[76] = 9;  // third index = 9
  e = error("glb", glb(gltf_json(""), bad));
  EXPECT_EQ(e.message,
            "part \"g\": mesh \"triangle\" primitive 0 index 2 is 9, but POSITION has 3 vertices");
  e = error("gltf", "{\"asset\": ");
  EXPECT_EQ(e.status, 422);
}

// Found by fuzz/gltf_fuzz (fuzz/regressions/): a primitive whose indices make no triangle kept its
// vertices without indices, which read as a triangle list of them: triangles no limit counted,
// and, with the object's own smoothing_groups (one per file triangle: none), a read past them.
TEST(GltfFile, APrimitiveWithoutTrianglesIsSkipped) {
  const std::string uri =
      "data:application/octet-stream;base64," + api::base64_encode(gltf_buffer());
  json j = gltf_json(uri);
  j["accessors"][2]["count"] = 0;
  for (const json& normals :
       {json{{"mode", "auto"}}, json{{"mode", "smooth"}, {"smoothing_groups", json::array()}}}) {
    const Scene scene =
        prepared(file_scene({{"format", "gltf"}, {"data", j.dump()}}, {{"normals", normals}}));
    ASSERT_EQ(scene.objects.size(), 1u);  // the empty object that keeps the file's place
    const auto& file = std::get<FileGeometry>(scene.objects[0].geometry);
    ASSERT_TRUE(file.loaded);
    EXPECT_EQ(file.loaded->mesh.vertex_count(), 0u);
    EXPECT_EQ(file.loaded->mesh.triangle_count(), 0u);
    EXPECT_EQ(scene.lights.size(), 1u);  // the file's spot light
  }
}

// ---------------------------------------------------------------------------------------------
// What loading checks across the scene

TEST(ModelFiles, LimitsCountTheLoadedGeometryWithTheRest) {
  // An inline mesh of 2 triangles and the 12-triangle cube: 14 in all.
  const json mesh = {{"positions", {0, 0, 0, 1, 0, 0, 0, 1, 0}}, {"indices", {0, 1, 2, 0, 2, 1}}};
  const std::string body =
      json{{"objects", {{{"mesh", mesh}}, {{"file", {{"format", "obj"}, {"data", kCubeObj}}}}}}}
          .dump();
  api::Limits limits;
  limits.max_triangles = 14;
  EXPECT_EQ(prepared(body, {}, limits).objects.size(), 2u);
  limits.max_triangles = 13;
  auto e = refused(body, {}, limits);
  EXPECT_EQ(e.status, 413);
  EXPECT_EQ(e.path, "/objects/1/file/data");
  // glTF lights count against max_lights with the scene's own.
  const std::string bin = gltf_buffer();
  const json gltf = gltf_json("data:application/octet-stream;base64," + api::base64_encode(bin));
  json scene = json::parse(file_scene({{"format", "gltf"}, {"data", gltf.dump()}}));
  scene["lights"] = json::array({json::object()});
  limits = api::Limits{};
  limits.max_lights = 2;
  EXPECT_EQ(prepared(scene.dump(), {}, limits).lights.size(), 2u);
  limits.max_lights = 1;
  e = refused(scene.dump(), {}, limits);
  EXPECT_EQ(e.status, 413);
  EXPECT_EQ(e.path, "/objects/0/file/data");
}

TEST(ModelFiles, GivenNormalsNeedTheFilesNormals) {
  const char* ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  auto e =
      refused(file_scene({{"format", "ply"}, {"data", ply}}, {{"normals", {{"mode", "given"}}}}));
  EXPECT_EQ(e.status, 422);
  EXPECT_EQ(e.path, "/objects/0/normals/mode");
  EXPECT_EQ(e.message, "mode 'given' needs the file's normals, and inline data has none");
  // Without normals, auto is smooth for PLY: (0,0,1) at every vertex, the file's vertices kept.
  const ShadedMesh s =
      shade_geometry(prepared(file_scene({{"format", "ply"}, {"data", ply}})).objects[0]);
  EXPECT_EQ(s.source_vertex, (std::vector<uint32_t>{0, 1, 2}));
  for (size_t v = 0; v < 3; ++v) EXPECT_EQ(vec3_at(s.normals, v), glm::vec3(0, 0, 1));
}

TEST(ModelFiles, FacesWithoutAMaterialAreTheDefaultPiece) {
  std::string obj = kTwoMaterialObj;
  obj.replace(obj.find("usemtl red\n"), 11, "");
  const Scene scene =
      prepared(file_scene({{"format", "obj"}, {"data", obj}, {"mtl", kTwoMaterialMtl}},
                          {{"material", {{"diffuse", {0.3, 0.4, 0.5}}}}}));
  ASSERT_EQ(scene.objects.size(), 2u);
  EXPECT_EQ(scene.objects[0].name, "model/default");
  EXPECT_EQ(scene.objects[0].material.diffuse, Color(0.3f, 0.4f, 0.5f, 1.0f));  // the object's
  EXPECT_EQ(scene.objects[1].name, "model/blue");
  EXPECT_EQ(scene.objects[1].material.diffuse, Color(0.1f, 0.1f, 0.9f, 1.0f));  // the file's
}

// ---------------------------------------------------------------------------------------------
// Every truncation of every binary file is an error, never a crash; text prefixes may be valid
// files, and must load or be refused, never crash.

TEST(ModelFiles, EveryTruncationIsRefusedOrLoaded) {
  const std::string bin = gltf_buffer();
  const std::vector<std::pair<std::string, std::string>> binaries = {
      {"ply", binary_ply(false)},
      {"ply", binary_ply(true)},
      {"stl", binary_stl()},
      {"glb", glb(gltf_json(""), bin)}};
  for (const auto& [format, bytes] : binaries) {
    for (size_t n = 0; n < bytes.size(); ++n) {
      auto result = api::prepare_scene(file_scene({{"format", format}, {"part", "f"}}),
                                       {{"f", bytes.substr(0, n)}}, api::Limits{});
      const auto* e = std::get_if<api::ApiError>(&result);
      ASSERT_NE(e, nullptr) << format << " cut to " << n << " bytes was accepted";
      EXPECT_EQ(e->status, 422) << format << " cut to " << n << ": " << e->message;
      EXPECT_EQ(e->path, "/objects/0/file/part");
    }
  }
  const std::string gltf =
      gltf_json("data:application/octet-stream;base64," + api::base64_encode(bin)).dump();
  const std::vector<std::pair<std::string, std::string>> texts = {
      {"obj", kCubeObj}, {"ply", kPlyAscii}, {"stl", kStlAscii}, {"gltf", gltf}};
  for (const auto& [format, text] : texts) {
    for (size_t n = 0; n < text.size(); ++n) {
      auto result = api::prepare_scene(file_scene({{"format", format}, {"part", "f"}}),
                                       {{"f", text.substr(0, n)}}, api::Limits{});
      if (auto* scene = std::get_if<Scene>(&result)) {
        for (const Object& o : scene->objects) shade_geometry(o);
      } else {
        EXPECT_EQ(std::get<api::ApiError>(result).status, 422) << format << " cut to " << n;
      }
    }
  }
}

// A .gltf whose buffer is a separate file ("glTF separate"): its relative URI names a part.
TEST(GltfFile, ABufferUriNamesAPartOfTheRequest) {
  const std::string bin = gltf_buffer();
  const json extra = {{"transform", {{"translate", {0, 0, -1}}}}};
  const std::string scene = file_scene({{"format", "gltf"}, {"part", "m.gltf"}}, extra);
  // The part named exactly the URI; a percent-encoded one is decoded (RFC 3986), '+' is a '+'.
  expect_gltf_scene(
      prepared(scene, {{"m.gltf", gltf_json("model.bin").dump()}, {"model.bin", bin}}));
  expect_gltf_scene(
      prepared(scene, {{"m.gltf", gltf_json("my%20model+1.bin").dump()}, {"my model+1.bin", bin}}));
  expect_gltf_scene(
      prepared(scene, {{"m.gltf", gltf_json("bin/model.bin").dump()}, {"bin/model.bin", bin}}));
  // Inline glTF text, the buffer a part; and a GLB whose second buffer is a part.
  expect_gltf_scene(
      prepared(file_scene({{"format", "gltf"}, {"data", gltf_json("model.bin").dump()}}, extra),
               {{"model.bin", bin}}));
  // A URI naming no part: 422 at the file object, with the URI and the parts there are.
  auto e = refused(scene, {{"m.gltf", gltf_json("model.bin").dump()}, {"other.bin", bin}});
  EXPECT_EQ(e.status, 422);
  EXPECT_EQ(e.path, "/objects/0/file");
  EXPECT_EQ(e.message,
            "buffer 0's uri \"model.bin\" names no multipart part (the request's parts are "
            "\"m.gltf\", \"other.bin\"; a relative URI names a part of the request, never a "
            "file)");
  // Plain JSON (no parts at all): the same error.
  e = refused(file_scene({{"format", "gltf"}, {"data", gltf_json("model.bin").dump()}}));
  EXPECT_EQ(e.path, "/objects/0/file");
  EXPECT_NE(e.message.find("names no multipart part"), std::string::npos) << e.message;
  // Path tricks are refused before any lookup, even when a part has the name.
  for (const std::string uri :
       {"../model.bin", "a/../model.bin", "./model.bin", "%2E%2E/model.bin", "a/%2e%2E",
        "/model.bin", "//host/model.bin", "file:///etc/passwd", "http://x/model.bin", "model.bin?x",
        "model.bin#y", "a\\model.bin", "model%00.bin", "model%zz.bin", "model%2"}) {
    e = refused(scene, {{"m.gltf", gltf_json(uri).dump()}, {uri, bin}, {"model.bin", bin}});
    EXPECT_EQ(e.status, 422) << uri;
    EXPECT_EQ(e.path, "/objects/0/file") << uri;
    EXPECT_EQ(e.message.rfind("buffer 0's uri \"" + uri + "\": ", 0), 0u) << e.message;
  }
  // A part of the wrong size is tinygltf's error, at the part.
  e = refused(scene, {{"m.gltf", gltf_json("model.bin").dump()}, {"model.bin", bin + "x"}});
  EXPECT_EQ(e.path, "/objects/0/file/part");
  EXPECT_NE(e.message.find("size mismatch"), std::string::npos) << e.message;
  // data: URIs still work; an image URI naming no part is no error (images are never read).
  json j = gltf_json("data:application/octet-stream;base64," + api::base64_encode(bin));
  j["images"] = {{{"uri", "texture.png"}}, {{"uri", "../../etc/passwd"}}};
  expect_gltf_scene(prepared(file_scene({{"format", "gltf"}, {"data", j.dump()}}, extra)));
}

// MTL illumination models as GL can express them (docs/API.md).
TEST(ObjFile, MtlIllumModelsMapToWhatGlCanExpress) {
  const std::string obj =
      "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
      "usemtl c0\nf 1 2 3\nusemtl c1\nf 1 2 3\nusemtl c2\nf 1 2 3\nusemtl none\nf 1 2 3\n";
  const std::string mtl =
      "newmtl c0\nKa 0.1 0.1 0.1\nKd 0.5 0.25 1\nKs 1 1 1\nKe 0.3 0.3 0.3\nd 0.5\nillum 0\n"
      "newmtl c1\nKa 0.2 0.2 0.2\nKd 0.75 0.75 0.75\nKs 1 1 1\nillum 1\n"
      "newmtl c2\nKd 0.75 0.75 0.75\nKs 0.5 0.5 0.5\nNs 20\nillum 2\n"
      "newmtl none\nKd 0.75 0.75 0.75\nKs 0.5 0.5 0.5\nNs 20\n";
  const Scene scene = prepared(file_scene({{"format", "obj"}, {"data", obj}, {"mtl", mtl}}));
  ASSERT_EQ(scene.objects.size(), 4u);
  // 0: constant colour: Kd as the emission, nothing lit (alpha stays d).
  const Material& m0 = scene.objects[0].material;
  EXPECT_EQ(m0.emission, Color(0.5f, 0.25f, 1.0f, 1.0f));
  EXPECT_EQ(m0.ambient, Color(0, 0, 0, 1));
  EXPECT_EQ(m0.diffuse, Color(0, 0, 0, 0.5f));
  EXPECT_EQ(m0.specular, Color(0, 0, 0, 1));
  // 1: no highlight, whatever Ks says.
  const Material& m1 = scene.objects[1].material;
  EXPECT_EQ(m1.ambient, Color(0.2f, 0.2f, 0.2f, 1.0f));
  EXPECT_EQ(m1.diffuse, Color(0.75f, 0.75f, 0.75f, 1.0f));
  EXPECT_EQ(m1.specular, Color(0, 0, 0, 1));
  // 2, and no illum at all: as given.
  for (size_t k : {2u, 3u}) {
    const Material& m = scene.objects[k].material;
    EXPECT_EQ(m.specular, Color(0.5f, 0.5f, 0.5f, 1.0f)) << k;
    EXPECT_EQ(m.shininess, 20.0f) << k;
  }
}

// ---------------------------------------------------------------------------------------------
// The real model: glmark2-data's bunny (tools/install-deps.sh installs it).

const char* kBunny = "/usr/share/glmark2/models/bunny.obj";

std::string read_all(const char* path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The bunny as JSON arrays, read here independently of tinyobjloader: it has only
// "v x y z" and "f a b c" lines.
json bunny_as_arrays(const std::string& text) {
  std::vector<double> positions;
  std::vector<uint32_t> indices;
  std::istringstream in(text);
  std::string tag;
  while (in >> tag) {
    if (tag == "v") {
      double x, y, z;
      in >> x >> y >> z;
      positions.insert(positions.end(), {double(float(x)), double(float(y)), double(float(z))});
    } else if (tag == "f") {
      uint32_t a, b, c;
      in >> a >> b >> c;
      indices.insert(indices.end(), {a - 1, b - 1, c - 1});
    }
  }
  return {{"positions", positions}, {"indices", indices}};
}

json bunny_scene(const json& geometry_key, const json& geometry) {
  return {
      {"camera", {{"position", {0, 0.6, 5.2}}, {"target", {0, 0, 0}}, {"fov_y", 35}}},
      {"image", {{"width", 160}, {"height", 140}}},
      {"lighting", {{"local_viewer", true}}},
      {"lights",
       {{{"type", "point"}, {"position", {3, 4, 5}}},
        {{"type", "directional"}, {"direction", {1, 0.2, 0.5}}, {"diffuse", {0.25, 0.3, 0.45}}}}},
      {"objects",
       {{{"name", "bunny"},
         {geometry_key, geometry},
         {"material",
          {{"diffuse", {0.85, 0.82, 0.76}}, {"specular", {0.6, 0.6, 0.6}}, {"shininess", 40}}},
         {"transform", {{"rotate", {20, 0, 1, 0}}}}}}}};
}

TEST(BunnyFile, PerVertexColoursAgreeWithTheSameMeshAsJsonArrays) {
  const std::string text = read_all(kBunny);
  ASSERT_FALSE(text.empty()) << kBunny << " is missing: run tools/install-deps.sh (glmark2-data)";
  const api::FileParts parts = {{"bunny", text}};
  const json file_scene_json = bunny_scene("file", {{"format", "obj"}, {"part", "bunny"}});
  const json array_scene_json = bunny_scene("mesh", bunny_as_arrays(text));
  ASSERT_EQ(array_scene_json["objects"][0]["mesh"]["positions"].size(), 3u * 34835u);
  const api::Answer from_file =
      api::vertex_colors_request(file_scene_json.dump(), parts, api::Limits{});
  const api::Answer from_arrays =
      api::vertex_colors_request(array_scene_json.dump(), api::Limits{});
  ASSERT_TRUE(from_file.ok()) << from_file.body;
  ASSERT_TRUE(from_arrays.ok()) << from_arrays.body;
  const json f = json::parse(from_file.body)["objects"][0];
  const json a = json::parse(from_arrays.body)["objects"][0];
  // Smooth normals over the same triangles: the file's shaded vertices are the v lines that
  // faces use (first use order), the arrays' are the v lines in order.
  const size_t n = f["vertex_count"];
  const json arrays = bunny_as_arrays(text);
  const std::set<uint32_t> used(arrays["indices"].begin(), arrays["indices"].end());
  EXPECT_EQ(n, used.size()) << "vertices the faces use";
  ASSERT_EQ(a["vertex_count"], arrays["positions"].size() / 3);
  const auto& sv = f["source_vertex"];
  ASSERT_EQ(sv.size(), n);
  const auto& fc = f["colors"];
  const auto& ac = a["colors"];
  size_t compared = 0;
  for (size_t k = 0; k < n; ++k) {
    const size_t v = sv[k];
    for (int c = 0; c < 4; ++c) {
      ASSERT_EQ(fc[4 * k + c].get<float>(), ac[4 * v + c].get<float>())
          << "shaded vertex " << k << " (file vertex " << v << ") channel " << c;
    }
    ++compared;
  }
  EXPECT_EQ(compared, n);
  // And the rendered images are the same bytes.
  const api::Answer image_file =
      api::render_request(file_scene_json.dump(), parts, api::Limits{}, ImageFormat::png);
  const api::Answer image_arrays =
      api::render_request(array_scene_json.dump(), api::Limits{}, ImageFormat::png);
  ASSERT_TRUE(image_file.ok()) << image_file.body;
  EXPECT_EQ(image_file.body, image_arrays.body);
}

}  // namespace
}  // namespace lightcast
