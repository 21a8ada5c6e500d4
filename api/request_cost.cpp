#include "api/request_cost.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <variant>
#include <vector>

#include "api/image_encoder.h"
#include "api/pass_encoder.h"
#include "api/scene_dump.h"
#include "core/cancellation.h"
#include "core/primitives.h"
#include "core/saturating.h"

namespace lightcast::api {
namespace {

size_t round_up(size_t n, size_t m) {
  return saturating_add(n, m - 1) / m * m;
}

// ---------------------------------------------------------------------------------------------
// The body: what simdjson's DOM parser touches (simdjson 3.0, dom::parser::allocate and stage 1/2)

// Separators and quotes of a body, counted anywhere (inside strings too: an upper bound of those
// outside, which are the ones simdjson indexes).
struct JsonShape {
  size_t opens = 0;   // , : [ {   (each value or key follows one, or is the root)
  size_t closes = 0;  // ] }
  size_t quotes = 0;  // "
  size_t starts = 0;  // non-separators after a separator or a quote: where values may start
};

inline bool is_space(unsigned char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}
inline bool is_open(unsigned char c) {
  return c == ',' || c == ':' || c == '[' || c == '{';
}
inline bool is_close(unsigned char c) {
  return c == ']' || c == '}';
}

// Bytes [begin, end) of `s`; `prev` is the byte before begin (a space at the start).
JsonShape shape_scalar(const unsigned char* p, size_t begin, size_t end, unsigned char prev) {
  JsonShape r;
  for (size_t i = begin; i < end; ++i) {
    const unsigned char c = p[i];
    const bool sep = is_space(c) || is_open(c) || is_close(c);
    r.opens += is_open(c);
    r.closes += is_close(c);
    r.quotes += c == '"';
    r.starts += !sep && (is_space(prev) || is_open(prev) || is_close(prev) || prev == '"');
    prev = c;
  }
  return r;
}

#if defined(__SSE2__)
// 64 bytes at p as bit masks (bit k: byte k).
struct Masks {
  uint64_t open = 0, close = 0, quote = 0, separator = 0;
};
inline Masks masks64(const unsigned char* p) {
  Masks m;
  const auto eq = [](__m128i x, char c) { return _mm_cmpeq_epi8(x, _mm_set1_epi8(c)); };
  for (int k = 0; k < 4; ++k) {
    const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * k));
    const __m128i o =
        _mm_or_si128(_mm_or_si128(eq(x, ','), eq(x, ':')), _mm_or_si128(eq(x, '['), eq(x, '{')));
    const __m128i c = _mm_or_si128(eq(x, ']'), eq(x, '}'));
    const __m128i w =
        _mm_or_si128(_mm_or_si128(eq(x, ' '), eq(x, '\n')), _mm_or_si128(eq(x, '\t'), eq(x, '\r')));
    const auto bits = [](__m128i v) { return uint64_t(uint16_t(_mm_movemask_epi8(v))); };
    m.open |= bits(o) << (16 * k);
    m.close |= bits(c) << (16 * k);
    m.quote |= bits(eq(x, '"')) << (16 * k);
    m.separator |= bits(_mm_or_si128(_mm_or_si128(o, c), w)) << (16 * k);
  }
  return m;
}
#endif

// The shape of bytes [begin, end): 64 at a time where SSE2 is there (about 2 GB/s a core).
JsonShape shape_range(const unsigned char* p, size_t begin, size_t end) {
  unsigned char prev = begin == 0 ? ' ' : p[begin - 1];
  JsonShape r;
  size_t i = begin;
#if defined(__SSE2__)
  // Bit k of `follows`: byte k comes after a separator or a quote.
  uint64_t carry = (is_space(prev) || is_open(prev) || is_close(prev) || prev == '"') ? 1 : 0;
  for (; i + 64 <= end; i += 64) {
    const Masks m = masks64(p + i);
    const uint64_t after = m.separator | m.quote;
    const uint64_t follows = (after << 1) | carry;
    carry = after >> 63;
    r.opens += size_t(__builtin_popcountll(m.open));
    r.closes += size_t(__builtin_popcountll(m.close));
    r.quotes += size_t(__builtin_popcountll(m.quote));
    r.starts += size_t(__builtin_popcountll(~m.separator & follows));
  }
  if (i > begin) prev = p[i - 1];
#endif
  const JsonShape tail = shape_scalar(p, i, end, prev);
  r.opens += tail.opens, r.closes += tail.closes, r.quotes += tail.quotes;
  r.starts += tail.starts;
  return r;
}

JsonShape json_shape(std::string_view body) {
  const auto* p = reinterpret_cast<const unsigned char*>(body.data());
  // In parallel in 1 MiB pieces (each reads the byte before it): the largest bodies are hundreds
  // of MB.
  constexpr size_t kPiece = size_t{1} << 20;
  return tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, (body.size() + kPiece - 1) / kPiece, 1), JsonShape{},
      [&](const tbb::blocked_range<size_t>& r, JsonShape acc) {
        for (size_t k = r.begin(); k != r.end(); ++k) {
          const JsonShape s = shape_range(p, k * kPiece, std::min(body.size(), (k + 1) * kPiece));
          acc.opens += s.opens, acc.closes += s.closes, acc.quotes += s.quotes;
          acc.starts += s.starts;
        }
        return acc;
      },
      [](JsonShape a, const JsonShape& b) {
        a.opens += b.opens, a.closes += b.closes, a.quotes += b.quotes, a.starts += b.starts;
        return a;
      });
}

