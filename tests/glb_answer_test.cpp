// The per-vertex answer as a GLB (vertex_output.format "glb", api/glb_answer.h), read back with
// tinygltf's own loader (Debian's libtinygltf, not lightcast's code) and compared with the JSON
// answer of the same scene (base64-f32, so bit for bit), with matrices built here from the
// transform's parts by hand, and with GLB's header layout as glTF 2.0 section 4.4 states it.
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "api/base64.h"
#include "api/request_cost.h"
#include "api/requests.h"
#include "api/scene_hash.h"
#include "api/scene_parser.h"

namespace lightcast::api {
namespace {

using nlohmann::json;

json with_format(json scene, const char* format) {
  scene["vertex_output"]["format"] = format;
  return scene;
}

Answer glb_answer(const json& scene) {
  return vertex_colors_request(with_format(scene, "glb").dump(), Limits{});
}

json json_answer(json scene) {
  scene["vertex_output"]["encoding"] = "base64-f32";
  const Answer a = vertex_colors_request(scene.dump(), Limits{});
  EXPECT_EQ(a.status, 200) << a.body;
  return json::parse(a.body);
}

tinygltf::Model parse_glb(const std::string& glb) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  const bool ok = loader.LoadBinaryFromMemory(&model, &err, &warn,
                                              reinterpret_cast<const unsigned char*>(glb.data()),
                                              static_cast<unsigned int>(glb.size()));
  EXPECT_TRUE(ok) << err;
  EXPECT_EQ(warn, "");
  return model;
}

template <class T>
std::vector<T> accessor_data(const tinygltf::Model& m, int index, int component_type,
                             int components) {
  const tinygltf::Accessor& a = m.accessors.at(size_t(index));
  EXPECT_EQ(a.componentType, component_type);
  EXPECT_EQ(tinygltf::GetNumComponentsInType(uint32_t(a.type)), components);
  const tinygltf::BufferView& v = m.bufferViews.at(size_t(a.bufferView));
  EXPECT_EQ(v.byteStride, 0u);  // tightly packed
  const auto& bytes = m.buffers.at(size_t(v.buffer)).data;
  const size_t n = a.count * size_t(components);
  EXPECT_LE(v.byteOffset + a.byteOffset + n * sizeof(T), bytes.size());
  std::vector<T> out(n);
  std::memcpy(out.data(), bytes.data() + v.byteOffset + a.byteOffset, n * sizeof(T));
  return out;
}
std::vector<float> floats(const tinygltf::Model& m, int index, int components) {
  return accessor_data<float>(m, index, TINYGLTF_COMPONENT_TYPE_FLOAT, components);
}
std::vector<uint32_t> uints(const tinygltf::Model& m, int index) {
  return accessor_data<uint32_t>(m, index, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, 1);
}

template <class T>
std::vector<T> decoded(const json& text) {
  std::vector<uint8_t> bytes;
  EXPECT_FALSE(base64_decode(text.get<std::string>(), bytes).has_value());
  std::vector<T> out(bytes.size() / sizeof(T));
  std::memcpy(out.data(), bytes.data(), out.size() * sizeof(T));
  return out;
}

glm::mat4 node_matrix(const tinygltf::Node& n) {
  EXPECT_TRUE(n.translation.empty() && n.rotation.empty() && n.scale.empty());
  if (n.matrix.empty()) return glm::mat4(1.0f);
  EXPECT_EQ(n.matrix.size(), 16u);
  glm::mat4 m;
  for (int i = 0; i < 16; ++i) m[i / 4][i % 4] = float(n.matrix[size_t(i)]);
  return m;
}

void expect_matrix_near(const glm::mat4& a, const glm::mat4& b, float tolerance) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      EXPECT_NEAR(a[c][r], b[c][r], tolerance) << "column " << c << " row " << r;
}

bool has_unlit(const tinygltf::Material& m) {
  return m.extensions.count("KHR_materials_unlit") == 1;
}

