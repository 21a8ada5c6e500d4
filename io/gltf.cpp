// glTF 2.0 (.gltf, .glb) through tinygltf, buffers as data: URIs, the GLB chunk, or relative
// URIs naming parts of the request (never a file of the server): the default scene's node tree,
// each (node, primitive) a piece with the node's world transform, PBR base colour as the GL
// material, KHR_lights_punctual lights as GL lights. tinygltf parses the JSON and buffers; the
// accessors are read here, each checked against its buffer view and buffer before use.
//
// Before tinygltf sees the JSON, its nesting is measured here without recursion: tinygltf (and
// the JSON library under it) recurses once per level, and ~100k levels (in `extras`, say)
// overflowed the stack. Before any piece is made, the node tree is walked once to count what it
// makes (pieces, vertices, triangles, bytes), so that a mesh of many primitives named by many
// nodes is refused before it is expanded.
#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <new>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <string>

#include "core/cancellation.h"
#include "core/saturating.h"
#include "io/model.h"

namespace lightcast::io {
namespace {

// Refuses JSON nested deeper than kMaxJsonDepth (objects and arrays), as the request's own
// parser does, by counting brackets outside strings: one pass, no recursion. `offset` is where
// the JSON starts in the file, for the error's byte. Malformed JSON is left to tinygltf.
void check_json_depth(std::string_view json, size_t offset) {
  size_t depth = 0;
  bool in_string = false;
  CancelPoll poll;
  for (size_t i = 0; i < json.size(); ++i) {
    poll.tick();
    const char c = json[i];
    if (in_string) {
      if (c == '\\') {
        ++i;  // the escaped character, whatever it is
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      if (++depth > kMaxJsonDepth) {
        throw FileError(
            "the glTF's JSON is nested deeper than " + std::to_string(kMaxJsonDepth) + " levels",
            at_byte(offset + i));
      }
    } else if ((c == '}' || c == ']') && depth > 0) {
      --depth;
    }
  }
}

// A GLB's BIN chunk is the data of the buffer without a uri, which the specification allows for
// the first buffer only. tinygltf copies the chunk into every buffer without one: 10^5 of them in
// a few KB of JSON would copy a 10 MB chunk 10^5 times. So the JSON is read once (nlohmann's SAX
// parser, which does not recurse) for the buffers without a uri after the first.
class GlbBuffers : public nlohmann::json_sax<nlohmann::json> {
 public:
  int64_t bad = -1;  // the first buffer after the first without a uri

  bool null() override { return tick(); }
  bool boolean(bool) override { return tick(); }
  bool number_integer(number_integer_t) override { return tick(); }
  bool number_unsigned(number_unsigned_t) override { return tick(); }
  bool number_float(number_float_t, const string_t&) override { return tick(); }
  bool string(string_t&) override { return tick(); }
  bool binary(binary_t&) override { return tick(); }
  bool start_object(std::size_t) override {
    ++depth_;
    if (in_buffers_ && depth_ == 3) ++buffer_, has_uri_ = false;
    return tick();
  }
  bool end_object() override {
    if (in_buffers_ && depth_ == 3 && !has_uri_ && buffer_ > 0 && bad < 0) bad = buffer_;
    --depth_;
    return tick();
  }
  bool start_array(std::size_t) override {
    ++depth_;
    if (depth_ == 2 && root_key_ == "buffers") in_buffers_ = true;
    return tick();
  }
  bool end_array() override {
    if (depth_ == 2) in_buffers_ = false;
    --depth_;
    return tick();
  }
  bool key(string_t& k) override {
    if (depth_ == 1) root_key_ = k;
    if (in_buffers_ && depth_ == 3 && k == "uri") has_uri_ = true;
    return tick();
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;  // tinygltf reports it
  }

 private:
  bool tick() {
    poll_.tick();
    return true;
  }
  int depth_ = 0;
  std::string root_key_;
  bool in_buffers_ = false, has_uri_ = false;
  int64_t buffer_ = -1;
  CancelPoll poll_;
};

// The buffers' URIs that are not data: URIs, read as GlbBuffers reads (no recursion).
class ExternalBuffers : public nlohmann::json_sax<nlohmann::json> {
 public:
  std::vector<GltfExternalBuffer> found;

  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t& s) override {
    if (uri_next_ && !s.starts_with("data:")) found.push_back({size_t(buffer_), s});
    return value();
  }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override {
    value();
    ++depth_;
    if (in_buffers_ && depth_ == 3) ++buffer_;
    return true;
  }
  bool end_object() override {
    --depth_;
    return value();
  }
  bool start_array(std::size_t) override {
    value();
    ++depth_;
    if (depth_ == 2 && root_key_ == "buffers") in_buffers_ = true;
    return true;
  }
  bool end_array() override {
    if (depth_ == 2) in_buffers_ = false;
    --depth_;
    return value();
  }
  bool key(string_t& k) override {
    if (depth_ == 1) root_key_ = k;
    uri_next_ = in_buffers_ && depth_ == 3 && k == "uri";
    poll_.tick();
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;  // tinygltf reports it
  }

 private:
  bool value() {
    uri_next_ = false;
    poll_.tick();
    return true;
  }
  int depth_ = 0;
  std::string root_key_;
  bool in_buffers_ = false, uri_next_ = false;
  int64_t buffer_ = -1;
  CancelPoll poll_;
};

// The JSON chunk of a .glb (its header and first chunk header as the specification lays them
// out); nothing when they are not there (tinygltf reports it).
std::optional<std::string_view> glb_json(std::string_view bytes) {
  if (bytes.size() < 20 || bytes.substr(0, 4) != "glTF") return std::nullopt;
  uint32_t length, type;
  std::memcpy(&length, bytes.data() + 12, 4);  // little-endian, as the host (load_files checks)
  std::memcpy(&type, bytes.data() + 16, 4);
  if (type != 0x4E4F534Au) return std::nullopt;  // "JSON"
  return bytes.substr(20, std::min<size_t>(length, bytes.size() - 20));
}

// The JSON of a .gltf, or the JSON chunk of a .glb.
void check_gltf_json(std::string_view bytes, bool binary) {
  if (!binary) return check_json_depth(bytes, 0);
  const auto chunk = glb_json(bytes);
  if (!chunk) return;
  const std::string_view json = *chunk;
  check_json_depth(json, 20);
  GlbBuffers buffers;
  nlohmann::json::sax_parse(json.begin(), json.end(), &buffers);
  if (buffers.bad >= 0) {
    throw FileError("buffer " + std::to_string(buffers.bad) +
                    " has no uri: in a GLB only the first buffer may be the binary chunk");
  }
}

// tinygltf's own decoding of a URI (dlib::urldecode, in tiny_gltf.h): '+' is a space and "%xx"
// a byte. The file callbacks below are asked for the URI in this form.
std::string tinygltf_decoded(std::string_view uri) {
  auto hex = [](unsigned char c) -> unsigned char {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return 0;
  };
  std::string out;
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '+') {
      out += ' ';
    } else if (uri[i] == '%' && uri.size() > i + 2) {
      out += char((hex(uri[i + 1]) << 4) | hex(uri[i + 2]));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

// No file system: a request names no files on the server. The only "files" are the external
// buffers' bytes, resolved from the request's parts before tinygltf runs, by the path tinygltf
// asks for; anything else does not exist (an external image is then skipped: images are not
// used).
using Files = std::map<std::string, std::string_view, std::less<>>;
bool file_exists(const std::string& path, void* files) {
  return static_cast<const Files*>(files)->count(path) > 0;
}
std::string no_expand(const std::string& path, void*) {
  return path;
}
bool read_file(std::vector<unsigned char>* out, std::string* err, const std::string& path,
               void* files) {
  const auto& f = *static_cast<const Files*>(files);
  const auto it = f.find(path);
  if (it == f.end()) {
    if (err) *err += "\"" + path + "\" is not among the request's parts\n";
    return false;
  }
  out->assign(it->second.begin(), it->second.end());
  return true;
}
bool no_write(std::string*, const std::string&, const std::vector<unsigned char>&, void*) {
  return false;
}
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                const unsigned char*, int, void*) {
  return true;  // textures play no part in fixed-function lighting; never decoded
}

size_t component_size(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

// One accessor's bytes, every bound checked: `element` bytes at data + i * stride, i < count.
struct View {
  const unsigned char* data = nullptr;
  size_t stride = 0, count = 0;
  int component = 0, components = 0;
  bool normalized = false;
};

View view_of(const tinygltf::Model& m, int index, const std::string& what,
             std::initializer_list<int> components, const LoadOptions& options) {
  if (index < 0 || size_t(index) >= m.accessors.size())
    throw FileError(what + ": accessor " + std::to_string(index) + " does not exist");
  const tinygltf::Accessor& a = m.accessors[size_t(index)];
  const std::string name = what + " (accessor " + std::to_string(index) + ")";
  if (a.sparse.isSparse) throw FileError(name + ": sparse accessors are not supported");
  View v;
  v.components = tinygltf::GetNumComponentsInType(uint32_t(a.type));
  if (std::find(components.begin(), components.end(), v.components) == components.end())
    throw FileError(name + " has the wrong type (" + std::to_string(v.components) + " components)");
  v.component = a.componentType;
  const size_t csize = component_size(a.componentType);
  if (csize == 0) throw FileError(name + " has an unknown component type");
  v.normalized = a.normalized;
  v.count = a.count;
  if (a.bufferView < 0 || size_t(a.bufferView) >= m.bufferViews.size())
    throw FileError(name + " has no buffer view (accessors without one are not supported)");
  const tinygltf::BufferView& bv = m.bufferViews[size_t(a.bufferView)];
  if (bv.buffer < 0 || size_t(bv.buffer) >= m.buffers.size())
    throw FileError(name + ": buffer view " + std::to_string(a.bufferView) + " has no buffer");
  const std::vector<unsigned char>& buffer = m.buffers[size_t(bv.buffer)].data;
  if (bv.byteOffset > buffer.size() || bv.byteLength > buffer.size() - bv.byteOffset) {
    throw FileError("buffer view " + std::to_string(a.bufferView) + " (bytes " +
                    std::to_string(bv.byteOffset) + " + " + std::to_string(bv.byteLength) +
                    ") runs past its buffer of " + std::to_string(buffer.size()) + " bytes");
  }
  const size_t element = csize * size_t(v.components);
  v.stride = bv.byteStride ? bv.byteStride : element;
  if (v.stride < element) throw FileError(name + ": byteStride is smaller than an element");
  if (v.count > 0) {
    const size_t length = bv.byteLength;
    // byteOffset + stride * (count - 1) + element <= byteLength, without overflow.
    const bool fits = a.byteOffset <= length && element <= length - a.byteOffset &&
                      v.count - 1 <= (length - a.byteOffset - element) / v.stride;
    if (!fits) {
      throw FileError(name + " (" + std::to_string(v.count) + " elements of " +
                      std::to_string(element) + " bytes from byte " + std::to_string(a.byteOffset) +
                      ", stride " + std::to_string(v.stride) + ") runs past its buffer view of " +
                      std::to_string(length) + " bytes");
    }
  }
  v.data = buffer.data() + bv.byteOffset + a.byteOffset;
  return v;
}

// Component c of element i as a float: normalized integers scaled to [0,1] / [-1,1].
float component(const View& v, size_t i, int c) {
  const unsigned char* p = v.data + i * v.stride + size_t(c) * component_size(v.component);
  switch (v.component) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return v.normalized ? *p / 255.0f : float(*p);
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return v.normalized ? std::max(int8_t(*p) / 127.0f, -1.0f) : float(int8_t(*p));
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t s;
      std::memcpy(&s, p, 2);
      return v.normalized ? s / 65535.0f : float(s);
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t s;
      std::memcpy(&s, p, 2);
      return v.normalized ? std::max(s / 32767.0f, -1.0f) : float(s);
    }
    default: {
      uint32_t u;
      std::memcpy(&u, p, 4);
      return float(u);
    }
  }
}

std::vector<float> read_floats(const View& v, int out_components, const std::string& what) {
  std::vector<float> out(v.count * size_t(out_components), 1.0f);  // RGB colours get alpha 1
  CancelPoll poll;
  for (size_t i = 0; i < v.count; ++i) {
    poll.tick();
    for (int c = 0; c < v.components; ++c) {
      const float x = component(v, i, c);
      if (!std::isfinite(x))
        throw FileError(what + ": element " + std::to_string(i) + " is not finite");
      out[i * size_t(out_components) + size_t(c)] = x;
    }
  }
  return out;
}

uint32_t index_at(const View& v, size_t i) {
  const unsigned char* p = v.data + i * v.stride;
  switch (v.component) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return *p;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t s;
      std::memcpy(&s, p, 2);
      return s;
    }
    default: {
      uint32_t u;
      std::memcpy(&u, p, 4);
      return u;
    }
  }
}

