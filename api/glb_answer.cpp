#include "api/glb_answer.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/camera.h"
#include "core/cancellation.h"
#include "core/normal_matrix.h"
#include "lightcast/version.h"

namespace lightcast::api {
namespace {

// glTF's enums (glTF 2.0, 3.6.2 and 3.6.1).
constexpr int kFloat = 5126, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

// A GLB chunk's type: "JSON" and "BIN\0" as little-endian uint32 (glTF 2.0, 4.4.3).
constexpr uint32_t kGlbMagic = 0x46546C67, kChunkJson = 0x4E4F534A, kChunkBin = 0x004E4942;

bool is_identity(const glm::mat4& m) {
  return m == glm::mat4(1.0f);
}

// Whether `m` is translation x rotation x scale, the only matrices a glTF node may hold (glTF
// 2.0, 3.5.2: no skew, no projection; the Validator's NODE_MATRIX_NON_TRS). The columns of the
// 3x3 must be pairwise orthogonal (to float precision) and none of them zero.
bool is_trs(const glm::mat4& m) {
  if (m[0][3] != 0.0f || m[1][3] != 0.0f || m[2][3] != 0.0f || m[3][3] != 1.0f) return false;
  const glm::vec3 c[3] = {glm::vec3(m[0]), glm::vec3(m[1]), glm::vec3(m[2])};
  float len[3];
  for (int i = 0; i < 3; ++i) {
    len[i] = glm::length(c[i]);
    if (!(len[i] > 0.0f) || !std::isfinite(len[i])) return false;
  }
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j)
      if (std::abs(glm::dot(c[i], c[j])) > 1e-5f * len[i] * len[j]) return false;
  return true;
}

// A rigid transform (rotation and translation, determinant +1): what a camera node may carry.
bool is_rigid(const glm::mat4& m) {
  if (!is_trs(m)) return false;
  for (int i = 0; i < 3; ++i)
    if (std::abs(glm::length(glm::vec3(m[i])) - 1.0f) > 1e-5f) return false;
  return glm::determinant(glm::mat3(m)) > 0.0f;
}

// Numbers as JSON text: a float written as the shortest double that reads back to it, so that
// min/max compare equal to the float32 data whether a reader parses them as float or double.
void number(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}
void number(std::string& out, size_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

// Names from model files can be any bytes: invalid UTF-8 is replaced (U+FFFD), as in the JSON
// answer.
std::string json_string(const std::string& s) {
  return nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

float unit_color(float c) {
  return std::isnan(c) ? 0.0f : std::clamp(c, 0.0f, 1.0f);
}

// One bufferView and its one accessor: a block of the BIN chunk.
enum class Block { positions, normals, back_normals, colors, back_colors, indices, back_indices };

struct Planned {
  Block kind;
  size_t object;
  size_t offset = 0, bytes = 0, count = 0;
  glm::vec3 min{0.0f}, max{0.0f};  // positions
};

// What one object becomes.
struct ObjectPlan {
  bool baked = false;  // the model matrix is applied to the vertices (not TRS)
  glm::mat4 model{1.0f};
  glm::mat3 normals{1.0f};
  int mesh = -1;  // -1: no mesh (no triangles)
  struct Primitive {
    int positions, normals, colors, indices, material;
  };
  std::vector<Primitive> primitives;
};

class GlbWriter {
 public:
  GlbWriter(const Scene& scene, const std::vector<ObjectVertexColors>& objects)
      : scene_(scene), objects_(objects) {}

  std::string write() {
    plan();
    const std::string json = json_text();
    const size_t json_padded = (json.size() + 3) & ~size_t{3};
    const size_t total = 12 + 8 + json_padded + (bin_bytes_ ? 8 + bin_bytes_ : 0);
    // The header's lengths are uint32 (glTF 2.0, 4.4.2): a larger answer cannot be a GLB.
    if (total > std::numeric_limits<uint32_t>::max())
      throw std::length_error("the GLB would be over 4 GiB");
    std::string out;
    out.reserve(total);
    u32(out, kGlbMagic), u32(out, 2), u32(out, uint32_t(total));
    u32(out, uint32_t(json_padded)), u32(out, kChunkJson);
    out += json;
    out.append(json_padded - json.size(), ' ');
    if (bin_bytes_) {
      u32(out, uint32_t(bin_bytes_)), u32(out, kChunkBin);
      for (const Planned& p : blocks_) write_block(out, p);
    }
    return out;
  }

 private:
  static void u32(std::string& out, uint32_t v) {
    char b[4];
    std::memcpy(b, &v, 4);  // little-endian on every target lightcast builds for
    out.append(b, 4);
  }

  int add_block(Block kind, size_t object, size_t count, size_t element_bytes) {
    Planned p{kind, object};
    p.offset = bin_bytes_;
    p.count = count;
    p.bytes = count * element_bytes;  // every element a multiple of 4 bytes: offsets stay aligned
    bin_bytes_ += p.bytes;
    blocks_.push_back(p);
    return int(blocks_.size() - 1);
  }

  void plan() {
    if (objects_.size() != scene_.objects.size())
      throw std::logic_error("vertex_colors_glb: one lit object per scene object");
    plans_.resize(objects_.size());
    CancelPoll poll(256);
    for (size_t i = 0; i < objects_.size(); ++i) {
      const ObjectVertexColors& lit = objects_[i];
      const Object& object = scene_.objects[i];
      ObjectPlan& op = plans_[i];
      op.model = object.model;
      op.baked = !is_trs(object.model);
      if (op.baked) op.normals = normal_matrix(object.model);
      const ShadedMesh& mesh = *lit.mesh;
      const size_t v = mesh.vertex_count(), t = mesh.triangle_count();
      if (v == 0 || t == 0) continue;
      op.mesh = meshes_++;

      // GL's front faces are those of `front_face` winding on screen, glTF's counter-clockwise
      // ones (glTF 2.0, 3.7.2.1; both flip under a mirroring transform): clockwise fronts are
      // written with two indices swapped. Back faces are drawn unless culled; with two_side
      // they have their own colours (and GL lights them with the negated normal), so they
      // become a second primitive of the reversed triangles, both single-sided. Without
      // two_side, front and back share colours and one double-sided primitive shows both.
      const bool two_side = scene_.lighting.two_side;
      const bool front = object.cull != Cull::front, back = object.cull != Cull::back;
      const bool cw = object.front_face == FrontFace::cw;
      const int positions = add_block(Block::positions, i, v, 12);
      bounds(blocks_.back(), mesh, op, poll);
      int normals = -1, colors = -1;
      if (front || !two_side) {
        normals = add_block(Block::normals, i, v, 12);
        colors = add_block(Block::colors, i, v, 16);
      }
      const auto material = [&](bool back_side, bool double_sided) {
        materials_.push_back({i, back_side, double_sided});
        return int(materials_.size() - 1);
      };
      if (!two_side) {
        // One primitive: both sides (double-sided), or the one side not culled.
        const bool reversed = cw != !front;
        const int indices = add_block(reversed ? Block::back_indices : Block::indices, i, t, 12);
        op.primitives.push_back(
            {positions, normals, colors, indices, material(!front, front && back)});
        continue;
      }
      if (front) {
        const int indices = add_block(cw ? Block::back_indices : Block::indices, i, t, 12);
        op.primitives.push_back({positions, normals, colors, indices, material(false, false)});
      }
      if (back) {
        const int back_normals = add_block(Block::back_normals, i, v, 12);
        const int back_colors = add_block(Block::back_colors, i, v, 16);
        const int indices = add_block(cw ? Block::indices : Block::back_indices, i, t, 12);
        op.primitives.push_back(
            {positions, back_normals, back_colors, indices, material(true, false)});
      }
    }
  }

  // The POSITION accessor's min and max (required: glTF 2.0, 3.7.2.1), of what is written.
  void bounds(Planned& p, const ShadedMesh& mesh, const ObjectPlan& op, CancelPoll& poll) {
    glm::vec3 lo(std::numeric_limits<float>::infinity()), hi(-lo);
    for (size_t k = 0; k < mesh.vertex_count(); ++k) {
      poll.tick();
      const glm::vec3 q = position(mesh, op, k);
      lo = glm::min(lo, q), hi = glm::max(hi, q);
    }
    p.min = lo, p.max = hi;
  }

  static glm::vec3 position(const ShadedMesh& mesh, const ObjectPlan& op, size_t k) {
    const glm::vec3 q(mesh.positions[3 * k], mesh.positions[3 * k + 1], mesh.positions[3 * k + 2]);
    return op.baked ? glm::vec3(op.model * glm::vec4(q, 1.0f)) : q;
  }

  void write_block(std::string& out, const Planned& p) const {
    const ObjectVertexColors& lit = objects_[p.object];
    const ShadedMesh& mesh = *lit.mesh;
    const ObjectPlan& op = plans_[p.object];
    CancelPoll poll(1024);
    float f[4];
    const auto put = [&](const void* data, size_t n) {
      out.append(static_cast<const char*>(data), n);
    };
    switch (p.kind) {
      case Block::positions:
        if (!op.baked) return put(mesh.positions.data(), p.bytes);
        for (size_t k = 0; k < p.count; ++k) {
          poll.tick();
          const glm::vec3 q = position(mesh, op, k);
          f[0] = q.x, f[1] = q.y, f[2] = q.z;
          put(f, 12);
        }
        return;
      case Block::normals:
      case Block::back_normals: {
        // Unit length as glTF requires (the Validator checks it): renormalized, and (0,0,1)
        // where the shaded mesh has none (a vertex of degenerate faces only).
        const float sign = p.kind == Block::back_normals ? -1.0f : 1.0f;
        for (size_t k = 0; k < p.count; ++k) {
          poll.tick();
          glm::vec3 n(mesh.normals[3 * k], mesh.normals[3 * k + 1], mesh.normals[3 * k + 2]);
          if (op.baked) n = op.normals * n;
          const float len = glm::length(n);
          n = len > 0.0f && std::isfinite(len) ? n / len : glm::vec3(0.0f, 0.0f, 1.0f);
          n *= sign;
          f[0] = n.x, f[1] = n.y, f[2] = n.z;
          put(f, 12);
        }
        return;
      }
      case Block::colors:
      case Block::back_colors: {
        const Buffer<float>& c = p.kind == Block::colors ? lit.colors : lit.back_colors;
        for (size_t k = 0; k < p.count; ++k) {
          poll.tick();
          for (int j = 0; j < 4; ++j) f[j] = unit_color(c[4 * k + j]);
          put(f, 16);
        }
        return;
      }
      case Block::indices:
        return put(mesh.indices.data(), p.bytes);
      case Block::back_indices:
        for (size_t k = 0; k < p.count; ++k) {
          poll.tick();
          const uint32_t tri[3] = {mesh.indices[3 * k], mesh.indices[3 * k + 2],
                                   mesh.indices[3 * k + 1]};
          put(tri, 12);
        }
        return;
    }
  }

  // The glTF camera of the scene's camera, when glTF can say it: a perspective or orthographic
  // projection (not a matrix), a rigid view, near and far as glTF allows them.
  bool camera_json(std::string& cameras, std::string& node) const {
    const Camera& c = scene_.camera;
    if (c.projection == ProjectionKind::matrix) return false;
    const glm::mat4 view = view_matrix(c);
    if (!is_rigid(view)) return false;
    const glm::mat4 world = glm::inverse(view);
    const double aspect = double(scene_.image.width) / double(scene_.image.height);
    std::string s = "{\"name\":\"camera\",\"type\":";
    if (c.projection == ProjectionKind::perspective) {
      if (!(c.near > 0.0f) || !(c.far > c.near)) return false;
      s += "\"perspective\",\"perspective\":{\"aspectRatio\":";
      number(s, aspect);
      s += ",\"yfov\":";
      number(s, double(c.fov_y) * 3.14159265358979323846 / 180.0);
    } else {
      if (!(c.near >= 0.0f) || !(c.far > c.near)) return false;
      s += "\"orthographic\",\"orthographic\":{\"xmag\":";
      number(s, double(c.height) / 2.0 * aspect);
      s += ",\"ymag\":";
      number(s, double(c.height) / 2.0);
    }
    s += ",\"znear\":";
    number(s, double(c.near));
    s += ",\"zfar\":";
    number(s, double(c.far));
    s += "}}";
    cameras = s;
    node = "{\"name\":\"camera\",\"camera\":0";
    if (!is_identity(world)) matrix(node, world);
    node += '}';
    return true;
  }

  static void matrix(std::string& s, const glm::mat4& m) {
    s += ",\"matrix\":[";
    for (int col = 0; col < 4; ++col)  // column-major, as glTF and GLM store it
      for (int row = 0; row < 4; ++row) {
        if (col || row) s += ',';
        number(s, double(m[col][row]));
      }
    s += ']';
  }

  static void vec3(std::string& s, glm::vec3 v) {
    s += '[';
    for (int j = 0; j < 3; ++j) {
      if (j) s += ',';
      number(s, double(v[j]));
    }
    s += ']';
  }

  std::string json_text() const {
    std::string s = "{\"asset\":{\"version\":\"2.0\",\"generator\":\"lightcast ";
    s += kVersion;
    s += "\"}";
    if (!materials_.empty()) s += ",\"extensionsUsed\":[\"KHR_materials_unlit\"]";

    // Objects without triangles have nothing to show: no node (the Validator calls an empty
    // node out), so node k is the k-th object that has a mesh.
    std::string nodes, scene_nodes;
    std::vector<std::string> names(objects_.size());
    size_t node_count = 0;
    for (size_t i = 0; i < objects_.size(); ++i) {
      names[i] = json_string(objects_[i].name);
      const ObjectPlan& op = plans_[i];
      if (op.mesh < 0) continue;
      if (node_count) nodes += ',', scene_nodes += ',';
      nodes += "{\"name\":" + names[i] + ",\"mesh\":" + std::to_string(op.mesh);
      if (!op.baked && !is_identity(op.model)) matrix(nodes, op.model);
      nodes += '}';
      number(scene_nodes, node_count++);
    }
    std::string cameras, camera_node;
    if (camera_json(cameras, camera_node)) {
      if (node_count) nodes += ',', scene_nodes += ',';
      nodes += camera_node;
      number(scene_nodes, node_count);
    }
    s += ",\"scene\":0,\"scenes\":[{";
    if (!scene_nodes.empty()) s += "\"nodes\":[" + scene_nodes + "]";
    s += "}]";
    if (!nodes.empty()) s += ",\"nodes\":[" + nodes + "]";
    if (!cameras.empty()) s += ",\"cameras\":[" + cameras + "]";

    if (meshes_ > 0) {
      s += ",\"meshes\":[";
      bool first = true;
      for (size_t i = 0; i < objects_.size(); ++i) {
        const ObjectPlan& op = plans_[i];
        if (op.mesh < 0) continue;
        if (!first) s += ',';
        first = false;
        s += "{\"name\":" + names[i] + ",\"primitives\":[";
        for (size_t k = 0; k < op.primitives.size(); ++k) {
          const auto& p = op.primitives[k];
          if (k) s += ',';
          s += "{\"attributes\":{\"POSITION\":" + std::to_string(p.positions) +
               ",\"NORMAL\":" + std::to_string(p.normals) +
               ",\"COLOR_0\":" + std::to_string(p.colors) +
               "},\"indices\":" + std::to_string(p.indices) +
               ",\"material\":" + std::to_string(p.material) + ",\"mode\":4}";
        }
        s += "]}";
      }
      s += ']';
    }
    if (!materials_.empty()) {
      s += ",\"materials\":[";
      for (size_t k = 0; k < materials_.size(); ++k) {
        const MaterialPlan& m = materials_[k];
        if (k) s += ',';
        // The name is the object's; a back side's says so. The metallic-roughness values are
        // what KHR_materials_unlit recommends for viewers that ignore it (matte, not metal).
        s += "{\"name\":";
        s += m.back ? json_string(objects_[m.object].name + " (back)") : names[m.object];
        s += ",\"pbrMetallicRoughness\":{\"metallicFactor\":0,\"roughnessFactor\":0.9}";
        if (m.double_sided) s += ",\"doubleSided\":true";
        s += ",\"extensions\":{\"KHR_materials_unlit\":{}}}";
      }
      s += ']';
    }
    if (!blocks_.empty()) {
      std::string views = ",\"bufferViews\":[", accessors = ",\"accessors\":[";
      for (size_t k = 0; k < blocks_.size(); ++k) {
        const Planned& p = blocks_[k];
        if (k) views += ',', accessors += ',';
        const bool index = p.kind == Block::indices || p.kind == Block::back_indices;
        views += "{\"buffer\":0,\"byteOffset\":";
        number(views, p.offset);
        views += ",\"byteLength\":";
        number(views, p.bytes);
        views += ",\"target\":" + std::to_string(index ? kElementArrayBuffer : kArrayBuffer) + "}";
        accessors += "{\"bufferView\":" + std::to_string(k) +
                     ",\"componentType\":" + std::to_string(index ? kUnsignedInt : kFloat) +
                     ",\"count\":";
        number(accessors, index ? 3 * p.count : p.count);
        const bool color = p.kind == Block::colors || p.kind == Block::back_colors;
        accessors += index   ? ",\"type\":\"SCALAR\""
                     : color ? ",\"type\":\"VEC4\""
                             : ",\"type\":\"VEC3\"";
        if (p.kind == Block::positions) {
          accessors += ",\"min\":";
          vec3(accessors, p.min);
          accessors += ",\"max\":";
          vec3(accessors, p.max);
        }
        accessors += '}';
      }
      s += views + "]" + accessors + "]";
      s += ",\"buffers\":[{\"byteLength\":";
      number(s, bin_bytes_);
      s += "}]";
    }
    s += '}';
    return s;
  }

  struct MaterialPlan {
    size_t object;
    bool back, double_sided;
  };

  const Scene& scene_;
  const std::vector<ObjectVertexColors>& objects_;
  std::vector<ObjectPlan> plans_;
  std::vector<Planned> blocks_;
  std::vector<MaterialPlan> materials_;
  size_t bin_bytes_ = 0;
  int meshes_ = 0;
};

}  // namespace

std::string vertex_colors_glb(const Scene& scene, const std::vector<ObjectVertexColors>& objects) {
  return GlbWriter(scene, objects).write();
}

}  // namespace lightcast::api
