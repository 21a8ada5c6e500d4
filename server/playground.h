// The playground (issue 15): the page that lightcast-server serves at GET / and its files under
// /playground/, compiled into the binary. What is served where, and with which headers; the routes
// are registered by Service::install_routes (routes.cpp) unless --playground off.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace lightcast::server {

// What the page may load: only this server (scripts and styles from files, no inline code), the
// rendered images as blob: URLs. Nothing from elsewhere, as issue 15 asks.
inline constexpr char kPlaygroundCsp[] =
    "default-src 'self'; img-src 'self' blob: data:; style-src 'self'; script-src 'self'; "
    "connect-src 'self'; object-src 'none'; base-uri 'self'; form-action 'none'; "
    "frame-ancestors 'self'";

struct PlaygroundAsset {
  std::string_view bytes;    // static storage
  std::string content_type;  // by the file's extension
  std::string etag;          // strong, quoted: the first 32 hex digits of the file's SHA-256
};

// The file served at `url_path` ("/" is the page itself, playground/index.html), or nothing (also
// for the paths playground_redirect() sends to "/").
std::optional<PlaygroundAsset> playground_asset(std::string_view url_path);

// The Content-Type for a file name by its extension; application/octet-stream when unknown.
std::string content_type_for(std::string_view file_name);

// Where a request for the page by another name goes: "/playground", "/playground/" and
// "/playground/index.html" redirect to "/" (where the page's relative links resolve), said as a
// relative Location so that it holds behind a path prefix. Empty for any other path.
std::string playground_redirect(std::string_view url_path);

}  // namespace lightcast::server
