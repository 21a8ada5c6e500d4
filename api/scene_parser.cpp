#include "api/scene_parser.h"

#include <simdjson.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <mutex>
#include <new>
#include <vector>

#include "api/image_encoder.h"
#include "api/json_geometry.h"
#include "api/json_number_fallback.h"
#include "api/json_objects.h"
#include "api/json_reader.h"
#include "api/json_settings.h"
#include "api/json_views.h"
#include "api/request_cost.h"
#include "core/cancellation.h"

namespace lightcast::api {
namespace {

// A scene is at most 6 levels deep (objects/i/mesh/positions); simdjson's default of 1024 would
// only cost memory. Its parser is iterative, so even this limit is not about the stack.
constexpr size_t kMaxDepth = 64;

ApiError parse_error(simdjson::error_code error, std::string_view body) {
  switch (error) {
    case simdjson::EMPTY:
      return malformed_json("the request body is empty (expected a JSON object)");
    case simdjson::DEPTH_ERROR:
      return malformed_json("JSON nested deeper than " + std::to_string(kMaxDepth) + " levels");
    case simdjson::UTF8_ERROR:
      return malformed_json("the body is not valid UTF-8");
    case simdjson::NUMBER_ERROR:
    case simdjson::NUMBER_OUT_OF_RANGE:
      if (auto located = locate_number_error(body)) return *located;
      return malformed_json(std::string("the body is not valid JSON: ") +
                            simdjson::error_message(error));
    case simdjson::CAPACITY:
      return too_large("", "the body is over the JSON parser's 4 GB limit");
    case simdjson::MEMALLOC:
      return too_large("", "not enough memory to parse the body");
    default:
      return malformed_json(std::string("the body is not valid JSON: ") +
                            simdjson::error_message(error));
  }
}

Scene read_scene(const JsonValue& root, const Limits& limits) {
  if (!root.is_object()) root.fail("the scene must be a JSON object, got " + root.type_name());
  JsonObject o =
      root.object({"camera", "image", "output", "lighting", "shading", "interpolation",
                   "vertex_output", "lights", "materials", "objects", "views", "turntable"});
  Scene scene;
  // The image first: its size is the cheapest 413 to give.
  if (auto v = o.take("image")) {
    scene.image = read_image(*v, limits);
  } else {
    check_image_size(scene.image, limits, "/image");
  }
  if (auto v = o.take("camera")) scene.camera = read_camera(*v);
  if (auto v = o.take("output")) scene.output = read_output(*v);
  // What the output's format cannot hold of the image (webp's 16383 pixels a side), when the
  // format is given; one chosen later (Accept, the CLI's extension) is checked once chosen.
  if (scene.output.format_given) {
    if (auto problem = output_problem(scene.output, scene.image))
      throw ApiException(invalid_scene(problem->pointer, problem->message));
  }
  if (auto v = o.take("lighting")) scene.lighting = read_lighting(*v);
  if (auto v = o.take("shading")) scene.shading = read_shading(*v);
  if (auto v = o.take("interpolation")) scene.interpolation = read_interpolation(*v);
  if (auto v = o.take("vertex_output")) {
    const VertexOutput out = read_vertex_output(*v);
    scene.vertex_encoding = out.encoding;
    scene.vertex_fields = out.fields;
    scene.vertex_color_space = out.color_space;
    if (out.format) scene.vertex_format = *out.format, scene.vertex_format_given = true;
  }
  if (auto v = o.take("lights")) scene.lights = read_lights(*v, limits);
  if (auto v = o.take("materials")) scene.materials = read_materials(*v);
  scene.objects = read_objects(o.require("objects"), scene.materials, limits);
  if (auto v = o.take("views")) scene.views = read_views(*v, scene, limits);
  if (auto v = o.take("turntable")) scene.turntable = read_turntable(*v, limits);
  o.finish();
  check_views(scene);
  return scene;
}

// Parsers are kept between calls, and with them the buffers of the largest body each has parsed
// (a padded copy of the body, the string buffer, the tape): fresh buffers must be page-faulted
// in, which costs far more than the parse itself (bench/parse_bench). They wait in one pool, most
// recently used first, so that any thread takes a warm one: a server's connections land on many
// threads (one per connection), and parsers kept per thread were cold for most of them. The pool
// holds at most as many parsers as have parsed at once (the server's workers). Bodies above the
// retention limit get a parser of their own that is freed after, so what is kept stays bounded
// (about 2x the body for base64 meshes, 4x for JSON arrays).
std::atomic<size_t> g_retain_bytes{size_t{64} << 20};

class ParserPool {
 public:
  std::unique_ptr<simdjson::dom::parser> take() {
    {
      std::lock_guard lock(mutex_);
      if (!idle_.empty()) {
        auto parser = std::move(idle_.back());
        idle_.pop_back();
        return parser;
      }
    }
    return std::make_unique<simdjson::dom::parser>();
  }
  void give(std::unique_ptr<simdjson::dom::parser> parser) {
    std::lock_guard lock(mutex_);
    idle_.push_back(std::move(parser));
  }
  void clear() {
    std::vector<std::unique_ptr<simdjson::dom::parser>> idle;
    {
      std::lock_guard lock(mutex_);
      idle.swap(idle_);
    }
  }