// ---------------------------------------------------------------------------------------------
// Objects

// Bytes per element of the buffers of core/ (the comments of request_cost.h).
constexpr size_t kObjectOverhead = 1024;          // Object, shaded and render records, names
constexpr size_t kEmbreeGeometryOverhead = 8192;  // an Embree geometry, even an empty one
constexpr size_t kBvhPerTriangle = 120;           // measured peak ~100-112 (triangles or quads)
constexpr size_t kKeptPerTriangle = 16;           // kept indices + primitive map, or quad list
constexpr size_t kTileSample = 108;               // hit, colour, Phong record per tile sample

enum class Split { none, faceted, crease, groups, file_groups };

struct ObjectCost {
  size_t scene = 0;             // arrays that exist already (mesh, loaded file)
  size_t shaded = 0;            // what shading makes and keeps to the end of the request's work
  size_t transient = 0;         // what shading makes and frees (normals stage, tessellation)
  size_t render = 0;            // renderer's own: clip coordinates, culling, BVH
  size_t answer = 0;            // per-vertex answer entry (vertex-colors), bound
  size_t vertices = 0;          // V', shaded vertices (bound)
  size_t unsplit_vertices = 0;  // what V' would be without splitting
  size_t triangles = 0;
  Split split = Split::none;
  std::string size_path;   // the field that makes it big
  std::string split_path;  // the normals field that multiplies its vertices
  std::string label;       // "mesh", "plane primitive", "obj file"...
};

const char* primitive_label(const Primitive& p) {
  static const char* const kNames[] = {"sphere", "torus", "cylinder",        "cone",
                                       "plane",  "box",   "function surface"};
  return kNames[p.index()];
}

std::string primitive_field(const Primitive& p) {
  return std::visit(
      [](const auto& q) -> std::string {
        using T = std::decay_t<decltype(q)>;
        if constexpr (std::is_same_v<T, Sphere> || std::is_same_v<T, Torus>) {
          return q.segments >= q.rings ? "/primitive/segments" : "/primitive/rings";
        } else if constexpr (std::is_same_v<T, Cylinder> || std::is_same_v<T, Cone>) {
          return "/primitive/segments";
        } else if constexpr (std::is_same_v<T, Plane> || std::is_same_v<T, FunctionSurface>) {
          return "/primitive/resolution";
        } else {
          return "/primitive";
        }
      },
      p);
}

template <class V>
size_t bytes_of(const V& v) {
  return saturating_mul(v.size(), sizeof(typename V::value_type));
}
size_t mesh_bytes(const Mesh& m) {
  return saturating_sum(bytes_of(m.positions), bytes_of(m.indices), bytes_of(m.normals),
                        bytes_of(m.colors));
}

size_t digits(size_t v) {
  size_t d = 1;
  while (v >= 10) v /= 10, ++d;
  return d;
}

Split split_of(const NormalsOptions& n, NormalsMode mode, bool file_groups) {
  if (mode == NormalsMode::faceted) return Split::faceted;
  if (mode != NormalsMode::smooth) return Split::none;
  if (n.smoothing_groups) return Split::groups;
  if (n.crease_angle) return Split::crease;
  return file_groups ? Split::file_groups : Split::none;
}

// Bytes the normals stage keeps temporarily for a mesh of V vertices, T triangles, output V'.
size_t normals_transient(Split split, NormalWeighting weighting, size_t v, size_t t, size_t v_out,
                         bool smooth) {
  switch (split) {
    case Split::faceted:
      return saturating_mul(12, t);  // the checked index copy
    case Split::crease:
    case Split::groups:
    case Split::file_groups: {
      // Index copy, face normals, corner list; weights; vertex starts and fill; one grown
      // output array's old copy.
      size_t weights = weighting == NormalWeighting::area    ? saturating_mul(4, t)
                       : weighting == NormalWeighting::angle ? saturating_mul(12, t)
                                                             : 0;
      return saturating_sum(saturating_mul(36, t), weights, saturating_mul(8, v),
                            saturating_mul(16, v_out));
    }
    case Split::none:
      return smooth ? saturating_mul(4, v) : 0;  // smooth: the weight totals
  }
  return 0;
}

struct Context {
  const Scene& scene;
  Work work;
  bool render;  // the render's shaded data (colours only for non-Phong objects)
  size_t threads;
};