// A quad with per-vertex colours under a T*R*S transform, a sphere under a 16-number matrix,
// a faceted cone (the vertex set changes): one light in world space, one in eye space.
const char* kScene = R"({
  "camera": {"position": [1, 2, 6], "target": [0, 0.5, 0], "up": [0, 1, 0], "fov_y": 40},
  "image": {"width": 320, "height": 240},
  "lights": [{"type": "point", "position": [2, 3, 4], "specular": [1, 1, 1]},
             {"type": "directional", "direction": [0, 0, -1], "diffuse": [0.3, 0.3, 0.4]}],
  "objects": [
    {"name": "quad", "mesh": {"positions": [0,0,0, 1,0,0, 1,1,0, 0,1,0],
                              "indices": [0,1,2, 0,2,3],
                              "colors": [1,0,0, 0,1,0, 0,0,1, 1,1,0]},
     "color_material": "ambient_and_diffuse",
     "material": {"specular": [0.5, 0.5, 0.5], "shininess": 30},
     "transform": {"translate": [1, 2, 3], "rotate": [90, 0, 0, 1], "scale": [2, 3, 4]}},
    {"name": "ball", "primitive": {"type": "sphere", "radius": 0.5, "segments": 12, "rings": 6},
     "transform": [1,0,0,0, 0,1,0,0, 0,0,1,0, -1,0.5,0,1]},
    {"name": "cone", "primitive": {"type": "cone", "segments": 8}, "normals": {"mode": "faceted"}}
  ]})";

TEST(GlbAnswer, HeaderAndChunksAreAsGlbStatesThem) {
  const Answer a = glb_answer(json::parse(kScene));
  ASSERT_EQ(a.status, 200) << a.body;
  EXPECT_EQ(a.content_type, "model/gltf-binary");
  const std::string& b = a.body;
  ASSERT_GE(b.size(), 28u);
  const auto u32 = [&](size_t at) {
    uint32_t v;
    std::memcpy(&v, b.data() + at, 4);
    return v;
  };
  EXPECT_EQ(b.substr(0, 4), "glTF");
  EXPECT_EQ(u32(4), 2u);
  EXPECT_EQ(u32(8), b.size());
  const uint32_t json_length = u32(12);
  EXPECT_EQ(b.substr(16, 4), "JSON");
  EXPECT_EQ(json_length % 4, 0u);
  const std::string text = b.substr(20, json_length);
  EXPECT_TRUE(json::accept(text));  // padded with spaces, which JSON allows
  const size_t bin = 20 + json_length;
  ASSERT_LE(bin + 8, b.size());
  EXPECT_EQ(b.substr(bin + 4, 4), std::string("BIN\0", 4));
  EXPECT_EQ(u32(bin) % 4, 0u);
  EXPECT_EQ(bin + 8 + u32(bin), b.size());
  EXPECT_EQ(json::parse(text)["buffers"][0]["byteLength"], u32(bin));
}

