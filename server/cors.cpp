#include "server/cors.h"

namespace lightcast::server {

std::optional<std::string> Cors::allow_origin(const std::string& origin) const {
  if (origin.empty()) return std::nullopt;
  if (any()) return std::string("*");
  for (const auto& allowed : origins_)
    if (allowed == origin) return origin;  // echoed, with Vary: Origin, so caches keep them apart
  return std::nullopt;
}

}  // namespace lightcast::server
