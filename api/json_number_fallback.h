// simdjson rejects a number that does not fit a double or a 64-bit integer (1e400,
// 99999999999999999999) as a bare "number error", without saying where. This second, slower
// parse runs only then, to find that number and name its JSON Pointer, so that an out-of-range
// value is a 422 with a path like any other invalid field.
#pragma once

#include <optional>
#include <string_view>

#include "api/api_error.h"

namespace lightcast::api {

// 422 at the first number of `body` that is out of range, or nullopt when there is none (the
// number error was a syntax error; the caller reports 400) or the body is too big to scan again.
std::optional<ApiError> locate_number_error(std::string_view body);

}  // namespace lightcast::api
