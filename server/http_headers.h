// Reading request headers: pure functions of their values, so that what the service makes of a
// Content-Type or an If-None-Match is testable without a connection.
#pragma once

#include <string>

namespace lightcast::server {

// `s` with ASCII letters in lower case (header values compare case-insensitively).
std::string ascii_lower(std::string s);

// The media type of a Content-Type value: lower case, without parameters or surrounding spaces.
std::string media_type(const std::string& content_type);

// Whether a Content-Type value is JSON: application/json, any +json type, or none at all.
bool is_json(const std::string& content_type);

// Whether a Content-Encoding value says the body is compressed (anything but none or identity).
bool is_compressed(const std::string& content_encoding);

// A Vary value with `field` added: `vary` (a comma-separated list, maybe empty) when it already
// names the field (case-insensitive), else `vary, field`.
std::string vary_with(const std::string& vary, const std::string& field);

// Whether an If-None-Match value names `etag` (quoted): a list of tags, weak or strong, or *.
bool etag_matches(const std::string& if_none_match, const std::string& etag);

}  // namespace lightcast::server
