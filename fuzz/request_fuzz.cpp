// The whole request path under small limits (a 64x64 image, 10k triangles, 8 lights): the input
// is a request body, rendered (parse, load files, normals, BVH, trace, shade, encode) and lit
// per vertex, as POST /v1/render and /v1/vertex-colors compute them.
#include <tbb/global_control.h>

#include "fuzz/fuzz_common.h"

using namespace lightcast;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // One thread: the same work for the same input, and the other cores for other fuzzers.
  static tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
  static const api::Limits limits = fuzz::small_limits();
  const std::string_view body = fuzz::as_text(data, size);
  const api::Answer rendered = api::render_request(body, limits);
  fuzz::check_answer(rendered, "render_request");
  const api::Answer lit = api::vertex_colors_request(body, limits);
  fuzz::check_answer(lit, "vertex_colors_request");
  return 0;
}
