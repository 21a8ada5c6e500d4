// Admission by cost: what a request will make, estimated from the parsed scene before any of it
// is made, checked against the limits (413 too_large with the JSON Pointer of what makes it big).
//
// Counts (checked against Limits): shaded vertices, the vertices the request really lights, all
// objects together, against max_vertices: a mesh's or file's own vertices in modes that keep them
// (given, smooth, analytic), 3 per triangle where vertices are split (faceted exactly; crease
// angles and smoothing groups at most that), a primitive's from its parameters. (Triangles,
// pixels, samples, lights, objects and pieces from files keep their own limits, checked by the
// parser and the loaders.)
//
// Bytes (checked against max_request_memory): an upper bound of the request's peak resident
// memory above the process's own, the largest of the sums of what is alive in each phase:
//   parse      P = body + its DOM (json_parse_bytes before parsing, json_parsed_bytes after);
//                  alive throughout (the pool keeps the parser's buffers)
//   scene      S = the objects' arrays as parsed (mesh arrays, smoothing groups), loaded file
//                  meshes with their vertex maps, each distinct file buffer once, 1 KiB an object
//   shade      P + S + sum shaded(o) + max transient(o)
//   render     P + S + sum shaded(o) + sum render(o) + 16 B a pixel + tiles
//   encode     P + S + 16 B a pixel + encoder
//   answer     P + S + sum shaded(o) + answer                             (vertex-colors)
//   validate   P + S + answer                                             (the canonical scene)
//   send       P + answer + its gzip copy (the server's, sized deflateBound)   (JSON answers)
// Per object, with V its vertices (the tessellation's for a primitive), T its triangles and V' its
// shaded vertices as above (in bytes):
//   shaded(o)    V' x (12 position + 12 normal + 4 source + [16 mesh colour] + 12 eye position
//                + 12 eye normal + 16 colour [+16 back colour] [+28 (+28 back) separate specular
//                parts]) + 12 T; colours only where lit (not for a render's Phong objects)
//   transient(o) the normals stage: 12 T index copy (faceted), 4 V (smooth), 36 T + 8 V + 16 V'
//                [+4 T area, +12 T angle weights] (splits); a primitive's tessellation 24 V + 12 T
//                alive while it is shaded (analytic: only its 12 T index copy)
//   render(o)    [12 V' clip coordinates: two-sided, culling, screen interpolation] + V' + 2 T
//                facing and culling bytes + 16 T kept indices or quads + 120 T Embree BVH + 8 KiB
//                (Embree 3.13 at build quality low: 100-112 B per triangle, or per quad where
//                triangles pair up, measured peak)
//   tiles        threads x 256 x samples x 108 (hit, colour, Phong record per sample)
//   answer       vertex-colors: JSON numbers at most 15 B (colours; a constant alpha its own
//                text), 16 B (positions, normals), digits + 1 (indices, source vertices), base64
//                16/3 B a number; as a GLB glb_object_bytes; validate: scene_json_bound
//                (api/scene_dump.h)
//   encoder      the file (encoded_size_bound, api/image_encoder.h: incompressible data, stored)
//                twice for png (bands, file) + 2 MiB a thread, plus the quantised pixels for tiff
//                and jpeg, plus 16 MiB of converted rows for exr
// Measured against peak RSS (2M-8M triangle meshes as base64 and JSON numbers, primitives,
// faceted normals, 4096^2 images with 16 samples in every format): the estimate is 1.06x-1.8x
// of the real peak. Looser by nature: crease angles and smoothing groups (3 vertices a
// triangle; real splits are usually far fewer: up to 5x), geometry the view frustum culls
// (counted whole in the BVH: 3x for a surface mostly out of view), JSON answers of round
// numbers (a flat grid's "0.5" is 4 characters of the 16 counted: 2.2x).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "api/api_error.h"
#include "api/limits.h"
#include "core/scene.h"

