#include "server/vertex_accept.h"

#include <string>

#include "server/http_headers.h"

namespace lightcast::server {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// The q parameter of a range's parameters ("; q=0.5; level=1"); 1 when absent, 0 when broken.
double quality(std::string_view params) {
  while (!params.empty()) {
    const size_t semi = params.find(';');
    std::string_view p = trim(params.substr(0, semi));
    params = semi == std::string_view::npos ? std::string_view() : params.substr(semi + 1);
    if (p.size() < 2 || (p[0] != 'q' && p[0] != 'Q') || p[1] != '=') continue;
    const std::string v(trim(p.substr(2)));
    try {
      size_t used = 0;
      const double q = std::stod(v, &used);
      return used == v.size() && q >= 0.0 && q <= 1.0 ? q : 0.0;
    } catch (const std::exception&) {
      return 0.0;
    }
  }
  return 1.0;
}

// The quality `accept` gives to `type`/`subtype`: of the most specific range matching it.
double quality_of(std::string_view accept, std::string_view type, std::string_view subtype) {
  int best = -1;  // 0 */*, 1 type/*, 2 type/subtype
  double q = 0.0;
  while (!accept.empty()) {
    const size_t comma = accept.find(',');
    const std::string_view item = accept.substr(0, comma);
    accept = comma == std::string_view::npos ? std::string_view() : accept.substr(comma + 1);
    const size_t semi = item.find(';');
    const std::string range = ascii_lower(std::string(trim(item.substr(0, semi))));
    const size_t slash = range.find('/');
    if (slash == std::string::npos) continue;
    const std::string_view t = std::string_view(range).substr(0, slash);
    const std::string_view s = std::string_view(range).substr(slash + 1);
    int level = -1;
    if (t == "*" && s == "*") {
      level = 0;
    } else if (t == type && s == "*") {
      level = 1;
    } else if (t == type && s == subtype) {
      level = 2;
    }
    if (level <= best) continue;
    best = level;
    q = quality(semi == std::string_view::npos ? std::string_view() : item.substr(semi + 1));
  }
  return q;
}

}  // namespace

VertexAccept vertex_accept(std::string_view accept) {
  VertexAccept result;
  if (trim(accept).empty()) return result;
  const double json = quality_of(accept, "application", "json");
  const double glb = quality_of(accept, "model", "gltf-binary");
  if (glb > json) {
    result.format = VertexFormat::glb;
  } else if (json > glb) {
    result.format = VertexFormat::json;
  } else if (json == 0.0) {
    result.acceptable = false;
  }
  return result;
}

}  // namespace lightcast::server
