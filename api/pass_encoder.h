// output.passes to file bytes: which formats carry which passes, and how (docs/API.md).
//
//   exr   every pass listed, in one file, one channel set each, in the listed order:
//         color R G B A; depth Z (OpenEXR's name for depth); distance "distance"; normal N.X N.Y
//         N.Z; object_id "id". Half or float as bit_depth says, except id, always float32 (exact:
//         object counts stay far below 2^24).
//   png   one pass: color as encode_image() writes it; depth 16-bit grey, round(depth * 65535);
//   tiff  object_id 16-bit grey, the id itself (at most 65535 objects); normal RGB at bit_depth,
//         n * 0.5 + 0.5 quantised (the common normal-map convention: background (0, 0, 0)
//         becomes mid grey). distance has no bounded integer form: refused (422), use exr.
//   jpeg  color only.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "core/image.h"
#include "core/render_passes.h"
#include "core/scene.h"

namespace lightcast::api {

// The wire names, in Pass order.
inline constexpr std::string_view kPassNames[] = {"color", "depth", "distance", "normal",
                                                  "object_id"};
inline std::string_view pass_name(Pass p) {
  return kPassNames[static_cast<size_t>(p)];
}

// Whether the output is today's colour image alone (then encode_image() writes it).
bool colour_only(const OutputSettings& output);

// Why the passes cannot be written in the output's format: the JSON Pointer of the pass
// (/output/passes/<i>), the status (422) and the message. `objects`: the scene's objects after
// file expansion (object_id in png/tiff holds at most 65535); 0 when not known yet.
struct PassProblem {
  int status = 422;
  std::string pointer;
  std::string message;
};
std::optional<PassProblem> check_passes(const OutputSettings& output, size_t objects = 0);

// The file of `color` and `passes` (rendered for `output.passes`). Throws std::runtime_error
// when check_passes() refuses the output, or an encoder fails.
std::string encode_passes(const Image& color, const PassImages& passes,
                          const OutputSettings& output);

// An upper bound of encode_passes()'s size (encoded_size_bound() for colour only).
size_t passes_encoded_size_bound(int width, int height, const OutputSettings& output);

// Memory the passes of a width x height frame of `samples` samples need beyond the colour
// image (api/request_cost.cpp): the float planes (alive until the file is written), the frame's
// hits kept while the planes are made, and the encoder's copy of the samples (besides the file,
// passes_encoded_size_bound). All 0 for colour only.
struct PassBytes {
  size_t planes = 0, hits = 0, encoder = 0;
};
PassBytes pass_bytes(int width, int height, int samples, const OutputSettings& output);

}  // namespace lightcast::api
