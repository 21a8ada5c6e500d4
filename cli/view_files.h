// A render with several views from the command line: the multipart/mixed answer's images, each
// to its own file named after -o with the view's index before the extension (out.png:
// out-0.png, out-1.png, ...). An animated answer (output.animated) is one file, -o itself.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace lightcast::cli {

// The file of view `index` for output path `path`: "-<index>" before the extension.
std::string view_file_name(const std::string& path, size_t index);

// The bodies of a multipart/mixed answer as api/multipart_mixed.h writes it (`content_type` its
// Content-Type, with the boundary). Empty when it is not one.
std::vector<std::string_view> mixed_part_bodies(std::string_view content_type,
                                                std::string_view body);

}  // namespace lightcast::cli
