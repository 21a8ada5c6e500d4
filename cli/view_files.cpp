#include "cli/view_files.h"

namespace lightcast::cli {

std::string view_file_name(const std::string& path, size_t index) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash + 1);
  const size_t stem = has_ext ? dot : path.size();
  std::string name(path, 0, stem);
  name += '-';
  name += std::to_string(index);
  name.append(path, stem, std::string::npos);
  return name;
}

std::vector<std::string_view> mixed_part_bodies(std::string_view content_type,
                                                std::string_view body) {
  constexpr std::string_view kKey = "boundary=";
  if (content_type.substr(0, 16) != "multipart/mixed;") return {};
  const size_t at = content_type.find(kKey);
  if (at == std::string_view::npos) return {};
  const std::string delimiter = "--" + std::string(content_type.substr(at + kKey.size()));
  std::vector<std::string_view> bodies;
  size_t pos = body.find(delimiter);
  while (pos != std::string_view::npos) {
    const size_t line_end = body.find("\r\n", pos);
    if (body.substr(pos + delimiter.size(), 2) == "--" || line_end == std::string_view::npos) break;
    const size_t start = body.find("\r\n\r\n", line_end);  // the end of the part's headers
    if (start == std::string_view::npos) break;
    const size_t next = body.find("\r\n" + delimiter, start + 4);
    if (next == std::string_view::npos) break;
    bodies.push_back(body.substr(start + 4, next - start - 4));
    pos = next + 2;
  }
  return bodies;
}

}  // namespace lightcast::cli