// `unsplit`: as if the normals kept the vertices (what-if for naming the field of a 413).
ObjectCost object_cost(const Context& ctx, const Object& o, size_t index, VertexEncoding encoding,
                       bool unsplit) {
  ObjectCost c;
  const std::string at = "/objects/" + std::to_string(index);
  c.scene = saturating_add(kObjectOverhead, o.name.size());
  if (o.normals.smoothing_groups)
    c.scene = saturating_add(c.scene, bytes_of(*o.normals.smoothing_groups));

  size_t v = 0, t = 0;           // the mesh normals are built on
  bool colors = false;           // mesh colours carried to the shaded vertices
  bool source = false;           // source_vertex in the answer
  bool geometry_changed = true;  // positions etc. in the answer
  NormalsMode mode = o.normals.mode;
  bool file_groups = false;
  size_t tessellation = 0;  // bytes of a primitive's tessellated mesh, alive while shading it
  bool primitive = false;
  size_t source_limit = 0;

  if (const Mesh* m = mesh_of(o)) {
    c.scene = saturating_add(c.scene, mesh_bytes(*m));
    v = m->vertex_count();
    t = m->triangle_count();
    colors = !m->colors.empty();
    source = true;
    source_limit = v;
    if (mode == NormalsMode::automatic)
      mode = m->normals.empty() ? NormalsMode::smooth : NormalsMode::given;
    c.size_path = at + "/mesh";
    c.label = "mesh";
  } else if (const Primitive* p = std::get_if<Primitive>(&o.geometry)) {
    primitive = true;
    v = primitive_vertex_count(*p);
    t = primitive_triangle_count(*p);
    tessellation = saturating_sum(saturating_mul(24, v), saturating_mul(12, t));
    if (mode == NormalsMode::automatic || mode == NormalsMode::given) mode = NormalsMode::analytic;
    c.size_path = at + primitive_field(*p);
    c.label = std::string(primitive_label(*p)) + " primitive";
  } else {
    const auto& f = std::get<FileGeometry>(o.geometry);
    c.size_path = at + (f.part.empty() ? "/file/data" : "/file/part");
    c.label = "model file";
    if (f.loaded) {
      const LoadedFileMesh& l = *f.loaded;
      c.scene = saturating_sum(c.scene, mesh_bytes(l.mesh), bytes_of(l.file_vertex),
                               bytes_of(l.smoothing_groups));
      v = l.mesh.vertex_count();
      t = l.mesh.triangle_count();
      colors = !l.mesh.colors.empty();
      source = true;
      // The answer's source_vertex is the file's own vertex index (for STL a facet corner),
      // which may be far above the loaded vertices (an OBJ's faces may use only its last `v`s):
      // counted at 10 digits rather than scanned for on every evaluation.
      source_limit = size_t{UINT32_MAX};
      if (mode == NormalsMode::automatic) mode = l.automatic;
      file_groups = !l.smoothing_groups.empty() && !o.normals.smoothing_groups;
    }
  }
  c.triangles = t;
  c.split = unsplit ? Split::none : split_of(o.normals, mode, file_groups);
  c.unsplit_vertices = v;
  c.vertices = c.split == Split::none ? v : saturating_mul(3, t);
  if (c.split == Split::faceted) {
    c.split_path = at + "/normals/mode";
  } else if (c.split == Split::groups) {
    c.split_path = at + "/normals/smoothing_groups";
  } else if (c.split == Split::crease) {
    c.split_path = at + "/normals/crease_angle";
  }
  const size_t vo = c.vertices;

  // The shaded mesh (positions, normals, source, colours; indices) and the lit vertices.
  const Shading shading = o.shading.value_or(ctx.scene.shading);
  const bool lit = !ctx.render || shading != Shading::phong;
  const bool two_side = ctx.scene.lighting.two_side;
  size_t per_vertex = 12 + 12 + 4 + (colors ? 16 : 0) + 12 + 12;
  if (lit) {
    per_vertex += 16 + (two_side ? 16 : 0);
    if (ctx.scene.lighting.separate_specular) per_vertex += 28 + (two_side ? 28 : 0);
  }
  c.shaded = saturating_sum(saturating_mul(per_vertex, vo), saturating_mul(12, t), 64);

  const bool smooth = mode == NormalsMode::smooth;
  size_t transient = normals_transient(c.split, o.normals.weighting, v, t, vo, smooth);
  if (primitive) {
    // Analytic: the tessellation's positions and normals become the shaded mesh's, its indices
    // are copied (checked) while it lives. Otherwise the whole tessellation lives while the
    // normals are built from it.
    transient = mode == NormalsMode::analytic ? saturating_mul(12, t)
                                              : saturating_add(tessellation, transient);
  }
  c.transient = transient;

  if (ctx.render) {
    const Interpolation interpolation = o.interpolation.value_or(ctx.scene.interpolation);
    const bool facing = two_side || o.cull != Cull::none;
    const bool clip =
        facing || (interpolation == Interpolation::screen && shading != Shading::flat);
    c.render = saturating_sum(clip ? saturating_mul(12, vo) : 0, vo, saturating_mul(2, t),
                              saturating_mul(kKeptPerTriangle, t),
                              saturating_mul(kBvhPerTriangle, t), kEmbreeGeometryOverhead);
  }

  if (ctx.work != Work::render && ctx.work != Work::validate) {
    VertexAnswerShape shape;
    shape.name_bytes = o.name.size();
    shape.vertices = vo;
    shape.triangles = t;
    // Split modes and files change the vertex set; a mesh in given or plain smooth mode keeps it.
    geometry_changed =
        primitive || !std::holds_alternative<Mesh>(o.geometry) || c.split != Split::none;
    shape.geometry = geometry_changed;
    shape.source = source;
    shape.source_limit = source_limit;
    shape.two_side = two_side;
    shape.encoding = encoding;
    shape.fields = ctx.scene.vertex_fields;
    const bool tracked_alpha = colors && (o.color_material == ColorMaterial::diffuse ||
                                          o.color_material == ColorMaterial::ambient_and_diffuse);
    if (!tracked_alpha) {
      // GL's current colour without mesh colours is (1,1,1,1): alpha 1 when it is tracked.
      const bool white = o.color_material == ColorMaterial::diffuse ||
                         o.color_material == ColorMaterial::ambient_and_diffuse;
      shape.alpha = white ? 1.0f : std::clamp(o.material.diffuse.a, 0.0f, 1.0f);
      shape.back_alpha = white ? 1.0f : std::clamp(o.back_material.diffuse.a, 0.0f, 1.0f);
    }
    c.answer = ctx.scene.vertex_format == VertexFormat::glb ? glb_object_bytes(o.name.size(), vo, t)
                                                            : vertex_answer_bytes(shape);
  }
  return c;
}