glm::mat4 local_matrix(const tinygltf::Node& n) {
  if (n.matrix.size() == 16) {
    glm::dmat4 m;
    std::memcpy(glm::value_ptr(m), n.matrix.data(), sizeof(m));  // column-major, as glTF
    return glm::mat4(m);
  }
  glm::dmat4 t(1.0), r(1.0), s(1.0);
  if (n.translation.size() == 3)
    t = glm::translate(glm::dmat4(1.0),
                       glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
  if (n.rotation.size() == 4)  // glTF stores x, y, z, w
    r = glm::mat4_cast(glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]));
  if (n.scale.size() == 3)
    s = glm::scale(glm::dmat4(1.0), glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
  return glm::mat4(t * r * s);
}

// PBR metallic-roughness has no fixed-function equivalent but its base colour: that is GL's
// ambient and diffuse (as glColorMaterial(GL_AMBIENT_AND_DIFFUSE) would set them), alpha from
// the base colour's; the emissive factor is the emission. Metallic and roughness are not mapped:
// specular stays GL's black, shininess 0.
Material to_material(const tinygltf::Material& g) {
  Material out;
  const auto& base = g.pbrMetallicRoughness.baseColorFactor;
  const Color c = base.size() == 4 ? Color(base[0], base[1], base[2], base[3]) : Color(1.0f);
  out.ambient = Color(c.r, c.g, c.b, 1.0f);
  out.diffuse = c;
  out.specular = Color(0.0f, 0.0f, 0.0f, 1.0f);
  if (g.emissiveFactor.size() == 3)
    out.emission = Color(g.emissiveFactor[0], g.emissiveFactor[1], g.emissiveFactor[2], 1.0f);
  out.shininess = 0.0f;
  return out;
}

