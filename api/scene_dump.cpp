#include "api/scene_dump.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <variant>

#include "api/base64.h"
#include "api/pass_encoder.h"
#include "api/request_cost.h"
#include "api/vertex_fields.h"
#include "core/cancellation.h"
#include "core/primitives.h"

namespace lightcast::api {
namespace {

// Appends JSON to one string: numbers by std::to_chars (shortest text that reads back as the same
// float), strings by nlohmann. Members after the first of an object or array get their comma
// from `first`, which each open() pushes.
class Writer {
 public:
  explicit Writer(std::string& out) : out_(out) {}

  void open(char bracket) {
    separate();
    out_ += bracket;
    first_.push_back(true);
  }
  void close(char bracket) {
    out_ += bracket;
    first_.pop_back();
  }
  Writer& key(std::string_view name) {
    separate();
    string_text(name);
    out_ += ':';
    pending_value_ = true;
    return *this;
  }

  void number(float value) {
    separate();
    if (value == 0.0f && std::signbit(value)) {
      out_ += "-0.0";  // "-0" would read back as the integer 0
      return;
    }
    char buf[32];
    // The parser checks the double it reads against the float range, and FLT_MAX's shortest
    // float text, 3.4028235e+38, is above it as a double: that one is written as its double.
    if (std::abs(value) == std::numeric_limits<float>::max()) {
      out_.append(buf, std::to_chars(buf, buf + sizeof buf, double(value)).ptr);
      return;
    }
    out_.append(buf, std::to_chars(buf, buf + sizeof buf, value).ptr);
  }
  void integer(long long value) {
    separate();
    char buf[24];
    out_.append(buf, std::to_chars(buf, buf + sizeof buf, value).ptr);
  }
  void boolean(bool value) {
    separate();
    out_ += value ? "true" : "false";
  }
  void null() {
    separate();
    out_ += "null";
  }
  void string(std::string_view value) {
    separate();
    string_text(value);
  }
  void raw(std::string_view json) {
    separate();
    out_ += json;
  }

  template <int N>
  void vec(const glm::vec<N, float>& v) {
    open('[');
    for (int i = 0; i < N; ++i) number(v[i]);
    close(']');
  }
  void ivec2(const glm::ivec2& v) {
    open('[');
    integer(v.x);
    integer(v.y);
    close(']');
  }
  void mat4(const glm::mat4& m) {
    open('[');
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) number(m[c][r]);  // column-major, as glLoadMatrixf
    close(']');
  }
  template <class T>
  void numbers(const std::vector<T>& values) {
    open('[');
    CancelPoll poll;  // smoothing groups are one number a triangle: millions
    for (const T& v : values) {
      poll.tick();
      if constexpr (std::is_same_v<T, float>) {
        number(v);
      } else {
        integer(v);
      }
    }
    close(']');
  }
  template <class T>
  void base64(const std::vector<T>& values) {
    separate();
    out_ += '"';
    // Little-endian hosts; in pieces, checking for cancellation (a mesh of hundreds of MB).
    base64_encode_append_polled(values.data(), values.size() * sizeof(T), out_);
    out_ += '"';
  }

 private:
  void separate() {
    if (pending_value_) {
      pending_value_ = false;
      return;
    }
    if (!first_.empty()) {
      if (!first_.back()) out_ += ',';
      first_.back() = false;
    }
  }
  void string_text(std::string_view s) {
    // Long strings (a model file's text) in pieces cut before an ASCII byte, so that every piece
    // is escaped and its invalid UTF-8 replaced exactly as in the whole string (nlohmann resets
    // its decoder on a byte below 0x80), with a cancellation check between pieces and no copy
    // of the whole string.
    constexpr size_t kPiece = size_t{1} << 20;
    if (s.size() <= kPiece) {
      out_ += dump_string(s);
      return;
    }
    out_ += '"';
    while (!s.empty()) {
      throw_if_cancelled();
      size_t cut = std::min(s.size(), kPiece);
      while (cut < s.size() && static_cast<unsigned char>(s[cut]) >= 0x80) ++cut;
      const std::string piece = dump_string(s.substr(0, cut));
      out_.append(piece, 1, piece.size() - 2);  // without its quotes
      s.remove_prefix(cut);
    }
    out_ += '"';
  }
  static std::string dump_string(std::string_view s) {
    return nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }

  std::string& out_;
  std::vector<bool> first_;
  bool pending_value_ = false;
};

template <class E>
const char* name_of(E value, std::initializer_list<std::pair<E, const char*>> names) {
  for (const auto& [v, n] : names)
    if (v == value) return n;
  return "?";
}

const char* shading_name(Shading s) {
  return name_of(
      s, {{Shading::flat, "flat"}, {Shading::gouraud, "gouraud"}, {Shading::phong, "phong"}});
}
const char* color_space_name(ColorSpace c) {
  return name_of(c, {{ColorSpace::linear, "linear"}, {ColorSpace::srgb, "srgb"}});
}
const char* interpolation_name(Interpolation i) {
  return name_of(i,
                 {{Interpolation::perspective, "perspective"}, {Interpolation::screen, "screen"}});
}

void write_camera(Writer& w, const Camera& c) {
  w.open('{');
  if (c.fit) {
    // Not fitted yet (requests fit before they write): what the client gave, to fit later.
    w.key("fit").open('{');
    w.key("azimuth").number(c.fit->azimuth);
    w.key("elevation").number(c.fit->elevation);
    w.key("margin").number(c.fit->margin);
    w.close('}');
    if (c.fit->target_given) w.key("target").vec(c.target);
    w.key("up").vec(c.up);
  } else if (c.view_matrix) {
    w.key("view_matrix").mat4(*c.view_matrix);
  } else {
    w.key("position").vec(c.position);
    w.key("target").vec(c.target);
    w.key("up").vec(c.up);
  }
  switch (c.projection) {
    case ProjectionKind::perspective:
      w.key("projection").string("perspective");
      w.key("fov_y").number(c.fov_y);
      break;
    case ProjectionKind::orthographic:
      w.key("projection").string("orthographic");
      if (!c.fit) w.key("height").number(c.height);
      break;
    case ProjectionKind::matrix:
      w.key("projection_matrix").mat4(c.projection_matrix);
      break;
  }
  if (c.projection != ProjectionKind::matrix && !c.fit) {
    w.key("near").number(c.near);
    w.key("far").number(c.far);
  }
  w.close('}');
}

void write_image(Writer& w, const ImageSettings& im) {
  w.open('{');
  w.key("width").integer(im.width);
  w.key("height").integer(im.height);
  w.key("background").vec(im.background);
  w.key("samples").integer(im.samples);
  w.key("region");
  if (im.region) {
    w.open('[');
    for (int v : {im.region->x0, im.region->y0, im.region->x1, im.region->y1}) w.integer(v);
    w.close(']');
  } else {
    w.null();
  }
  w.close('}');
}

void write_material(Writer& w, const Material& m) {
  w.open('{');
  w.key("ambient").vec(m.ambient);
  w.key("diffuse").vec(m.diffuse);
  w.key("specular").vec(m.specular);
  w.key("emission").vec(m.emission);
  w.key("shininess").number(m.shininess);
  w.close('}');
}

void write_light(Writer& w, const Light& l) {
  w.open('{');
  w.key("position").vec(l.position);
  w.key("ambient").vec(l.ambient);
  w.key("diffuse").vec(l.diffuse);
  w.key("specular").vec(l.specular);
  w.key("spot_direction").vec(l.spot_direction);
  w.key("spot_exponent").number(l.spot_exponent);
  w.key("spot_cutoff").number(l.spot_cutoff);
  w.key("attenuation").open('{');
  w.key("constant").number(l.attenuation.constant);
  w.key("linear").number(l.attenuation.linear);
  w.key("quadratic").number(l.attenuation.quadratic);
  w.close('}');
  w.key("space").string(l.space == LightSpace::eye ? "eye" : "world");
  w.close('}');
}

template <class T>
void write_array(Writer& w, const char* name, const std::vector<T>& values, bool b64) {
  if (b64) {
    w.key(std::string(name) + "_b64").base64(values);
  } else {
    w.key(name).numbers(values);
  }
}

void write_mesh(Writer& w, const Mesh& m) {
  const size_t numbers = m.positions.size() + m.indices.size() + m.normals.size() + m.colors.size();
  const bool b64 = numbers > kDumpInlineMeshNumbers;
  w.open('{');
  write_array(w, "positions", m.positions, b64);
  // No indices: a triangle list. "indices": [] is the parser's "no triangles" for a vertex count
  // that is no multiple of 3 (which it refuses without indices), so that one is kept.
  if (!m.indices.empty() || m.vertex_count() % 3 != 0) write_array(w, "indices", m.indices, b64);
  if (!m.normals.empty()) write_array(w, "normals", m.normals, b64);
  if (!m.colors.empty()) write_array(w, "colors", m.colors, b64);  // RGBA: RGB got alpha 1
  w.close('}');
}

void write_file(Writer& w, const FileGeometry& f) {
  w.open('{');
  w.key("format").string(name_of(f.format, {{FileFormat::obj, "obj"},
                                            {FileFormat::ply, "ply"},
                                            {FileFormat::stl, "stl"},
                                            {FileFormat::gltf, "gltf"},
                                            {FileFormat::glb, "glb"}}));
  if (!f.part.empty()) {
    w.key("part").string(f.part);
  } else {
    w.key("data").string(f.data.view());
  }
  if (!f.mtl_part.empty()) {
    w.key("mtl_part").string(f.mtl_part);
  } else if (f.mtl_given) {
    w.key("mtl").string(f.mtl.view());
  }
  w.close('}');
}

struct PrimitiveWriter {
  Writer& w;
  void operator()(const Sphere& s) const {
    w.key("type").string("sphere");
    w.key("radius").number(s.radius);
    w.key("segments").integer(s.segments);
    w.key("rings").integer(s.rings);
  }
  void operator()(const Torus& t) const {
    w.key("type").string("torus");
    w.key("major_radius").number(t.major_radius);
    w.key("minor_radius").number(t.minor_radius);
    w.key("segments").integer(t.segments);
    w.key("rings").integer(t.rings);
  }
  void round(const char* type, float radius, float height, int segments, bool caps) const {
    w.key("type").string(type);
    w.key("radius").number(radius);
    w.key("height").number(height);
    w.key("segments").integer(segments);
    w.key("caps").boolean(caps);
  }
  void operator()(const Cylinder& c) const {
    round("cylinder", c.radius, c.height, c.segments, c.caps);
  }
  void operator()(const Cone& c) const { round("cone", c.radius, c.height, c.segments, c.caps); }
  void operator()(const Plane& p) const {
    w.key("type").string("plane");
    w.key("size").vec(p.size);
    w.key("resolution").ivec2(p.resolution);
  }
  void operator()(const Box& b) const {
    w.key("type").string("box");
    w.key("size").vec(b.size);
  }
  void operator()(const FunctionSurface& f) const {
    w.key("type").string("function");
    w.key("z").string(f.z);
    w.key("x").vec(f.x_range);
    w.key("y").vec(f.y_range);
    w.key("resolution").ivec2(f.resolution);
  }
};

void write_normals(Writer& w, const NormalsOptions& n) {
  w.open('{');
  w.key("mode").string(name_of(n.mode, {{NormalsMode::automatic, "auto"},
                                        {NormalsMode::given, "given"},
                                        {NormalsMode::smooth, "smooth"},
                                        {NormalsMode::faceted, "faceted"},
                                        {NormalsMode::analytic, "analytic"}}));
  w.key("weighting")
      .string(name_of(n.weighting, {{NormalWeighting::uniform, "uniform"},
                                    {NormalWeighting::area, "area"},
                                    {NormalWeighting::angle, "angle"}}));
  w.key("crease_angle");
  if (n.crease_angle) {
    w.number(*n.crease_angle);
  } else {
    w.null();
  }
  w.key("smoothing_groups");
  if (n.smoothing_groups) {
    w.numbers(*n.smoothing_groups);
  } else {
    w.null();
  }
  w.close('}');
}

void write_object(Writer& w, const Object& o) {
  w.open('{');
  w.key("name").string(o.name);
  if (!o.geometry_key.empty()) {
    w.key("ref").string(o.geometry_key);  // stored geometry, as the request named it
  } else if (const auto* mesh = std::get_if<Mesh>(&o.geometry)) {
    w.key("mesh");
    write_mesh(w, *mesh);
  } else if (const auto* file = std::get_if<FileGeometry>(&o.geometry)) {
    w.key("file");
    write_file(w, *file);
  } else {
    w.key("primitive").open('{');
    std::visit(PrimitiveWriter{w}, std::get<Primitive>(o.geometry));
    w.close('}');
  }
  w.key("transform").mat4(o.model);
  w.key("material");
  write_material(w, o.material);
  w.key("back_material");
  write_material(w, o.back_material);
  w.key("normals");
  write_normals(w, o.normals);
  w.key("color_material")
      .string(
          name_of(o.color_material, {{ColorMaterial::none, "none"},
                                     {ColorMaterial::ambient, "ambient"},
                                     {ColorMaterial::diffuse, "diffuse"},
                                     {ColorMaterial::ambient_and_diffuse, "ambient_and_diffuse"},
                                     {ColorMaterial::specular, "specular"},
                                     {ColorMaterial::emission, "emission"}}));
  w.key("shading");
  if (o.shading) {
    w.string(shading_name(*o.shading));
  } else {
    w.null();
  }
  w.key("interpolation");
  if (o.interpolation) {
    w.string(interpolation_name(*o.interpolation));
  } else {
    w.null();
  }
  w.key("flat_color").string(o.flat_color == FlatColor::provoking ? "provoking" : "average");
  w.key("front_face").string(o.front_face == FrontFace::cw ? "cw" : "ccw");
  w.key("cull").string(
      name_of(o.cull, {{Cull::none, "none"}, {Cull::back, "back"}, {Cull::front, "front"}}));
  w.close('}');
}

void write_scene(Writer& w, const Scene& s) {
  w.open('{');
  w.key("camera");
  write_camera(w, s.camera);
  w.key("image");
  write_image(w, s.image);
  w.key("output").open('{');
  w.key("format").string(name_of(s.output.format, {{ImageFormat::png, "png"},
                                                   {ImageFormat::jpeg, "jpeg"},
                                                   {ImageFormat::tiff, "tiff"},
                                                   {ImageFormat::exr, "exr"},
                                                   {ImageFormat::webp, "webp"}}));
  w.key("bit_depth").integer(s.output.bit_depth);
  w.key("color_space").string(color_space_name(s.output.color_space));
  w.key("quality");
  if (s.output.quality)
    w.integer(*s.output.quality);
  else
    w.null();  // jpeg's 95, webp lossless
  w.key("passes").open('[');
  for (Pass p : s.output.passes) w.string(pass_name(p));
  w.close(']');
  w.key("animated").boolean(s.output.animated);
  w.key("frame_delay_ms").integer(s.output.frame_delay_ms);
  w.key("loops").integer(s.output.loops);
  w.close('}');
  w.key("lighting").open('{');
  w.key("model").string(s.lighting.model == LightingModel::lecture ? "lecture" : "opengl");
  w.key("ambient").vec(s.lighting.ambient);
  w.key("local_viewer").boolean(s.lighting.local_viewer);
  w.key("two_side").boolean(s.lighting.two_side);
  w.key("separate_specular").boolean(s.lighting.separate_specular);
  w.close('}');
  w.key("shading").string(shading_name(s.shading));
  w.key("interpolation").string(interpolation_name(s.interpolation));
  w.key("vertex_output").open('{');
  w.key("encoding").string(vertex_encoding_name(s.vertex_encoding));
  w.key("color_space").string(color_space_name(s.vertex_color_space));
  w.key("fields").open('[');
  for (unsigned f = 0; f < kVertexFieldCount; ++f) {
    if (s.vertex_fields.has(VertexField(f))) w.string(kVertexFieldNames[f]);
  }
  w.close(']');
  w.key("format").string(s.vertex_format == VertexFormat::glb ? "glb" : "json");
  w.close('}');
  w.key("lights").open('[');
  for (const Light& l : s.lights) write_light(w, l);
  w.close(']');
  w.key("materials").open('{');
  for (const auto& [name, m] : s.materials) {  // std::map: sorted by name, deterministic
    w.key(name);
    write_material(w, m);
  }
  w.close('}');
  w.key("objects").open('[');
  for (const Object& o : s.objects) write_object(w, o);
  w.close(']');
  // Views as rendered: a turntable once expanded is its frames' views (a scene that renders
  // the same when sent back); before, as given with its defaults.
  if (!s.views.empty()) {
    w.key("views").open('[');
    for (const View& v : s.views) {
      w.open('{');
      w.key("camera");
      write_camera(w, v.camera);
      w.key("image");
      write_image(w, v.image);
      w.close('}');
    }
    w.close(']');
  } else if (s.turntable) {
    w.key("turntable").open('{');
    w.key("frames").integer(s.turntable->frames);
    w.key("axis").vec(s.turntable->axis.value_or(s.camera.up));
    if (s.turntable->elevation) w.key("elevation").number(*s.turntable->elevation);
    if (s.turntable->azimuth) w.key("azimuth").number(*s.turntable->azimuth);
    w.close('}');
  }
  w.close('}');
}

}  // namespace