// The image's pixels: the region's, or the frame's.
size_t image_pixels(const ImageSettings& im) {
  if (im.region)
    return saturating_mul(size_t(std::max(0, im.region->x1 - im.region->x0)),
                          size_t(std::max(0, im.region->y1 - im.region->y0)));
  return saturating_mul(size_t(std::max(0, im.width)), size_t(std::max(0, im.height)));
}

std::pair<size_t, size_t> image_size(const ImageSettings& im) {
  if (im.region)
    return {size_t(std::max(0, im.region->x1 - im.region->x0)),
            size_t(std::max(0, im.region->y1 - im.region->y0))};
  return {size_t(std::max(0, im.width)), size_t(std::max(0, im.height))};
}

// The images a render makes: each view's, a turntable's frames (of the scene's image), or the
// scene's one.
std::vector<ImageSettings> view_images(const Scene& scene) {
  if (!scene.views.empty()) {
    std::vector<ImageSettings> images;
    images.reserve(scene.views.size());
    for (const View& v : scene.views) images.push_back(v.image);
    return images;
  }
  if (scene.turntable && scene.turntable->frames > 0)
    return std::vector<ImageSettings>(size_t(scene.turntable->frames), scene.image);
  return {scene.image};
}

// Bytes the encoder uses beyond the image (its answer included), and the answer's bound.
std::pair<size_t, size_t> encoder_bytes(const ImageSettings& im, const OutputSettings& out,
                                        size_t threads) {
  const auto [w, h] = image_size(im);
  const size_t pixels = saturating_mul(w, h);
  const size_t bytes_per_sample = out.bit_depth >= 16 ? size_t(out.bit_depth / 8) : 1;
  if (w > size_t(INT32_MAX) || h > size_t(INT32_MAX)) return {kSaturated, kSaturated};
  const size_t file = passes_encoded_size_bound(int(w), int(h), out);
  switch (out.format) {
    case ImageFormat::png:
      // The bands, deflated in parallel, then the file assembled from them (the freed bands'
      // memory may stay with the allocator); per thread a band's workspace and zlib's state.
      return {saturating_sum(saturating_mul(2, file), saturating_mul(threads, size_t{2} << 20)),
              file};
    case ImageFormat::tiff:
      // The quantised image, and the file (written into the answer's reserved string).
      return {saturating_sum(saturating_mul(saturating_mul(pixels, 4), bytes_per_sample), file),
              file};
    case ImageFormat::jpeg:
      return {saturating_sum(saturating_mul(pixels, 3), file), file};
    case ImageFormat::exr:
      // The writer converts the rows it is handed (4 MiB at a time) to its pixel type.
      return {saturating_sum(file, size_t{16} << 20), file};
    case ImageFormat::webp:
      // The quantised RGBA (4 B a pixel), libwebp's ARGB picture (4 B, plus YUVA 2.5 B when
      // lossy) and its encoder's working buffers (VP8L's hash chain, backward references and
      // transform images), estimated at 24 B a pixel from libwebp's structures, not measured;
      // and the file.
      return {saturating_sum(saturating_mul(pixels, 4 + 4 + 24), file), file};
  }
  return {0, 0};
}

std::string image_path(const ImageSettings& im) {
  if (im.region) return "/image/region";
  return im.width >= im.height ? "/image/width" : "/image/height";
}

std::string human_bytes(size_t bytes) {
  char buf[64];
  if (bytes >= (size_t{1} << 30)) {
    std::snprintf(buf, sizeof buf, "%.1f GiB", double(bytes) / double(size_t{1} << 30));
  } else {
    std::snprintf(buf, sizeof buf, "%.1f MiB", double(bytes) / double(size_t{1} << 20));
  }
  return buf;
}

