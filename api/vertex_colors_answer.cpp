#include "api/vertex_colors_answer.h"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <nlohmann/json.hpp>
#include <span>

#include "api/base64.h"
#include "api/pixel_quantise.h"
#include "api/request_cost.h"
#include "api/srgb.h"
#include "api/vertex_fields.h"
#include "core/cancellation.h"

namespace lightcast::api {
namespace {

// GL's conversion of a colour component to an 8-bit unsigned normalized value: clamped to
// [0,1], then round(c * 255), halves up (the 8-bit PNG's samples, api/pixel_quantise.h).
uint8_t unorm8(float c) {
  return quantise8(c);
}

// Large answers (millions of numbers) are written straight into one string: shortest round-trip
// float text from std::to_chars, no DOM.
class AnswerWriter {
 public:
  AnswerWriter(std::string& out, VertexEncoding encoding, ColorSpace space)
      : out_(out), encoding_(encoding), srgb_(space == ColorSpace::srgb) {}

  void key(std::string_view name) {
    out_ += '"';
    out_ += name;
    out_ += "\":";
  }

  void floats(std::string_view name, std::span<const float> values) {
    out_ += ',';
    key(name);
    if (encoding_ != VertexEncoding::json) {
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

  // RGBA colours: as the other floats, except under base64-unorm8; in sRGB, R, G and B encoded
  // (api/srgb.h) and alpha as it is.
  void colors(std::string_view name, std::span<const float> values) {
    if (srgb_ && encoding_ != VertexEncoding::base64_unorm8) return srgb_floats(name, values);
    if (encoding_ != VertexEncoding::base64_unorm8) return floats(name, values);
    out_ += ',';
    key(name);
    out_ += '"';
    // Converted in pieces of a multiple of 3 bytes, whose base64 joins into that of the whole
    // (no padding in between): no temporary the size of the colours.
    constexpr size_t kPiece = 3 * 4096;  // a multiple of 4 too: pieces start at a pixel
    uint8_t bytes[kPiece];
    CancelPoll poll(16);
    for (size_t i = 0; i < values.size(); i += kPiece) {
      poll.tick();
      const size_t n = std::min(kPiece, values.size() - i);
      for (size_t j = 0; j < n; ++j) {
        // i and kPiece are multiples of 4: channel j % 4
        const float c = values[i + j];
        bytes[j] = unorm8(srgb_ && j % 4 != 3 ? linear_to_srgb(c) : c);
      }
      base64_encode_append(bytes, n, out_);
    }
    out_ += '"';
  }

  void uints(std::string_view name, const std::vector<uint32_t>& values) {
    out_ += ',';
    key(name);
    if (encoding_ != VertexEncoding::json) {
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
  // The colours in sRGB as float32 numbers or base64: encoded a piece at a time (a multiple of
  // 4 floats, and of 3 bytes so that the pieces' base64 joins), no copy of the whole array.
  void srgb_floats(std::string_view name, std::span<const float> values) {
    out_ += ',';
    key(name);
    constexpr size_t kPiece = 4 * 3 * 1024;
    float piece[kPiece];
    out_ += encoding_ == VertexEncoding::json ? '[' : '"';
    char buf[32];
    CancelPoll poll(16);
    for (size_t i = 0; i < values.size(); i += kPiece) {
      poll.tick();
      const size_t n = std::min(kPiece, values.size() - i);
      linear_to_srgb_rgba(values.data() + i, n / 4, piece);
      if (encoding_ != VertexEncoding::json) {
        base64_encode_append(piece, n * sizeof(float), out_);
        continue;
      }
      for (size_t j = 0; j < n; ++j) {
        if (i + j) out_ += ',';
        const auto r = std::to_chars(buf, buf + sizeof buf, piece[j]);
        out_.append(buf, r.ptr);
      }
    }
    out_ += encoding_ == VertexEncoding::json ? ']' : '"';
  }

  void base64(const void* data, size_t bytes) {
    out_ += '"';
    // Both are little-endian on every target lightcast builds for (x86-64, aarch64). Straight
    // into the answer, in pieces that check for cancellation.
    base64_encode_append_polled(data, bytes, out_);
    out_ += '"';
  }

  std::string& out_;
  VertexEncoding encoding_;
  bool srgb_;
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
                               VertexEncoding encoding, bool two_side, VertexFields fields,
                               ColorSpace color_space) {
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
    shape.fields = fields;
    bound += vertex_answer_bytes(shape);
  }
  std::string out;
  out.reserve(bound);
  AnswerWriter w(out, encoding, color_space);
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
    const auto want = [&](VertexField f) { return fields.has(f); };
    if (want(VertexField::colors)) w.colors(vertex_field_name(VertexField::colors), o.colors);
    if (two_side && want(VertexField::back_colors))
      w.colors(vertex_field_name(VertexField::back_colors), o.back_colors);
    if (o.mesh->vertex_set_changed) {
      if (want(VertexField::positions))
        w.floats(vertex_field_name(VertexField::positions), o.mesh->positions);
      if (want(VertexField::normals))
        w.floats(vertex_field_name(VertexField::normals), o.eye_normals);
      if (want(VertexField::indices))
        w.uints(vertex_field_name(VertexField::indices), o.mesh->indices);
      if (sources[i].first && want(VertexField::source_vertex))
        w.uints(vertex_field_name(VertexField::source_vertex), o.mesh->source_vertex);
    }
    out += '}';
  }
  out += "]}";
  return out;
}

}  // namespace lightcast::api