 private:
  std::mutex mutex_;
  std::vector<std::unique_ptr<simdjson::dom::parser>> idle_;
};

ParserPool& parser_pool() {
  static ParserPool pool;
  return pool;
}

// A parser for one call: from the pool, and back to it afterwards unless it must not be kept.
class ParserLease {
 public:
  explicit ParserLease(size_t body_size)
      : keep_(body_size <= g_retain_bytes.load(std::memory_order_relaxed)),
        parser_(keep_ ? parser_pool().take() : std::make_unique<simdjson::dom::parser>()) {}
  ~ParserLease() {
    if (!keep_ || !parser_) return;
    try {
      parser_pool().give(std::move(parser_));
    } catch (...) {
      // No memory to list it in the pool: it is freed instead (a destructor must not throw).
    }
  }
  ParserLease(const ParserLease&) = delete;
  ParserLease& operator=(const ParserLease&) = delete;
  simdjson::dom::parser& operator*() { return *parser_; }
  void discard() { keep_ = false; }  // its buffers could not be allocated

 private:
  bool keep_;
  std::unique_ptr<simdjson::dom::parser> parser_;
};

}  // namespace

void release_parser_buffers() {
  parser_pool().clear();
}

void set_parser_buffer_retention(size_t max_body_bytes) {
  g_retain_bytes.store(max_body_bytes, std::memory_order_relaxed);
}

static_assert(simdjson::SIMDJSON_PADDING == 64, "api::kBodyPadding must equal SIMDJSON_PADDING");

namespace {

// What the parse made resident (request_cost.h), from simdjson's counts: its structural indexes
// and, after a successful parse, the tape's length (the root entry holds the index of its end;
// a failed parse has at most two entries per structural). These are simdjson 3.0's public
// members marked "private" (kept for benchmarks); nothing else reports them.
size_t parsed_bytes(const simdjson::dom::parser& parser, size_t body_size, bool padded, bool ok) {
  const size_t structurals =
      parser.implementation ? parser.implementation->n_structural_indexes : 0;
  size_t tape = 2 * structurals + 2;
  if (ok && parser.doc.tape) {
    tape = size_t(parser.doc.tape[0] & simdjson::internal::JSON_VALUE_MASK) + 1;
  }
  return json_parsed_bytes(body_size, padded, structurals, tape);
}

// Whether the pool may keep the parser's buffers: at most 4x the retention limit resident.
bool worth_keeping(size_t resident) {
  return resident <= 4 * g_retain_bytes.load(std::memory_order_relaxed);
}

}  // namespace

namespace {

// The body parsed with a pooled parser and read by `read` (root JsonValue -> T), every error an
// ApiError (parse_scene's contract).
template <class T, class Read>
std::variant<T, ApiError> parse_document(std::string_view body, const Limits& limits,
                                         bool body_is_padded, size_t* parse_bytes, Read&& read) {
  // An empty view may have no data at all; simdjson copies it with memcpy, which must not be
  // given a null pointer even for 0 bytes (found by UBSan replaying the fuzz corpus).
  if (body.data() == nullptr) {
    body = std::string_view("", 0);
    body_is_padded = false;
  }
  try {
    size_t cost = 0;
    if (auto error = check_body_cost(body, body_is_padded, limits, cost)) return *error;
    if (parse_bytes) *parse_bytes = cost;
    ParserLease lease(body.size());
    simdjson::dom::parser& parser = *lease;
    // Buffers only grow (simdjson keeps the larger capacity); the depth limit is set each time.
    const size_t capacity = std::max({body.size(), parser.capacity(), size_t{64}});
    if (capacity != parser.capacity() || parser.max_depth() != kMaxDepth) {
      if (const auto error = parser.allocate(capacity, kMaxDepth)) {
        lease.discard();
        return parse_error(error, body);
      }
    }
    simdjson::dom::element root;
    // realloc_if_needed: simdjson reads past the end, so it copies an unpadded body into a
    // padded buffer of its own.
    const auto error = parser.parse(body.data(), body.size(), !body_is_padded).get(root);
    const size_t resident = parsed_bytes(parser, body.size(), body_is_padded, !error);
    if (!worth_keeping(resident)) lease.discard();
    if (error) return parse_error(error, body);
    // The request's estimate goes on with what the parse really holds, when that is less.
    if (parse_bytes) *parse_bytes = std::min(cost, body.size() + resident);
    return read(root);
  } catch (const ApiException& e) {
    return e.error();
  } catch (const Cancelled& e) {
    return ApiError{504, "deadline_exceeded", e.what(), ""};
  } catch (const std::bad_alloc&) {
    return too_large("", "the scene does not fit in the memory available");
  } catch (...) {
    // A bug, not the body's fault; what it was is no business of the client's.
    return ApiError{500, "internal_error", "internal error while parsing the scene", ""};
  }
}

}  // namespace

std::variant<Scene, ApiError> parse_scene(std::string_view body, const Limits& limits,
                                          bool body_is_padded, size_t* parse_bytes) {
  return parse_document<Scene>(body, limits, body_is_padded, parse_bytes,
                               [&](simdjson::dom::element root) {
                                 return read_scene(JsonValue(root, "", "scene"), limits);
                               });
}

std::variant<Geometry, ApiError> parse_geometry_upload(std::string_view body, const Limits& limits,
                                                       bool body_is_padded) {
  return parse_document<Geometry>(
      body, limits, body_is_padded, nullptr, [&](simdjson::dom::element root) -> Geometry {
        const JsonValue value(root, "", "body");
        JsonObject o = value.object({"mesh", "file"});
        if (o.has("mesh") == o.has("file"))
          o.fail("the body gives a geometry as an object does: exactly one of mesh and file");
        GeometryBudget budget{limits};
        if (auto v = o.take("mesh")) return read_mesh(*v, budget);
        return read_file_geometry(*o.take("file"));
      });
}

}  // namespace lightcast::api