// KHR_lights_punctual -> glLight, in the file's root space (see docs/API.md "files").
Light to_light(const tinygltf::Light& g, const glm::mat4& world, int index) {
  Light l;
  const glm::vec3 colour =
      g.color.size() == 3 ? glm::vec3(g.color[0], g.color[1], g.color[2]) : glm::vec3(1.0f);
  const glm::vec3 c = colour * float(g.intensity);
  l.ambient = Color(0.0f, 0.0f, 0.0f, 1.0f);
  l.diffuse = l.specular = Color(c, 1.0f);
  const glm::vec3 position = glm::vec3(world * glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
  glm::vec3 direction = glm::vec3(world * glm::vec4(0.0f, 0.0f, -1.0f, 0.0f));  // local -z
  const float length = glm::length(direction);
  direction = length > 0.0f ? direction / length : glm::vec3(0.0f, 0.0f, -1.0f);
  l.space = LightSpace::world;
  if (g.type == "directional") {
    l.position = glm::vec4(-direction, 0.0f);
    return l;
  }
  if (g.type != "point" && g.type != "spot")
    throw FileError("light " + std::to_string(index) + " has unknown type \"" + g.type + "\"");
  l.position = glm::vec4(position, 1.0f);
  // glTF point and spot lights fall off with the inverse square of the distance (intensity in
  // candela gives illuminance I/d^2). `range` cannot be expressed by GL's attenuation and is
  // not used.
  l.attenuation = Attenuation{0.0f, 0.0f, 1.0f};
  if (g.type == "spot") {
    const double outer = std::clamp(g.spot.outerConeAngle, 0.0, std::numbers::pi / 2);
    const double inner = std::clamp(g.spot.innerConeAngle, 0.0, outer);
    l.spot_direction = direction;
    l.spot_cutoff = float(outer * 180.0 / std::numbers::pi);
    // glTF fades linearly in cos from the inner to the outer cone; GL's factor is cos^e. e is
    // chosen so that both are 1/2 half way (in cos) between the cones.
    const double mid = 0.5 * (std::cos(inner) + std::cos(outer));
    l.spot_exponent = mid < 1.0 && mid > 0.0 && inner < outer
                          ? float(std::clamp(std::log(0.5) / std::log(mid), 0.0, 128.0))
                          : 0.0f;
  }
  return l;
}

// What the (node, primitive) pieces of one mesh make, counted from the accessors' counts
// without reading them (what cannot be counted, such as a missing accessor, counts nothing and
// is refused when the primitive is read).
struct MeshCost {
  size_t pieces = 0, vertices = 0, triangles = 0, bytes = 0;
};

struct Loader {
  const tinygltf::Model& m;
  const LoadOptions& options;
  Model out;
  uint32_t file_triangle = 0;
  CancelPoll poll = CancelPoll();  // (explicit: Loader is built as an aggregate below)

  size_t accessor_count(int index) const {
    return index >= 0 && size_t(index) < m.accessors.size() ? m.accessors[size_t(index)].count : 0;
  }

  MeshCost cost_of(const tinygltf::Mesh& mesh) const {
    MeshCost c;
    c.pieces = mesh.primitives.size();
    for (const tinygltf::Primitive& prim : mesh.primitives) {
      const auto pos = prim.attributes.find("POSITION");
      const size_t n = pos == prim.attributes.end() ? 0 : accessor_count(pos->second);
      const size_t order = prim.indices >= 0 ? accessor_count(prim.indices) : n;
      const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
      const size_t triangles =
          mode == TINYGLTF_MODE_TRIANGLES ? order / 3 : (order > 2 ? order - 2 : 0);
      c.vertices = saturating_add(c.vertices, n);
      c.triangles = saturating_add(c.triangles, triangles);
      // Per vertex a position, normal, colour and file number; per triangle its corners, its
      // file number, and the index order it is made from; the piece itself.
      size_t bytes = saturating_add(saturating_mul(n, 44), saturating_mul(order, 4));
      bytes = saturating_add(bytes, saturating_mul(triangles, 16));
      c.bytes = saturating_add(c.bytes, saturating_add(bytes, sizeof(ModelPiece)));
    }
    return c;
  }

  // The node tree walked as nodes() walks it, counting what it makes, and refused (413) before
  // anything is made when that is over the limits. Its errors are those nodes() would find.
  void count(const std::vector<int>& roots) {
    std::vector<MeshCost> costs(m.meshes.size());
    std::vector<bool> costed(m.meshes.size(), false);
    std::vector<bool> seen(m.nodes.size(), false);
    std::vector<int> stack(roots.rbegin(), roots.rend());
    MeshCost total;
    while (!stack.empty()) {
      poll.tick();
      const int index = stack.back();
      stack.pop_back();
      if (index < 0 || size_t(index) >= m.nodes.size())
        throw FileError("node " + std::to_string(index) + " does not exist");
      if (seen[size_t(index)]) {
        throw FileError("node " + std::to_string(index) +
                        " is reached twice (a cycle, or a node with two parents)");
      }
      seen[size_t(index)] = true;
      const tinygltf::Node& node = m.nodes[size_t(index)];
      if (node.mesh >= 0) {
        if (size_t(node.mesh) >= m.meshes.size())
          throw FileError("node " + std::to_string(index) + " uses a mesh that does not exist");
        const size_t k = size_t(node.mesh);
        if (!costed[k]) {
          costs[k] = cost_of(m.meshes[k]);
          costed[k] = true;
          poll.tick(m.meshes[k].primitives.size());
        }
        const MeshCost& c = costs[k];
        total.pieces = saturating_add(total.pieces, c.pieces);
        total.vertices = saturating_add(total.vertices, c.vertices);
        total.triangles = saturating_add(total.triangles, c.triangles);
        // Each piece's label is the node's name (and primitive number).
        total.bytes = saturating_add(
            total.bytes, saturating_add(c.bytes, saturating_mul(c.pieces, node.name.size() + 16)));
      }
      for (auto it = node.children.rbegin(); it != node.children.rend(); ++it) stack.push_back(*it);
    }
    check_piece_budget(total.pieces, options);
    check_vertex_budget(total.vertices, options);
    check_triangle_budget(total.triangles, options);
    check_memory_budget(total.bytes, options);
  }

  void primitive(const tinygltf::Node& node, int node_index, const tinygltf::Mesh& mesh, size_t p,
                 const glm::mat4& world) {
    const tinygltf::Primitive& prim = mesh.primitives[p];
    const std::string what = "mesh \"" + mesh.name + "\" primitive " + std::to_string(p);
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      throw FileError(what + " has mode " + std::to_string(mode) +
                      ": only triangles (4, 5, 6) can be lit");
    }
    const auto pos = prim.attributes.find("POSITION");
    if (pos == prim.attributes.end()) throw FileError(what + " has no POSITION");
    const View positions = view_of(m, pos->second, what + " POSITION", {3}, options);
    if (positions.component != TINYGLTF_COMPONENT_TYPE_FLOAT)
      throw FileError(what + " POSITION must be float");
    const size_t n = positions.count;
    check_vertex_budget(out.vertices + n, options);
    ModelPiece piece;
    LoadedFileMesh& lm = piece.mesh;
    lm.mesh.positions = read_floats(positions, 3, what + " POSITION");
    const auto nrm = prim.attributes.find("NORMAL");
    const bool use_normals =
        nrm != prim.attributes.end() &&
        (options.mode == NormalsMode::automatic || options.mode == NormalsMode::given);
    if (use_normals) {
      const View normals = view_of(m, nrm->second, what + " NORMAL", {3}, options);
      if (normals.count != n) throw FileError(what + " NORMAL and POSITION differ in count");
      lm.mesh.normals = read_floats(normals, 3, what + " NORMAL");
    }
    const auto col = prim.attributes.find("COLOR_0");
    if (col != prim.attributes.end()) {
      View colours = view_of(m, col->second, what + " COLOR_0", {3, 4}, options);
      if (colours.count != n) throw FileError(what + " COLOR_0 and POSITION differ in count");
      // glTF colours in integers are always normalized (0..255 is 0..1), flag or not.
      colours.normalized = colours.component != TINYGLTF_COMPONENT_TYPE_FLOAT;
      lm.mesh.colors = read_floats(colours, 4, what + " COLOR_0");
    }
    std::vector<uint32_t> order;  // the vertex order the mode's triangles are made from
    if (prim.indices >= 0) {
      const View indices = view_of(m, prim.indices, what + " indices", {1}, options);
      if (indices.component != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
          indices.component != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
          indices.component != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
        throw FileError(what + " indices must be unsigned integers");
      check_triangle_budget(out.triangles + indices.count / 3, options);
      order.resize(indices.count);
      for (size_t i = 0; i < indices.count; ++i) {
        poll.tick();
        order[i] = index_at(indices, i);
        if (order[i] >= n) {
          throw FileError(what + " index " + std::to_string(i) + " is " + std::to_string(order[i]) +
                          ", but POSITION has " + std::to_string(n) + " vertices");
        }
      }
    } else {
      order.resize(n);
      for (size_t i = 0; i < n; ++i) order[i] = uint32_t(i);
    }
    std::vector<uint32_t>& tri = lm.mesh.indices;
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      if (order.size() % 3 != 0)
        throw FileError(what + " has " + std::to_string(order.size()) +
                        " vertices (indices), not a multiple of 3");
      tri = std::move(order);
    } else {
      // A strip or fan of k indices makes k - 2 triangles: checked before they are made.
      check_triangle_budget(out.triangles + (order.size() > 2 ? order.size() - 2 : 0), options);
      tri.reserve(order.size() > 2 ? 3 * (order.size() - 2) : 0);
      for (size_t i = 0; i + 2 < order.size(); ++i) {
        poll.tick();
        if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {  // every other triangle turned back to ccw
          if (i % 2 == 0) {
            tri.insert(tri.end(), {order[i], order[i + 1], order[i + 2]});
          } else {
            tri.insert(tri.end(), {order[i + 1], order[i], order[i + 2]});
          }
        } else {
          tri.insert(tri.end(), {order[i + 1], order[i + 2], order[0]});
        }
      }
    }
    const size_t triangles = tri.size() / 3;
    // No triangle (no indices, or a strip of two): nothing to light. Kept, its vertices without
    // indices would read as a triangle list of them, triangles no limit counted.
    if (triangles == 0) return;
    check_triangle_budget(out.triangles + triangles, options);
    out.vertices += n;
    out.triangles += triangles;
    lm.file_vertex.resize(n);
    for (size_t i = 0; i < n; ++i) {
      poll.tick();
      lm.file_vertex[i] = uint32_t(i);
    }
    // The glTF specification: without normals, flat normals.
    lm.automatic = use_normals ? NormalsMode::given : NormalsMode::faceted;
    piece.file_triangle.resize(triangles);
    for (size_t t = 0; t < triangles; ++t) {
      poll.tick();
      piece.file_triangle[t] = file_triangle++;
    }
    if (prim.material >= 0) {
      if (size_t(prim.material) >= m.materials.size())
        throw FileError(what + " uses material " + std::to_string(prim.material) +
                        ", which does not exist");
      piece.material = to_material(m.materials[size_t(prim.material)]);
    }
    piece.label = node.name.empty() ? "node" + std::to_string(node_index) : node.name;
    if (mesh.primitives.size() > 1) piece.label += "#" + std::to_string(p);
    piece.transform = world;
    out.pieces.push_back(std::move(piece));
  }

  void nodes(const std::vector<int>& roots) {
    std::vector<bool> seen(m.nodes.size(), false);
    struct Pending {
      int node;
      glm::mat4 parent;
    };
    std::vector<Pending> stack;
    for (auto it = roots.rbegin(); it != roots.rend(); ++it)
      stack.push_back({*it, glm::mat4(1.0f)});
    while (!stack.empty()) {
      poll.tick();
      const Pending p = stack.back();
      stack.pop_back();
      if (p.node < 0 || size_t(p.node) >= m.nodes.size())
        throw FileError("node " + std::to_string(p.node) + " does not exist");
      if (seen[size_t(p.node)]) {
        throw FileError("node " + std::to_string(p.node) +
                        " is reached twice (a cycle, or a node with two parents)");
      }
      seen[size_t(p.node)] = true;
      const tinygltf::Node& node = m.nodes[size_t(p.node)];
      const glm::mat4 world = p.parent * local_matrix(node);
      if (node.mesh >= 0) {
        if (size_t(node.mesh) >= m.meshes.size())
          throw FileError("node " + std::to_string(p.node) + " uses a mesh that does not exist");
        const tinygltf::Mesh& mesh = m.meshes[size_t(node.mesh)];
        for (size_t k = 0; k < mesh.primitives.size(); ++k) {
          poll.tick();
          primitive(node, p.node, mesh, k, world);
        }
      }
      const auto ext = node.extensions.find("KHR_lights_punctual");
      if (ext != node.extensions.end() && ext->second.Has("light")) {
        const int light = ext->second.Get("light").GetNumberAsInt();
        if (light < 0 || size_t(light) >= m.lights.size())
          throw FileError("node " + std::to_string(p.node) + " uses light " +
                          std::to_string(light) + ", which does not exist");
        out.lights.push_back(to_light(m.lights[size_t(light)], world, light));
      }
      for (auto it = node.children.rbegin(); it != node.children.rend(); ++it)
        stack.push_back({*it, world});
    }
  }
};

