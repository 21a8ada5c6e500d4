// GET /v1/info: what this server is, what it runs on, and the limits in force.
#pragma once

#include <string>

#include "server/config.h"

namespace lightcast::server {

// `config` with its thread counts resolved (non-zero).
std::string info_json(const ServerConfig& config);

}  // namespace lightcast::server