size_t scene_json_bound(const Scene& s) {
  // Upper bounds of what write_scene() writes: a number is at most 24 characters (FLT_MAX as a
  // double, 22, and a comma), an integer 20 + a comma; strings escaped (json_string_bytes).
  constexpr size_t kNumber = 24, kUint = 11;
  size_t bytes = 4096 + 1024 * s.lights.size() + 2048 * s.views.size();
  if (s.views.empty() && s.turntable) bytes += 2048 * size_t(std::max(0, s.turntable->frames));
  for (const auto& [name, m] : s.materials) bytes += 512 + json_string_bytes(name);
  for (const Object& o : s.objects) {
    bytes += 2048 + json_string_bytes(o.name);
    if (const auto* m = std::get_if<Mesh>(&o.geometry)) {
      const size_t n =
          m->positions.size() + m->indices.size() + m->normals.size() + m->colors.size();
      // As base64 (over the inline limit) each array is 4 characters per 3 bytes + its padding.
      bytes += n > kDumpInlineMeshNumbers ? (4 * n * 4 + 2) / 3 + 4 * 32 : n * kNumber;
    } else if (const auto* f = std::get_if<FileGeometry>(&o.geometry)) {
      bytes += f->part.empty() ? json_string_bytes(f->data.view()) : json_string_bytes(f->part);
      bytes +=
          f->mtl_part.empty() ? json_string_bytes(f->mtl.view()) : json_string_bytes(f->mtl_part);
    } else if (const auto* p = std::get_if<Primitive>(&o.geometry)) {
      if (const auto* fs = std::get_if<FunctionSurface>(p)) bytes += json_string_bytes(fs->z);
    }
    if (o.normals.smoothing_groups) bytes += o.normals.smoothing_groups->size() * kUint;
  }
  return bytes;
}

