// The OBJ loader with an MTL library: the input is the OBJ text, then, after a line "#MTL", the
// MTL text (no such line: no MTL given).
#include "fuzz/fuzz_common.h"

using namespace lightcast;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view input = fuzz::as_text(data, size);
  io::LoadOptions options = fuzz::small_load_options(size);
  std::string_view obj = input;
  constexpr std::string_view kSplit = "\n#MTL\n";
  if (const size_t at = input.find(kSplit); at != std::string_view::npos) {
    obj = input.substr(0, at + 1);
    options.mtl = input.substr(at + kSplit.size());
  }
  fuzz::load_and_check([&] { return io::load_obj(obj, options); }, options);
  return 0;
}
