// GET /v1/info: what this server is, what it runs on, and the limits in force.
#pragma once

#include <string>

#include "server/config.h"

namespace lightcast::server {

std::string info_json(const ServerConfig& config, unsigned workers, unsigned render_threads);

}  // namespace lightcast::server