TEST(GlbAnswer, MeshesHoldTheJsonAnswersColoursGeometryAndNames) {
  const json scene = json::parse(kScene);
  const json expected = json_answer(scene);
  const Answer a = glb_answer(scene);
  ASSERT_EQ(a.status, 200) << a.body;
  const tinygltf::Model m = parse_glb(a.body);
  EXPECT_EQ(m.asset.version, "2.0");
  ASSERT_EQ(m.extensionsUsed, std::vector<std::string>{"KHR_materials_unlit"});
  EXPECT_TRUE(m.extensionsRequired.empty());  // viewers without it still show the colours
  ASSERT_EQ(m.scenes.size(), 1u);
  ASSERT_EQ(m.nodes.size(), 4u);  // three objects and the camera
  ASSERT_EQ(m.meshes.size(), 3u);
  const auto& objects = expected["objects"];
  for (size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(objects[i]["name"].get<std::string>());
    const tinygltf::Node& node = m.nodes[i];
    EXPECT_EQ(node.name, objects[i]["name"].get<std::string>());
    EXPECT_EQ(m.scenes[0].nodes[i], int(i));
    ASSERT_EQ(node.mesh, int(i));
    const tinygltf::Mesh& mesh = m.meshes[i];
    EXPECT_EQ(mesh.name, objects[i]["name"].get<std::string>());
    ASSERT_EQ(mesh.primitives.size(), 1u);
    const tinygltf::Primitive& p = mesh.primitives[0];
    EXPECT_EQ(p.mode, TINYGLTF_MODE_TRIANGLES);
    const size_t n = objects[i]["vertex_count"];
    const auto colors = floats(m, p.attributes.at("COLOR_0"), 4);
    ASSERT_EQ(colors.size(), 4 * n);
    EXPECT_EQ(colors, decoded<float>(objects[i]["colors"]));
    const auto positions = floats(m, p.attributes.at("POSITION"), 3);
    const auto indices = uints(m, p.indices);
    if (objects[i].contains("positions")) {
      EXPECT_EQ(positions, decoded<float>(objects[i]["positions"]));
      EXPECT_EQ(indices, decoded<uint32_t>(objects[i]["indices"]));
    } else {  // the quad's own vertices
      EXPECT_EQ(positions, (std::vector<float>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}));
      EXPECT_EQ(indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
    }
    // min and max as glTF requires them: of the data, per component.
    const tinygltf::Accessor& pa = m.accessors[size_t(p.attributes.at("POSITION"))];
    ASSERT_EQ(pa.minValues.size(), 3u);
    ASSERT_EQ(pa.maxValues.size(), 3u);
    for (int c = 0; c < 3; ++c) {
      float lo = INFINITY, hi = -INFINITY;
      for (size_t k = 0; k < n; ++k)
        lo = std::min(lo, positions[3 * k + c]), hi = std::max(hi, positions[3 * k + c]);
      EXPECT_EQ(pa.minValues[size_t(c)], double(lo));
      EXPECT_EQ(pa.maxValues[size_t(c)], double(hi));
    }
    // Unit normals in object space: carried to eye space by the inverse transpose of
    // view * model, they are the JSON answer's eye-space normals.
    const auto normals = floats(m, p.attributes.at("NORMAL"), 3);
    ASSERT_EQ(normals.size(), 3 * n);
    const glm::mat4 view =
        glm::lookAt(glm::vec3(1, 2, 6), glm::vec3(0, 0.5f, 0), glm::vec3(0, 1, 0));
    const glm::mat3 to_eye = glm::transpose(glm::inverse(glm::mat3(view * node_matrix(node))));
    const auto eye = objects[i].contains("normals") ? decoded<float>(objects[i]["normals"])
                                                    : std::vector<float>{};
    for (size_t k = 0; k < n; ++k) {
      const glm::vec3 v(normals[3 * k], normals[3 * k + 1], normals[3 * k + 2]);
      EXPECT_NEAR(glm::length(v), 1.0f, 1e-6f);
      if (eye.empty()) continue;
      const glm::vec3 e = glm::normalize(to_eye * v);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(e[c], eye[3 * k + size_t(c)], 2e-5f);
    }
    // Unlit, double-sided (nothing is culled), named for the object.
    ASSERT_GE(p.material, 0);
    const tinygltf::Material& mat = m.materials[size_t(p.material)];
    EXPECT_TRUE(has_unlit(mat));
    EXPECT_TRUE(mat.doubleSided);
    EXPECT_EQ(mat.name, objects[i]["name"].get<std::string>());
    EXPECT_EQ(mat.alphaMode, "OPAQUE");
  }
}

