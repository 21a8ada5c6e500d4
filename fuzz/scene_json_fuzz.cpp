// The scene JSON parser with validation: the whole input is a request body, as POST /v1/validate
// and the first step of every other request read it (api/requests.h). A scene it accepts must
// round-trip through its canonical dump (api/scene_dump.h): parse_scene(scene_json(s)) is s,
// which the dump of the second parse shows byte for byte.
#include <string>

#include "api/scene_dump.h"
#include "api/scene_parser.h"
#include "fuzz/fuzz_common.h"

using namespace lightcast;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const api::Limits limits = fuzz::small_limits();
  const std::string_view body = fuzz::as_text(data, size);
  // As the CLI reads it: the input's own bytes, unpadded (ASan sees any read past the end).
  const api::Answer validated = api::validate_request(body, limits);
  fuzz::check_answer(validated, "validate_request");

  if (validated.ok()) {
    auto first = api::parse_scene(body, limits);
    const Scene* scene = std::get_if<Scene>(&first);
    if (!scene) fuzz::fail("parse_scene refused what validate_request accepted");
    const std::string dump = api::scene_json(*scene);
    auto second = api::parse_scene(dump, limits);
    if (const auto* error = std::get_if<api::ApiError>(&second))
      fuzz::fail("the canonical dump does not parse: " + error->message + " at " + error->path +
                 "\n" + dump);
    const std::string again = api::scene_json(std::get<Scene>(second));
    if (again != dump)
      fuzz::fail("the canonical dump does not round-trip:\n" + dump + "\n" + again);
  }

  // As the server reads it: in a buffer with the parser's padding, parsed where it lies; model
  // files given inline are loaded too.
  std::string padded;
  padded.reserve(size + api::kBodyPadding);
  padded.assign(body);
  auto parsed = api::parse_request(api::RequestBody{padded, true}, limits);
  if (const auto* error = std::get_if<api::ApiError>(&parsed)) {
    fuzz::check_error(*error, "parse_request");
    return 0;
  }
  // The same parser in both: what one finds malformed or invalid, so does the other (413s
  // may differ, the two estimate different work).
  if (validated.status == 400 || validated.status == 422)
    fuzz::fail("parse_request accepted what validate_request refused: " + validated.body);
  return 0;
}
