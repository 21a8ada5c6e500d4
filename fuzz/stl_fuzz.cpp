// The STL reader: the input is the file's bytes (ASCII or binary).
#include "fuzz/fuzz_common.h"

using namespace lightcast;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes = fuzz::as_text(data, size);
  const io::LoadOptions options = fuzz::small_load_options(size);
  fuzz::load_and_check([&] { return io::load_stl(bytes, options); }, options);
  return 0;
}
