#include "api/vertex_colors_answer.h"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <nlohmann/json.hpp>
#include <span>

#include "api/base64.h"
#include "api/request_cost.h"
#include "core/cancellation.h"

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
    CancelPoll poll;  // millions of numbers: this is long serial work
    for (size_t i = 0; i < values.size(); ++i) {
      poll.tick();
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
    CancelPoll poll;
    for (size_t i = 0; i < values.size(); ++i) {
      poll.tick();
      if (i) out_ += ',';
      const auto r = std::to_chars(buf, buf + sizeof buf, values[i]);
      out_.append(buf, r.ptr);
    }
    out_ += ']';
  }

 private:
  void base64(const void* data, size_t bytes) {
    out_ += '"';
    // Both are little-endian on every target lightcast builds for (x86-64, aarch64). Straight
    // into the answer, in pieces that check for cancellation.
    base64_encode_append_polled(data, bytes, out_);
    out_ += '"';
  }

  std::string& out_;
  VertexEncoding encoding_;
};

// Whether any vertex came from an input vertex, and the largest such index + 1.
std::pair<bool, size_t> source_range(const ShadedMesh& mesh) {
  uint32_t largest = 0;
  bool any = false;
  for (uint32_t s : mesh.source_vertex) {
    const bool from_input = s != kNoSourceVertex;
    any |= from_input;
    largest = std::max(largest, from_input ? s : 0u);
  }
  return {any, size_t(largest) + 1};
}

}  // namespace

std::string vertex_colors_json(const std::vector<ObjectVertexColors>& objects,
                               VertexEncoding encoding, bool two_side) {
  // Reserved at the answer's upper bound (request_cost.h), which the request's memory estimate
  // counted: the string never grows by copying itself, and what is not written is never touched.
  std::vector<std::pair<bool, size_t>> sources;
  sources.reserve(objects.size());
  size_t bound = 64;
  for (const auto& o : objects) {
    sources.push_back(source_range(*o.mesh));
    VertexAnswerShape shape;
    shape.name_bytes = o.name.size();
    shape.vertices = o.mesh->vertex_count();
    shape.triangles = o.mesh->triangle_count();
    shape.source_limit = sources.back().second;
    shape.geometry = o.mesh->vertex_set_changed;
    shape.source = sources.back().first;
    shape.two_side = two_side;
    shape.encoding = encoding;
    bound += vertex_answer_bytes(shape);
  }
  std::string out;
  out.reserve(bound);
  AnswerWriter w(out, encoding);
  out += "{\"objects\":[";
  for (size_t i = 0; i < objects.size(); ++i) {
    const ObjectVertexColors& o = objects[i];
    if (i) out += ',';
    out += '{';
    w.key("name");
    // Names from model files (OBJ materials, glTF nodes) can be any bytes: invalid UTF-8 is
    // replaced (U+FFFD), as the canonical scene does, instead of nlohmann throwing.
    out += nlohmann::json(o.name).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    out += ',';
    w.key("vertex_count");
    out += std::to_string(o.mesh->vertex_count());
    w.floats("colors", o.colors);
    if (two_side) w.floats("back_colors", o.back_colors);
    if (o.mesh->vertex_set_changed) {
      w.floats("positions", o.mesh->positions);
      w.floats("normals", o.eye_normals);
      w.uints("indices", o.mesh->indices);
      if (sources[i].first) w.uints("source_vertex", o.mesh->source_vertex);
    }
    out += '}';
  }
  out += "]}";
  return out;
}

}  // namespace lightcast::api