std::string scene_json(const Scene& scene) {
  std::string out;
  out.reserve(scene_json_bound(scene));
  Writer w(out);
  write_scene(w, scene);
  return out;
}

std::string scene_stats_json(const Scene& s) {
  size_t meshes = 0, primitives = 0, files = 0, vertices = 0, triangles = 0;
  for (const Object& o : s.objects) {
    if (const Mesh* m = mesh_of(o)) {
      ++meshes;
      vertices += m->vertex_count();
      triangles += m->triangle_count();
    } else if (const auto* p = std::get_if<Primitive>(&o.geometry)) {
      ++primitives;
      triangles += primitive_triangle_count(*p);
    } else {
      ++files;
    }
  }
  const auto& im = s.image;
  const size_t pixels =
      im.region ? size_t(im.region->x1 - im.region->x0) * size_t(im.region->y1 - im.region->y0)
                : size_t(im.width) * size_t(im.height);
  std::string out;
  Writer w(out);
  w.open('{');
  w.key("objects").integer((long long)s.objects.size());
  w.key("meshes").integer((long long)meshes);
  w.key("primitives").integer((long long)primitives);
  w.key("files").integer((long long)files);
  w.key("lights").integer((long long)s.lights.size());
  w.key("materials").integer((long long)s.materials.size());
  w.key("input_vertices").integer((long long)vertices);
  w.key("triangles").integer((long long)triangles);
  w.key("pixels").integer((long long)pixels);
  w.key("samples").integer(im.samples);
  w.key("rays").integer((long long)(pixels * size_t(im.samples)));
  w.close('}');
  return out;
}

std::string validate_answer_json(const Scene& scene) {
  std::string out;
  out.reserve(scene_json_bound(scene) + 512);
  Writer w(out);  // the scene straight into the answer: no copy of a large mesh's text
  w.open('{');
  w.key("valid").boolean(true);
  w.key("scene");
  write_scene(w, scene);
  w.key("stats").raw(scene_stats_json(scene));
  w.close('}');
  return out;
}

}  // namespace lightcast::api