// The external buffers' bytes by the path tinygltf will ask for, each checked here: its URI a
// plain relative path naming a part of the request.
Files external_files(std::string_view bytes, bool binary, const LoadOptions& options) {
  Files files;
  std::map<std::string, std::string, std::less<>> name_of;  // tinygltf path -> part name
  size_t total = 0;
  for (const GltfExternalBuffer& b : gltf_external_buffers(bytes, binary)) {
    const std::string what = "buffer " + std::to_string(b.index) + "'s uri \"" + b.uri + "\"";
    std::string name;
    try {
      name = gltf_uri_name(b.uri);
    } catch (const FileError& e) {
      throw FileError(what + ": " + e.what());
    }
    const SharedBytes* part = nullptr;
    if (options.resources) {
      const auto it = options.resources->find(name);
      if (it != options.resources->end()) part = &it->second;
    }
    if (!part) {
      throw FileError(what + " names no multipart part (a relative URI is the name of a part " +
                      "of the request; no file on the server is ever opened)");
    }
    const std::string path = tinygltf_decoded(b.uri);
    const auto [it, fresh] = name_of.emplace(path, name);
    if (!fresh && it->second != name) {
      throw FileError(what + " and the uri of part \"" + it->second + "\" read the same to " +
                      "tinygltf ('+' as a space): write a space as %20 and '+' as it is");
    }
    if (fresh) total += part->size();
    files.emplace(path, part->view());
  }
  check_memory_budget(total, options);  // tinygltf copies each buffer
  return files;
}

}  // namespace

