#include "api/vertex_colors_answer.h"

#include <charconv>
#include <cstring>
#include <nlohmann/json.hpp>
#include <span>

#include "api/base64.h"

namespace lightcast::api {
namespace {

// Large answers (millions of numbers) are written straight into one string: shortest round-trip
// float text from std::to_chars, no DOM.
class AnswerWriter {
 public:
  AnswerWriter(std::string& out, VertexEncoding encoding) : out_(out), encoding_(encoding) {}

  void key(const char* name) {
    out_ += '"';
    out_ += name;
    out_ += "\":";
  }

  void floats(const char* name, std::span<const float> values) {
    out_ += ',';
    key(name);
    if (encoding_ == VertexEncoding::base64_f32) {
      base64(values.data(), values.size() * sizeof(float));
      return;
    }
    out_ += '[';
    char buf[32];
    for (size_t i = 0; i < values.size(); ++i) {
      if (i) out_ += ',';
      const auto r = std::to_chars(buf, buf + sizeof buf, values[i]);
      out_.append(buf, r.ptr);
    }
    out_ += ']';
  }

  void uints(const char* name, const std::vector<uint32_t>& values) {
    out_ += ',';
    key(name);
    if (encoding_ == VertexEncoding::base64_f32) {
      base64(values.data(), values.size() * sizeof(uint32_t));
      return;
    }
    out_ += '[';
    char buf[16];
    for (size_t i = 0; i < values.size(); ++i) {
      if (i) out_ += ',';
      const auto r = std::to_chars(buf, buf + sizeof buf, values[i]);
      out_.append(buf, r.ptr);
    }
    out_ += ']';
  }

 private:
  void base64(const void* data, size_t bytes) {
    out_ += '"';
    // Both are little-endian on every target lightcast builds for (x86-64, aarch64).
    out_ += base64_encode(std::string_view(static_cast<const char*>(data), bytes));
    out_ += '"';
  }

  std::string& out_;
  VertexEncoding encoding_;
};

bool has_source(const ShadedMesh& mesh) {
  for (uint32_t s : mesh.source_vertex)
    if (s != kNoSourceVertex) return true;
  return false;
}

}  // namespace

std::string vertex_colors_json(const std::vector<ObjectVertexColors>& objects,
                               VertexEncoding encoding, bool two_side) {
  std::string out;
  size_t numbers = 0;
  for (const auto& o : objects) numbers += o.colors.size() * 2 + o.mesh.vertex_count() * 7;
  out.reserve(64 + numbers * (encoding == VertexEncoding::json ? 10 : 6));
  AnswerWriter w(out, encoding);
  out += "{\"objects\":[";
  for (size_t i = 0; i < objects.size(); ++i) {
    const ObjectVertexColors& o = objects[i];
    if (i) out += ',';
    out += '{';
    w.key("name");
    out += nlohmann::json(o.name).dump();
    out += ',';
    w.key("vertex_count");
    out += std::to_string(o.mesh.vertex_count());
    w.floats("colors", o.colors);
    if (two_side) w.floats("back_colors", o.back_colors);
    if (o.mesh.vertex_set_changed) {
      w.floats("positions", o.mesh.positions);
      w.floats("normals", o.eye_normals);
      w.uints("indices", o.mesh.indices);
      if (has_source(o.mesh)) w.uints("source_vertex", o.mesh.source_vertex);
    }
    out += '}';
  }
  out += "]}";
  return out;
}

}  // namespace lightcast::api