TEST(GlbAnswer, NodesCarryTheModelMatricesAndTheCamera) {
  const tinygltf::Model m = parse_glb(glb_answer(json::parse(kScene)).body);
  ASSERT_EQ(m.nodes.size(), 4u);
  // T * R * S by hand: rotate 90 degrees about z maps x to y and y to -x.
  const glm::mat4 quad(glm::vec4(0, 2, 0, 0), glm::vec4(-3, 0, 0, 0), glm::vec4(0, 0, 4, 0),
                       glm::vec4(1, 2, 3, 1));
  expect_matrix_near(node_matrix(m.nodes[0]), quad, 1e-6f);
  EXPECT_EQ(node_matrix(m.nodes[1]), glm::mat4(glm::vec4(1, 0, 0, 0), glm::vec4(0, 1, 0, 0),
                                               glm::vec4(0, 0, 1, 0), glm::vec4(-1, 0.5f, 0, 1)));
  EXPECT_TRUE(m.nodes[2].matrix.empty());  // identity: not written (the Validator's advice)
  // The camera: where gluLookAt puts the eye, looking down its -z at the target.
  const tinygltf::Node& cam = m.nodes[3];
  ASSERT_EQ(cam.camera, 0);
  EXPECT_EQ(m.scenes[0].nodes.back(), 3);
  const glm::mat4 world = node_matrix(cam);
  const glm::vec3 eye(1, 2, 6), forward = glm::normalize(glm::vec3(0, 0.5f, 0) - eye);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(world[3][c], eye[c], 1e-5f);
    EXPECT_NEAR(-world[2][c], forward[c], 1e-5f);
  }
  ASSERT_EQ(m.cameras.size(), 1u);
  EXPECT_EQ(m.cameras[0].type, "perspective");
  EXPECT_NEAR(m.cameras[0].perspective.yfov, 40.0 * M_PI / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.cameras[0].perspective.aspectRatio, 320.0 / 240.0);
  EXPECT_NEAR(m.cameras[0].perspective.znear, 0.1, 1e-7);
  EXPECT_NEAR(m.cameras[0].perspective.zfar, 1000.0, 1e-4);
}

TEST(GlbAnswer, SkewedMatricesAreBakedIntoTheVertices) {
  // A shear is no glTF node transform (TRS only): the vertices are in world space instead.
  json scene = json::parse(R"({"objects": [{"name": "sheared",
    "mesh": {"positions": [0,0,0, 1,0,0, 0,1,0], "normals": [0,0,1, 0,0,1, 0,0,1]},
    "transform": [1,0,0,0, 0.5,1,0,0, 0,0,1,0, 0,0,2,1]}]})");
  const tinygltf::Model m = parse_glb(glb_answer(scene).body);
  ASSERT_EQ(m.nodes.size(), 2u);
  EXPECT_TRUE(m.nodes[0].matrix.empty());
  const auto& p = m.meshes.at(0).primitives.at(0);
  EXPECT_EQ(floats(m, p.attributes.at("POSITION"), 3),
            (std::vector<float>{0, 0, 2, 1, 0, 2, 0.5f, 1, 2}));
  // The normal matrix (inverse transpose) keeps z up for a shear in the xy plane.
  const auto n = floats(m, p.attributes.at("NORMAL"), 3);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(n[3 * k], 0.0f, 1e-7f);
    EXPECT_NEAR(n[3 * k + 1], 0.0f, 1e-7f);
    EXPECT_NEAR(n[3 * k + 2], 1.0f, 1e-7f);
  }
}

// The same triangles with the other winding.
std::vector<uint32_t> reversed(std::vector<uint32_t> t) {
  for (size_t k = 0; k + 2 < t.size(); k += 3) std::swap(t[k + 1], t[k + 2]);
  return t;
}