namespace lightcast::api {

// What a request computes, which decides what its estimate covers. `unknown` covers both render
// and vertex-colors (the larger of the two), for callers that parse before they know.
enum class Work { unknown, validate, render, vertex_colors };

// An upper bound of the bytes resident for parsing `body` with simdjson's DOM: the padded copy
// (unless `padded`), the structural index (4 B per structural character or value), the tape
// (8 B per entry, at most two per value) and the string buffer (each string's bytes + 5). Only
// scans the body (a vectorised count of separators and quotes) when the plain bound from its
// size, about 14 B per byte, would be over `budget`.
size_t json_parse_bytes(std::string_view body, bool padded, size_t budget = 0);

// What a parse made resident, from simdjson's own counts after it (a tighter figure than the
// bound above, for the rest of the request's estimate and for the parser pool): the copy
// (unless padded), 4 B a structural, 8 B a tape entry, the strings (their bytes, at most the
// body's less its structural bytes and closing quotes, and 5 B each, at most one a structural).
size_t json_parsed_bytes(size_t body_size, bool padded, size_t structurals, size_t tape_entries);

struct RequestCost {
  size_t bytes = 0;            // the estimated peak (the largest phase)
  size_t shaded_vertices = 0;  // upper bound, all objects
  size_t triangles = 0;        // all objects (after tessellation)
  size_t pixels = 0;           // of the answer image (the region's)
  size_t rays = 0;             // pixels x samples
  size_t answer_bytes = 0;     // upper bound of the answer body (JSON answers, encoded image)
  // Where to point a 413 for the bytes: the field that makes the largest share of the peak.
  std::string path;
  std::string what;  // that share in words, for the message
};

struct CostInputs {
  Work work = Work::unknown;
  size_t parse_bytes = 0;  // body + DOM (json_parse_bytes + the body itself)
  // The output the image is encoded to (render_scene's default format applied).
  std::optional<OutputSettings> output;
  // Threads that may run the request (tile buffers per thread); 0: the current arena's.
  int threads = 0;
};

RequestCost estimate_request(const Scene& scene, const CostInputs& inputs);

// 413 too_large when the request's shaded vertices are over limits.max_vertices or its estimated
// bytes over limits.max_request_memory, with the JSON Pointer of the cause; else nullopt.
std::optional<ApiError> check_request_cost(const Scene& scene, const CostInputs& inputs,
                                           const Limits& limits);

// 413 too_large (path "") when the body alone, with its DOM, is over limits.max_request_memory.
// Writes the bytes the parse costs (body included) to `parse_bytes`.
std::optional<ApiError> check_body_cost(std::string_view body, bool padded, const Limits& limits,
                                        size_t& parse_bytes);

// Vertices and triangles a primitive's tessellation makes, computed from its parameters
// (saturating; 0 for counts the tessellator refuses), as core/primitives.cpp makes them.
size_t primitive_vertex_count(const Primitive& primitive);

// Upper bound of the bytes of one object's entry in the per-vertex answer
// (api/vertex_colors_answer.h) for `vertices` shaded vertices of `triangles` triangles.
struct VertexAnswerShape {
  size_t name_bytes = 0;
  size_t vertices = 0, triangles = 0;
  size_t source_limit = 0;  // source_vertex values are below this (input vertices)
  bool geometry = false;    // positions, normals, indices written (vertex set changed)
  bool source = false;      // source_vertex written
  bool two_side = false;
  VertexEncoding encoding = VertexEncoding::json;
  VertexFields fields = VertexFields::all();  // the arrays asked for (of those written)
  // The colours' alpha when every vertex has the same (the material's diffuse alpha, unless
  // glColorMaterial tracks per-vertex colours into the diffuse): its text's length is exact.
  std::optional<float> alpha, back_alpha;
};
size_t vertex_answer_bytes(const VertexAnswerShape& shape);

// Upper bound of the bytes one object adds to the per-vertex answer as a GLB
// (api/glb_answer.h), with its name of `name_bytes`: BIN data of 12 B positions, 12 B normals
// and 16 B colours a vertex, twice the normals and colours and 12 B indices a triangle twice
// (two_side's back primitive); its JSON (node, mesh, materials, accessors, buffer views: at
// most 6 KiB and the name 4 times, escaped) three times over, as the writer assembles it.
size_t glb_object_bytes(size_t name_bytes, size_t vertices, size_t triangles);

// Bytes of `s` as a JSON string (quotes included) written with nlohmann's escaping and invalid
// UTF-8 replaced by U+FFFD: an upper bound computed in one pass.
size_t json_string_bytes(std::string_view s);

}  // namespace lightcast::api