// One evaluation of the phases; `unsplit` (an object index) and `encoding` are what-ifs used to
// find the field that makes a request too large.
struct Evaluation {
  size_t bytes = 0;
  RequestCost cost;
  std::vector<ObjectCost> objects;
  size_t image = 0, tiles = 0, encoder = 0, answer = 0;
  size_t parse = 0, scene = 0;
  // Which phase is the peak, for attribution.
  enum class Phase { parse, shade, render, encode, answer, send, validate } phase = Phase::parse;
};

Evaluation evaluate(const Scene& scene, const CostInputs& in, Work work,
                    std::optional<size_t> unsplit, std::optional<VertexEncoding> encoding) {
  Evaluation e;
  const size_t threads =
      size_t(in.threads > 0 ? in.threads : tbb::this_task_arena::max_concurrency());
  const Context ctx{scene, work, work == Work::render, threads};
  e.parse = in.parse_bytes;

  // The scene's own bytes: objects, lights, distinct file buffers.
  e.scene = saturating_sum(saturating_mul(scene.lights.size(), 256),
                           saturating_mul(scene.materials.size(), 256), 4096);
  std::vector<const char*> buffers;
  for (const Object& o : scene.objects) {
    if (const auto* f = std::get_if<FileGeometry>(&o.geometry)) {
      std::vector<const SharedBytes*> bytes = {&f->data, &f->mtl};
      for (const auto& [name, b] : f->resources) bytes.push_back(&b);
      for (const SharedBytes* b : bytes) {
        if (b->empty() || std::find(buffers.begin(), buffers.end(), b->data()) != buffers.end())
          continue;
        buffers.push_back(b->data());
        e.scene = saturating_add(e.scene, b->size());
      }
    }
  }

  const VertexEncoding enc = encoding.value_or(scene.vertex_encoding);
  size_t shaded = 0, transient = 0, render = 0;
  e.objects.reserve(scene.objects.size());
  CancelPoll poll(64);
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    poll.tick();
    ObjectCost c = object_cost(ctx, scene.objects[i], i, enc, unsplit && *unsplit == i);
    e.scene = saturating_add(e.scene, c.scene);
    shaded = saturating_add(shaded, c.shaded);
    transient = std::max(transient, c.transient);
    render = saturating_add(render, c.render);
    e.answer = saturating_add(e.answer, c.answer);
    e.cost.shaded_vertices = saturating_add(e.cost.shaded_vertices, c.vertices);
    e.cost.triangles = saturating_add(e.cost.triangles, c.triangles);
    e.objects.push_back(std::move(c));
  }
  // Several views (views, or a turntable before it is expanded) render one after the other:
  // one view's image, tiles and encoder at a time, the answer holding every view's file.
  const std::vector<ImageSettings> images = view_images(scene);
  const ImageSettings* largest = &images[0];
  for (const ImageSettings& im : images) {
    e.cost.pixels = saturating_add(e.cost.pixels, image_pixels(im));
    e.cost.rays = saturating_add(e.cost.rays,
                                 saturating_mul(image_pixels(im), size_t(std::max(1, im.samples))));
    if (saturating_mul(image_pixels(im), size_t(std::max(1, im.samples))) >
        saturating_mul(image_pixels(*largest), size_t(std::max(1, largest->samples))))
      largest = &im;
  }

  const size_t base = saturating_add(e.parse, e.scene);
  size_t peak = base;
  e.phase = Evaluation::Phase::parse;
  const auto phase = [&](size_t bytes, Evaluation::Phase p) {
    if (bytes > peak) peak = bytes, e.phase = p;
  };
  if (work == Work::validate) {
    e.answer = scene_json_bound(scene);
    phase(saturating_add(base, e.answer), Evaluation::Phase::validate);
    phase(saturating_sum(e.parse, e.answer, e.answer), Evaluation::Phase::send);
  } else {
    phase(saturating_sum(base, shaded, transient), Evaluation::Phase::shade);
    if (work == Work::render) {
      const OutputSettings out = in.output.value_or(scene.output);
      e.image = saturating_mul(image_pixels(*largest), 16);
      e.tiles = saturating_mul(saturating_mul(threads, 256),
                               saturating_mul(size_t(std::max(1, largest->samples)), kTileSample));
      const auto [encoder, file] = encoder_bytes(*largest, out, threads);
      e.encoder = encoder;
      e.answer = file;
      // output.passes: float planes alive from the render to the file, the frame's hits while
      // they are made, the encoder's copy of their samples (api/pass_encoder.h).
      const auto [pw, ph] = image_size(*largest);
      const PassBytes pass =
          pass_bytes(int(std::min<size_t>(pw, INT32_MAX)), int(std::min<size_t>(ph, INT32_MAX)),
                     largest->samples, out);
      e.image = saturating_sum(e.image, pass.planes);
      e.encoder = saturating_sum(e.encoder, pass.encoder);
      // The views' files made so far (all but the one being made, at most), and at the end
      // their copy into the multipart or APNG answer.
      size_t files = 0;
      if (images.size() > 1)
        for (const ImageSettings& im : images)
          files = saturating_add(files, encoder_bytes(im, out, threads).second);
      e.answer = std::max(e.answer, files);
      phase(saturating_sum(base, shaded, render, e.image, e.tiles, pass.hits, files),
            Evaluation::Phase::render);
      phase(saturating_sum(base, e.image, e.encoder, files), Evaluation::Phase::encode);
      phase(saturating_sum(base, shaded, render, files, files), Evaluation::Phase::encode);
    } else {
      // The document's own bytes (a GLB's header, asset, scene and camera: under 2 KiB).
      e.answer = saturating_add(e.answer, scene.vertex_format == VertexFormat::glb ? 2048 : 64);
      phase(saturating_sum(base, shaded, e.answer), Evaluation::Phase::answer);
      // The server's gzip copy of the answer (deflateBound: a little over the input).
      phase(saturating_sum(e.parse, e.answer, e.answer, e.answer / 256), Evaluation::Phase::send);
    }
  }
  e.bytes = peak;
  e.cost.bytes = peak;
  e.cost.answer_bytes = e.answer;
  return e;
}

