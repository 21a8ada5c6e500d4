// The playground page's files as compiled into the binary (server/embed_playground.cmake makes
// the definition from playground/ and examples/ at build time).
#pragma once

#include <span>
#include <string_view>

namespace lightcast::server {

struct EmbeddedFile {
  std::string_view url;     // where it is served: "/playground/index.html"
  std::string_view bytes;   // the file, as it is on disk
  std::string_view sha256;  // of the bytes, 64 lower-case hex digits
};

// Every embedded file, sorted by url within the page's files and then the examples. Static storage.
std::span<const EmbeddedFile> playground_files();

}  // namespace lightcast::server
