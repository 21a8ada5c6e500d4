#include "server/playground.h"

#include <array>
#include <utility>

#include "server/playground_files.h"

namespace lightcast::server {

std::string content_type_for(std::string_view file_name) {
  // The page's kinds of file (tests/server/playground_http_test.cpp refuses others; a PNG would
  // not even reach the image's build, .dockerignore leaves PNGs out).
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 5> kTypes = {{
      {".html", "text/html; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".json", "application/json"},
      {".svg", "image/svg+xml"},
  }};
  const size_t dot = file_name.rfind('.');
  const size_t slash = file_name.rfind('/');
  if (dot != std::string_view::npos && (slash == std::string_view::npos || dot > slash)) {
    const std::string_view ext = file_name.substr(dot);
    for (const auto& [known, type] : kTypes)
      if (ext == known) return std::string(type);
  }
  return "application/octet-stream";
}

std::optional<PlaygroundAsset> playground_asset(std::string_view url_path) {
  if (url_path == "/") {
    url_path = "/playground/index.html";
  } else if (!playground_redirect(url_path).empty()) {
    return std::nullopt;
  }
  for (const EmbeddedFile& file : playground_files()) {
    if (file.url != url_path) continue;
    std::string etag = "\"";
    etag.append(file.sha256.substr(0, 32)).push_back('"');
    return PlaygroundAsset{file.bytes, content_type_for(file.url), std::move(etag)};
  }
  return std::nullopt;
}

std::string playground_redirect(std::string_view url_path) {
  if (url_path == "/playground") return "./";
  if (url_path == "/playground/" || url_path == "/playground/index.html") return "../";
  return "";
}

}  // namespace lightcast::server