TEST(GlbAnswer, TwoSidedLightingMakesABackPrimitiveWithTheBackColours) {
  json scene = json::parse(R"({"lighting": {"two_side": true},
    "lights": [{"type": "point", "position": [0, 0, 3]}],
    "objects": [{"name": "both", "mesh": {"positions": [0,0,0, 1,0,0, 0,1,0]},
                 "material": {"diffuse": [0.9, 0.2, 0.1]}, "back_material": {"diffuse": [0.1, 0.3, 0.9]}},
                {"name": "front only", "mesh": {"positions": [0,0,0, 1,0,0, 0,1,0]}, "cull": "back"},
                {"name": "back only", "mesh": {"positions": [0,0,0, 1,0,0, 0,1,0]}, "cull": "front"}]})");
  const json expected = json_answer(scene);
  const tinygltf::Model m = parse_glb(glb_answer(scene).body);
  ASSERT_EQ(m.meshes.size(), 3u);
  const std::vector<uint32_t> ccw = {0, 1, 2};
  // Both sides: the front triangles with the colours, the reversed ones with the back colours
  // and negated normals, each single-sided so that only the side facing the viewer shows.
  const auto& both = m.meshes[0].primitives;
  ASSERT_EQ(both.size(), 2u);
  const auto& objects = expected["objects"];
  EXPECT_EQ(uints(m, both[0].indices), ccw);
  EXPECT_EQ(floats(m, both[0].attributes.at("COLOR_0"), 4), decoded<float>(objects[0]["colors"]));
  EXPECT_EQ(uints(m, both[1].indices), reversed(ccw));
  EXPECT_EQ(floats(m, both[1].attributes.at("COLOR_0"), 4),
            decoded<float>(objects[0]["back_colors"]));
  EXPECT_EQ(both[0].attributes.at("POSITION"), both[1].attributes.at("POSITION"));
  const auto front_n = floats(m, both[0].attributes.at("NORMAL"), 3);
  const auto back_n = floats(m, both[1].attributes.at("NORMAL"), 3);
  for (size_t k = 0; k < front_n.size(); ++k) EXPECT_EQ(back_n[k], -front_n[k]);
  for (const auto& p : both) EXPECT_FALSE(m.materials[size_t(p.material)].doubleSided);
  EXPECT_TRUE(has_unlit(m.materials[size_t(both[1].material)]));
  EXPECT_EQ(m.materials[size_t(both[1].material)].name, "both (back)");
  // The back colours differ from the front ones (the test would not see a swap otherwise).
  EXPECT_NE(decoded<float>(objects[0]["colors"]), decoded<float>(objects[0]["back_colors"]));

  const auto& front_only = m.meshes[1].primitives;
  ASSERT_EQ(front_only.size(), 1u);
  EXPECT_EQ(uints(m, front_only[0].indices), ccw);
  EXPECT_EQ(floats(m, front_only[0].attributes.at("COLOR_0"), 4),
            decoded<float>(objects[1]["colors"]));
  const auto& back_only = m.meshes[2].primitives;
  ASSERT_EQ(back_only.size(), 1u);
  EXPECT_EQ(uints(m, back_only[0].indices), reversed(ccw));
  EXPECT_EQ(floats(m, back_only[0].attributes.at("COLOR_0"), 4),
            decoded<float>(objects[2]["back_colors"]));
}

TEST(GlbAnswer, ClockwiseFrontFacesAndCullingSetTheWinding) {
  json scene = json::parse(R"({"objects": [
    {"name": "cw", "mesh": {"positions": [0,0,0, 1,0,0, 0,1,0]}, "front_face": "cw", "cull": "back"},
    {"name": "cull front", "mesh": {"positions": [0,0,0, 1,0,0, 0,1,0]}, "cull": "front"},
    {"name": "cw both", "mesh": {"positions": [0,0,0, 1,0,0, 0,1,0]}, "front_face": "cw"}]})");
  const json expected = json_answer(scene);
  const tinygltf::Model m = parse_glb(glb_answer(scene).body);
  ASSERT_EQ(m.meshes.size(), 3u);
  // glTF's fronts are counter-clockwise: GL's clockwise fronts are written reversed.
  const auto& cw = m.meshes[0].primitives.at(0);
  EXPECT_EQ(uints(m, cw.indices), (std::vector<uint32_t>{0, 2, 1}));
  EXPECT_FALSE(m.materials[size_t(cw.material)].doubleSided);
  // Front faces culled: only the backs show, lit as GL lights them without two_side (with the
  // front material and colours).
  const auto& back = m.meshes[1].primitives.at(0);
  EXPECT_EQ(uints(m, back.indices), (std::vector<uint32_t>{0, 2, 1}));
  EXPECT_FALSE(m.materials[size_t(back.material)].doubleSided);
  EXPECT_EQ(floats(m, back.attributes.at("COLOR_0"), 4),
            decoded<float>(expected["objects"][1]["colors"]));
  const auto& both = m.meshes[2].primitives.at(0);
  EXPECT_TRUE(m.materials[size_t(both.material)].doubleSided);
}

