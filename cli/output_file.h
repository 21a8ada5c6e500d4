// Writing an answer so that a failure never leaves a partial file behind.
#pragma once

#include <string>
#include <string_view>

namespace lightcast::cli {

// Writes to a temporary file beside `path`, then renames it over `path`.
bool write_file_atomically(const std::string& path, std::string_view data, std::string& error);

}  // namespace lightcast::cli