Evaluation evaluate(const Scene& scene, const CostInputs& in, std::optional<size_t> unsplit = {},
                    std::optional<VertexEncoding> encoding = {}) {
  if (in.work != Work::unknown) return evaluate(scene, in, in.work, unsplit, encoding);
  Evaluation r = evaluate(scene, in, Work::render, unsplit, encoding);
  Evaluation v = evaluate(scene, in, Work::vertex_colors, unsplit, encoding);
  return r.bytes >= v.bytes ? std::move(r) : std::move(v);
}

// The share of the peak phase each part has; the largest names the path.
void attribute(const Scene& scene, const CostInputs& in, Evaluation& e, size_t budget) {
  using Phase = Evaluation::Phase;
  struct Share {
    size_t bytes;
    std::string path;
    std::string what;
    std::optional<size_t> object;
  };
  std::vector<Share> shares;
  shares.push_back({e.parse, "", "the body and its parsed JSON", std::nullopt});
  const bool shaded =
      e.phase == Phase::shade || e.phase == Phase::render || e.phase == Phase::answer;
  for (size_t i = 0; i < e.objects.size(); ++i) {
    const ObjectCost& c = e.objects[i];
    // The send phase holds only the body and the answer (and its gzip copy).
    size_t b = e.phase == Phase::send ? saturating_mul(2, c.answer) : c.scene;
    if (shaded) b = saturating_add(b, c.shaded);
    if (e.phase == Phase::shade) b = saturating_add(b, c.transient);
    if (e.phase == Phase::render) b = saturating_add(b, c.render);
    if (e.phase == Phase::answer) b = saturating_add(b, c.answer);
    shares.push_back({b, c.size_path,
                      c.label + " of " + std::to_string(c.triangles) + " triangles, " +
                          std::to_string(c.vertices) + " shaded vertices",
                      i});
  }
  if (e.phase == Phase::render || e.phase == Phase::encode) {
    const size_t b = saturating_sum(e.image, e.phase == Phase::render ? e.tiles : e.encoder);
    if (!scene.views.empty() || scene.turntable) {
      shares.push_back({saturating_add(b, e.answer),
                        scene.views.empty() ? "/turntable/frames" : "/views",
                        "the images of " + std::to_string(e.cost.pixels) + " pixels of every view",
                        std::nullopt});
    }
    shares.push_back({b, image_path(scene.image),
                      "the image of " + std::to_string(e.cost.pixels) + " pixels", std::nullopt});
  }
  if (e.phase == Phase::validate || e.phase == Phase::send) {
    if (in.work == Work::validate)
      shares.push_back({e.answer, "", "the canonical scene answer", std::nullopt});
  }
  const Share* top = &shares[0];
  for (const Share& s : shares)
    if (s.bytes > top->bytes) top = &s;
  e.cost.path = top->path;
  e.cost.what = top->what;
  if (!top->object) return;
  const ObjectCost& c = e.objects[*top->object];
  // The normals split is the cause when the request fits without it.
  if (c.split != Split::none && !c.split_path.empty() &&
      evaluate(scene, in, *top->object).bytes <= budget) {
    e.cost.path = c.split_path;
    e.cost.what = c.label + " whose normals split it into up to " + std::to_string(c.vertices) +
                  " vertices (3 per triangle)";
    return;
  }
  // The per-vertex answer as JSON text is the cause when base64 would fit.
  if (in.work != Work::render && in.work != Work::validate &&
      scene.vertex_encoding == VertexEncoding::json &&
      evaluate(scene, in, std::nullopt, VertexEncoding::base64_f32).bytes <= budget) {
    e.cost.path = "/vertex_output/encoding";
    e.cost.what = "the per-vertex answer as JSON numbers (base64-f32 is about a third of it)";
  }
}

}  // namespace