TEST(GlbAnswer, FilePiecesAreNodesOfTheirOwn) {
  const std::string obj =
      "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nusemtl red\nf 1 2 3\nusemtl blue\nf 2 4 "
      "3\n";
  const std::string mtl = "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n";
  json scene = {{"objects",
                 {{{"name", "model"},
                   {"file", {{"format", "obj"}, {"data", obj}, {"mtl", mtl}}},
                   {"transform", {{"translate", {0, 0, -1}}}}}}}};
  const json expected = json_answer(scene);
  const tinygltf::Model m = parse_glb(glb_answer(scene).body);
  ASSERT_EQ(expected["objects"].size(), 2u);
  ASSERT_EQ(m.meshes.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(m.nodes[i].name, expected["objects"][i]["name"].get<std::string>());
    EXPECT_EQ(node_matrix(m.nodes[i]), glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, -1)));
    const auto& p = m.meshes[i].primitives.at(0);
    EXPECT_EQ(floats(m, p.attributes.at("COLOR_0"), 4),
              decoded<float>(expected["objects"][i]["colors"]));
  }
  EXPECT_EQ(m.nodes[0].name, "model/red");
  EXPECT_EQ(m.nodes[1].name, "model/blue");
}

TEST(GlbAnswer, ObjectsWithoutTrianglesHaveNoNode) {
  json scene =
      json::parse(R"({"camera": {"projection_matrix": [1,0,0,0, 0,1,0,0, 0,0,-1,-1, 0,0,-0.2,0]},
    "objects": [{"name": "a", "primitive": {"type": "box"}}, {"name": "empty", "mesh": {"positions": []}},
                {"name": "b", "primitive": {"type": "box"}}]})");
  const tinygltf::Model m = parse_glb(glb_answer(scene).body);
  ASSERT_EQ(m.nodes.size(), 2u);  // a projection matrix is no glTF camera: none
  EXPECT_EQ(m.nodes[0].name, "a");
  EXPECT_EQ(m.nodes[1].name, "b");
  EXPECT_EQ(m.nodes[1].mesh, 1);
  EXPECT_EQ(m.scenes.at(0).nodes, (std::vector<int>{0, 1}));
  EXPECT_TRUE(m.cameras.empty());
  // Nothing at all to show: a valid glTF of one empty scene, no buffer.
  const tinygltf::Model none = parse_glb(glb_answer(json::parse(R"({"objects": []})")).body);
  EXPECT_EQ(none.meshes.size(), 0u);
  EXPECT_EQ(none.buffers.size(), 0u);
  EXPECT_EQ(none.nodes.size(), 1u);  // the camera
  EXPECT_TRUE(none.extensionsUsed.empty());
}

TEST(GlbAnswer, ColoursAreClampedAndDefaultNamesKept) {
  // A huge emission saturates every channel: the JSON answer's colours are clamped already,
  // and the GLB's are the same numbers. An object without a name has its default one.
  json scene = json::parse(R"({"objects": [{"mesh": {"positions": [0,0,0, 1,0,0, 0,1,0]},
    "material": {"emission": [50, -5, 0.5]}}]})");
  const json expected = json_answer(scene);
  std::string body = with_format(scene, "glb").dump();
  const std::string glb = vertex_colors_request(body, Limits{}).body;
  const tinygltf::Model m = parse_glb(glb);
  const auto colors = floats(m, m.meshes.at(0).primitives.at(0).attributes.at("COLOR_0"), 4);
  EXPECT_EQ(colors, decoded<float>(expected["objects"][0]["colors"]));
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(colors[4 * k], 1.0f);
    EXPECT_EQ(colors[4 * k + 1], 0.0f);
  }
  EXPECT_EQ(m.nodes.at(0).name, "object0");
}