std::vector<GltfExternalBuffer> gltf_external_buffers(std::string_view bytes, bool binary) {
  std::string_view json = bytes;
  if (binary) {
    const auto chunk = glb_json(bytes);
    if (!chunk) return {};
    json = *chunk;
  }
  ExternalBuffers sax;
  nlohmann::json::sax_parse(json.begin(), json.end(), &sax);
  return std::move(sax.found);
}

std::string gltf_uri_name(std::string_view uri) {
  if (uri.empty()) throw FileError("the uri is empty");
  // A scheme: ALPHA *( ALPHA / DIGIT / "+" / "-" / "." ) ":" before any '/', '?' or '#'.
  const size_t colon = uri.find(':');
  if (colon != std::string_view::npos && colon < uri.find_first_of("/?#")) {
    bool scheme = std::isalpha(static_cast<unsigned char>(uri[0])) != 0;
    for (size_t i = 1; i < colon && scheme; ++i) {
      const unsigned char c = static_cast<unsigned char>(uri[i]);
      scheme = std::isalnum(c) || c == '+' || c == '-' || c == '.';
    }
    // (A first segment with a colon that is not a scheme is no relative reference either.)
    throw FileError(scheme ? "a URI with a scheme is not a relative reference (only data: URIs "
                             "and the names of parts of the request are read)"
                           : "a colon in the first segment is not a relative path");
  }
  if (uri.front() == '/') throw FileError("an absolute path is not a part of the request");
  if (uri.find_first_of("?#") != std::string_view::npos)
    throw FileError("a query or fragment names no part");
  if (uri.find('\\') != std::string_view::npos)
    throw FileError("a backslash is not allowed in a URI (RFC 3986)");
  std::string name;
  for (size_t i = 0; i < uri.size(); ++i) {
    unsigned char c = static_cast<unsigned char>(uri[i]);
    if (c == '%') {
      if (i + 2 >= uri.size() || !std::isxdigit(static_cast<unsigned char>(uri[i + 1])) ||
          !std::isxdigit(static_cast<unsigned char>(uri[i + 2])))
        throw FileError("'%' must begin a percent-encoded byte (%XX)");
      c = static_cast<unsigned char>(std::stoi(std::string(uri.substr(i + 1, 2)), nullptr, 16));
      i += 2;
    }
    if (c < 0x20 || c == 0x7F) throw FileError("a control character names no part");
    name += char(c);
  }
  // Dot segments, as written or percent-encoded (RFC 3986 6.2.2.2: "%2E" is "."). A decoded
  // "%2F" is a '/' of the name, so the segments are those of the decoded name.
  size_t start = 0;
  while (true) {
    const size_t end = name.find('/', start);
    const std::string_view segment = std::string_view(name).substr(
        start, end == std::string::npos ? std::string::npos : end - start);
    if (segment == "." || segment == "..")
      throw FileError("\".\" and \"..\" segments are not allowed: a part is named as it is");
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return name;
}

Model load_gltf(std::string_view bytes, bool binary, const LoadOptions& options) {
  check_gltf_json(bytes, binary);
  const Files files = external_files(bytes, binary, options);
  tinygltf::TinyGLTF gltf;
  gltf.SetImageLoader(skip_image, nullptr);
  gltf.SetFsCallbacks({file_exists, no_expand, read_file, no_write,
                       const_cast<void*>(static_cast<const void*>(&files))});
  tinygltf::Model m;
  std::string err, warn;
  bool ok;
  try {
    ok = binary
             ? gltf.LoadBinaryFromMemory(&m, &err, &warn,
                                         reinterpret_cast<const unsigned char*>(bytes.data()),
                                         unsigned(std::min<size_t>(bytes.size(), UINT32_MAX)))
             : gltf.LoadASCIIFromString(&m, &err, &warn, bytes.data(),
                                        unsigned(std::min<size_t>(bytes.size(), UINT32_MAX)), "");
  } catch (const std::bad_alloc&) {
    throw;  // out of memory is not a broken file (load_files answers 413)
  } catch (const Cancelled&) {
    throw;  // nor is a cancelled request (none is thrown in there today)
  } catch (const std::exception& e) {
    throw FileError(std::string("tinygltf: ") + e.what());
  }
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
    throw FileError(err.empty() ? std::string("tinygltf could not read the file") : err);
  }
  Loader loader{m, options, {}};
  std::vector<int> roots;
  if (m.defaultScene >= 0 || !m.scenes.empty()) {
    const int s = m.defaultScene >= 0 ? m.defaultScene : 0;
    if (size_t(s) >= m.scenes.size()) throw FileError("the default scene does not exist");
    roots = m.scenes[size_t(s)].nodes;
  } else {
    // No scenes: every node that is no other node's child is a root.
    std::vector<bool> child(m.nodes.size(), false);
    for (const auto& n : m.nodes) {
      loader.poll.tick(n.children.size() + 1);
      for (int c : n.children)
        if (c >= 0 && size_t(c) < child.size()) child[size_t(c)] = true;
    }
    for (size_t i = 0; i < m.nodes.size(); ++i)
      if (!child[i]) roots.push_back(int(i));
  }
  loader.count(roots);
  loader.nodes(roots);
  if (loader.out.pieces.empty()) {  // nothing to draw: one empty object keeps the answer's place
    ModelPiece piece;
    loader.out.pieces.push_back(std::move(piece));
  }
  return std::move(loader.out);
}

}  // namespace lightcast::io