size_t primitive_vertex_count(const Primitive& primitive) {
  struct Count {
    size_t operator()(const Sphere& s) const {
      if (s.segments < 3 || s.rings < 2) return 0;
      return saturating_add(2, saturating_mul(size_t(s.segments), size_t(s.rings) - 1));
    }
    size_t operator()(const Torus& t) const {
      if (t.segments < 3 || t.rings < 3) return 0;
      return saturating_mul(size_t(t.segments), size_t(t.rings));
    }
    size_t operator()(const Cylinder& c) const {
      if (c.segments < 3) return 0;
      const size_t seg = size_t(c.segments);
      return saturating_add(saturating_mul(2, seg), c.caps ? saturating_mul(2, seg + 1) : 0);
    }
    size_t operator()(const Cone& c) const {
      if (c.segments < 3) return 0;
      const size_t seg = size_t(c.segments);
      return saturating_add(saturating_mul(2, seg), c.caps ? seg + 1 : 0);
    }
    size_t grid(glm::ivec2 r) const {
      if (r.x < 1 || r.y < 1) return 0;
      return saturating_mul(size_t(r.x) + 1, size_t(r.y) + 1);
    }
    size_t operator()(const Plane& p) const { return grid(p.resolution); }
    size_t operator()(const Box&) const { return 24; }
    size_t operator()(const FunctionSurface& f) const { return grid(f.resolution); }
  };
  return std::visit(Count{}, primitive);
}

size_t glb_object_bytes(size_t name_bytes, size_t vertices, size_t triangles) {
  // A name's bytes escape to at most 6 each (\u001f; invalid UTF-8: 3, U+FFFD).
  const size_t name = saturating_add(saturating_mul(6, name_bytes), 16);
  const size_t json = saturating_add(6144, saturating_mul(4, name));
  return saturating_sum(saturating_mul(68, vertices), saturating_mul(24, triangles),
                        saturating_mul(3, json));
}

size_t vertex_answer_bytes(const VertexAnswerShape& s) {
  const size_t v = s.vertices;
  // {"name":"...","vertex_count":N ... },
  size_t bytes = saturating_sum(64, saturating_mul(6, s.name_bytes), digits(v));
  const auto base64 = [](size_t raw) {
    return saturating_sum(24, saturating_mul(4, saturating_add(raw, 2) / 3));
  };
  const auto array = [&](size_t numbers, size_t json_bytes_each) {
    if (s.encoding != VertexEncoding::json) return base64(saturating_mul(numbers, 4));
    return saturating_sum(24, saturating_mul(numbers, json_bytes_each));
  };
  // Floats (shortest round trip: at most 9 significant digits, fixed or scientific, whichever
  // is shorter): a sign, 9 digits, a point and a 2-digit exponent, 15 characters (-1.23456789e-05),
  // 14 without the sign (clamped colours). Plus the comma. A constant alpha is its own text.
  const auto colors = [&](std::optional<float> alpha) {
    if (s.encoding == VertexEncoding::base64_unorm8) return base64(saturating_mul(4, v));
    if (s.encoding == VertexEncoding::base64_f32 || !alpha) return array(saturating_mul(4, v), 15);
    char buf[32];
    const size_t alpha_bytes = size_t(std::to_chars(buf, buf + sizeof buf, *alpha).ptr - buf) + 1;
    return saturating_sum(array(saturating_mul(3, v), 15), saturating_mul(v, alpha_bytes));
  };
  const auto want = [&](VertexField f) { return s.fields.has(f); };
  if (want(VertexField::colors)) bytes = saturating_add(bytes, colors(s.alpha));
  if (s.two_side && want(VertexField::back_colors))
    bytes = saturating_add(bytes, colors(s.back_alpha));
  if (s.geometry) {
    if (want(VertexField::positions))
      bytes = saturating_add(bytes, array(saturating_mul(3, v), 16));
    if (want(VertexField::normals)) bytes = saturating_add(bytes, array(saturating_mul(3, v), 16));
    if (want(VertexField::indices))
      bytes = saturating_add(bytes,
                             array(saturating_mul(3, s.triangles), digits(v > 0 ? v - 1 : 0) + 1));
    if (s.source && want(VertexField::source_vertex))
      bytes =
          saturating_add(bytes, array(v, digits(s.source_limit > 0 ? s.source_limit - 1 : 0) + 1));
  }
  return bytes;
}

size_t json_string_bytes(std::string_view s) {
  // Each byte becomes at most: 1 (plain), 2 (" \ and the short escapes), 6 (\u00XX control
  // characters), 3 (a byte of invalid UTF-8 replaced by U+FFFD; valid multi-byte stays 1 each).
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  size_t extra = 0;
  size_t i = 0;
  while (i < s.size()) {
    const size_t end = std::min(s.size(), i + 255);
    uint8_t control = 0, quote = 0, high = 0;  // per block of 255: no overflow; vectorised
    for (size_t k = i; k < end; ++k) {
      const unsigned char c = p[k];
      control += c < 0x20;
      quote += (c == '"') | (c == '\\');
      high += c >= 0x80;
    }
    extra += 5 * size_t(control) + quote + 2 * size_t(high);
    i = end;
  }
  return saturating_sum(s.size(), extra, 2);
}