TEST(GlbAnswer, VertexOutputFormatIsParsedDumpedAndHashed) {
  const Answer bad = vertex_colors_request(
      R"({"vertex_output": {"format": "gltf"}, "objects": [{"primitive": {"type": "box"}}]})",
      Limits{});
  EXPECT_EQ(bad.status, 422);
  EXPECT_EQ(bad.error.path, "/vertex_output/format");
  const Answer v = validate_request(R"({"objects": [{"primitive": {"type": "box"}}]})", Limits{});
  EXPECT_EQ(json::parse(v.body)["scene"]["vertex_output"]["format"], "json");
  const Answer g = validate_request(
      R"({"vertex_output": {"format": "glb"}, "objects": [{"primitive": {"type": "box"}}]})",
      Limits{});
  EXPECT_EQ(json::parse(g.body)["scene"]["vertex_output"]["format"], "glb");
  // The format changes the answer: the scene's hash (ETags, caches) tells them apart.
  const auto hash_of = [](const char* text) {
    auto parsed = parse_request(RequestBody{text}, Limits{});
    return scene_hash(std::get<Scene>(parsed), "test");
  };
  EXPECT_NE(hash_of(R"({"vertex_output": {"format": "glb"}, "objects": []})"),
            hash_of(R"({"vertex_output": {"format": "json"}, "objects": []})"));
  // JSON remains the answer without a format, whatever the encoding.
  const Answer j = vertex_colors_request(
      R"({"vertex_output": {"encoding": "base64-f32"}, "objects": [{"primitive": {"type": "box"}}]})",
      Limits{});
  EXPECT_EQ(j.content_type, "application/json");
}

TEST(GlbAnswer, RequestBodyFormatIsTheDefaultTheSceneOverrides) {
  const std::string plain = R"({"objects": [{"primitive": {"type": "box"}}]})";
  RequestBody body{plain};
  body.vertex_format = VertexFormat::glb;
  EXPECT_EQ(vertex_colors_request(body, Limits{}).content_type, "model/gltf-binary");
  const std::string given =
      R"({"vertex_output": {"format": "json"}, "objects": [{"primitive": {"type": "box"}}]})";
  RequestBody explicit_json{given};
  explicit_json.vertex_format = VertexFormat::glb;
  EXPECT_EQ(vertex_colors_request(explicit_json, Limits{}).content_type, "application/json");
}

TEST(GlbAnswer, AdmissionBoundsTheAnswer) {
  // The estimate's answer bound holds the real GLB, for small and large objects, with long
  // names, two-sided.
  for (const char* s : {
           kScene,
           R"({"lighting": {"two_side": true}, "objects": [
               {"name": "a very long name for an object that is a torus, repeated a few times",
                "primitive": {"type": "torus", "segments": 200, "rings": 100}},
               {"primitive": {"type": "box"}, "normals": {"mode": "faceted"}}]})",
       }) {
    const json scene = with_format(json::parse(s), "glb");
    auto parsed =
        parse_request(RequestBody{scene.dump(), false, nullptr, Work::vertex_colors}, Limits{});
    ASSERT_TRUE(std::holds_alternative<Scene>(parsed));
    CostInputs in;
    in.work = Work::vertex_colors;
    const RequestCost cost = estimate_request(std::get<Scene>(parsed), in);
    const Answer a = glb_answer(json::parse(s));
    ASSERT_EQ(a.status, 200);
    EXPECT_GE(cost.answer_bytes, a.body.size());
    EXPECT_LE(cost.answer_bytes, 3 * a.body.size() + 64 * 1024);  // and is not far off
  }
}

TEST(GlbAnswer, CliWritesAGlbForTheExtension) {
  const auto dir = std::filesystem::temp_directory_path() / "lightcast_glb_cli";
  std::filesystem::create_directories(dir);
  const auto scene = dir / "scene.json";
  std::ofstream(scene) << kScene;
  const auto out = dir / "lit.glb";
  std::filesystem::remove(out);
  const std::string cmd =
      std::string(LIGHTCAST_CLI) + " vertex-colors " + scene.string() + " -o " + out.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(out, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes, glb_answer(json::parse(kScene)).body);
  // .json (or a scene's explicit format) stays JSON.
  const auto json_out = dir / "lit.json";
  const std::string cmd2 =
      std::string(LIGHTCAST_CLI) + " vertex-colors " + scene.string() + " -o " + json_out.string();
  ASSERT_EQ(std::system(cmd2.c_str()), 0);
  std::ifstream jin(json_out);
  EXPECT_TRUE(json::accept(jin));
}

}  // namespace
}  // namespace lightcast::api
