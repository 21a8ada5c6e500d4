#include "api/multipart_mixed.h"

#include <string_view>

namespace lightcast::api {
namespace {

bool occurs_in(const std::vector<MixedPart>& parts, std::string_view delimiter) {
  for (const MixedPart& p : parts)
    if (p.body.find(delimiter) != std::string::npos) return true;
  return false;
}

}  // namespace

std::string multipart_mixed(const std::vector<MixedPart>& parts, std::string& boundary) {
  // A delimiter is CRLF "--" boundary; one found inside a part would end it early.
  for (unsigned n = 0;; ++n) {
    boundary = "lightcast-views-" + std::to_string(n);
    if (!occurs_in(parts, "--" + boundary)) break;
  }
  size_t total = 8 + boundary.size();
  for (const MixedPart& p : parts)
    total += p.body.size() + p.content_type.size() + p.filename.size() + boundary.size() + 128;
  std::string out;
  out.reserve(total);
  for (size_t i = 0; i < parts.size(); ++i) {
    const MixedPart& p = parts[i];
    out += "--" + boundary + "\r\n";
    out += "Content-Type: " + p.content_type + "\r\n";
    out += "Content-Disposition: inline; filename=\"" + p.filename + "\"\r\n";
    out += "X-Lightcast-View: " + std::to_string(i) + "\r\n\r\n";
    out += p.body;
    out += "\r\n";
  }
  out += "--" + boundary + "--\r\n";
  return out;
}

}  // namespace lightcast::api