size_t json_parse_bytes(std::string_view body, bool padded, size_t budget) {
  const size_t n = body.size();
  const size_t copy = padded ? 0 : saturating_add(n, 64);
  // What simdjson allocates for a body of n bytes (dom::parser::allocate): structural indexes
  // (uint32 per byte), tape (uint64 per byte), string buffer (5/3 of a byte per byte).
  const size_t structural_capacity = saturating_add(round_up(n, 64), 9);
  const size_t tape_capacity = round_up(saturating_add(n, 3), 64);
  const size_t string_capacity = round_up(saturating_add(saturating_mul(5, n) / 3, 64), 64);
  const size_t plain = saturating_sum(copy, saturating_mul(4, structural_capacity),
                                      saturating_mul(8, tape_capacity), string_capacity, 65536);
  if (plain <= budget) return plain;
  // Only what the body can make resident: a base64 mesh of 200 MB touches its copy and string
  // buffer, not a tape entry per byte.
  const JsonShape shape = json_shape(body);
  const size_t structurals =
      std::min(structural_capacity, saturating_sum(shape.opens, shape.closes, shape.starts, 64));
  const size_t tape = std::min(tape_capacity, saturating_add(saturating_mul(2, shape.opens), 72));
  const size_t strings =
      shape.quotes == 0 ? 64
                        : std::min(string_capacity,
                                   saturating_sum(n, saturating_mul(5, shape.quotes / 2 + 1), 64));
  return saturating_sum(copy, saturating_mul(4, structurals), saturating_mul(8, tape), strings,
                        65536);
}

size_t json_parsed_bytes(size_t body_size, bool padded, size_t structurals, size_t tape_entries) {
  const size_t n = body_size;
  const size_t copy = padded ? 0 : saturating_add(n, 64);
  const size_t string_capacity = round_up(saturating_add(saturating_mul(5, n) / 3, 64), 64);
  const size_t strings =
      std::min(string_capacity, saturating_sum(n, saturating_mul(3, structurals), 64));
  return saturating_sum(copy, saturating_mul(4, saturating_add(structurals, 64)),
                        saturating_mul(8, saturating_add(tape_entries, 64)), strings, 65536);
}

std::optional<ApiError> check_body_cost(std::string_view body, bool padded, const Limits& limits,
                                        size_t& parse_bytes) {
  const size_t budget = limits.max_request_memory;
  // The body itself counts too: the DOM's bound must fit in what it leaves (else a scan).
  const size_t left = budget > body.size() ? budget - body.size() : 0;
  parse_bytes = saturating_add(body.size(), json_parse_bytes(body, padded, left));
  if (parse_bytes <= budget) return std::nullopt;
  return too_large("", "parsing this body of " + std::to_string(body.size()) +
                           " bytes would need about " + human_bytes(parse_bytes) +
                           ", over the per-request memory budget of " + human_bytes(budget) +
                           " (max_request_memory)");
}

RequestCost estimate_request(const Scene& scene, const CostInputs& inputs) {
  Evaluation e = evaluate(scene, inputs);
  attribute(scene, inputs, e, SIZE_MAX);
  return e.cost;
}

std::optional<ApiError> check_request_cost(const Scene& scene, const CostInputs& inputs,
                                           const Limits& limits) {
  Evaluation e = evaluate(scene, inputs);
  // Shaded vertices against max_vertices (validate shades nothing: the parser's input count is
  // its limit). The object that brings the request over it is named; its normals field when the
  // split is what does it.
  if (inputs.work != Work::validate && e.cost.shaded_vertices > limits.max_vertices) {
    size_t total = 0;
    for (size_t i = 0; i < e.objects.size(); ++i) {
      const ObjectCost& c = e.objects[i];
      if (saturating_add(total, c.vertices) > limits.max_vertices) {
        const bool split = c.split != Split::none && !c.split_path.empty() &&
                           saturating_add(total, c.unsplit_vertices) <= limits.max_vertices;
        const std::string how = split ? " (its normals split vertices: up to 3 per triangle, " +
                                            std::to_string(c.triangles) + " triangles)"
                                      : "";
        return too_large(split ? c.split_path : c.size_path,
                         "this " + c.label + " makes up to " + std::to_string(c.vertices) +
                             " shaded vertices" + how + ", which brings the request to " +
                             std::to_string(saturating_add(total, c.vertices)) +
                             ", over the limit of " + std::to_string(limits.max_vertices) +
                             " vertices");
      }
      total = saturating_add(total, c.vertices);
    }
  }
  if ((inputs.work == Work::render || inputs.work == Work::unknown) &&
      (!scene.views.empty() || scene.turntable) && e.cost.pixels > limits.max_view_pixels) {
    return too_large(scene.views.empty() ? "/turntable/frames" : "/views",
                     "the views make " + std::to_string(e.cost.pixels) +
                         " pixels together, over the limit of " +
                         std::to_string(limits.max_view_pixels));
  }
  if (e.bytes <= limits.max_request_memory) return std::nullopt;
  attribute(scene, inputs, e, limits.max_request_memory);
  return too_large(e.cost.path, "the request would need about " + human_bytes(e.bytes) +
                                    " of memory, over the per-request budget of " +
                                    human_bytes(limits.max_request_memory) +
                                    " (max_request_memory); the largest part: " + e.cost.what);
}

}  // namespace lightcast::api
