#include "server/http_headers.h"

#include <cctype>

namespace lightcast::server {

std::string ascii_lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string media_type(const std::string& content_type) {
  std::string t = ascii_lower(content_type.substr(0, content_type.find(';')));
  while (!t.empty() && t.back() == ' ') t.pop_back();
  while (!t.empty() && t.front() == ' ') t.erase(t.begin());
  return t;
}

bool is_json(const std::string& content_type) {
  const std::string t = media_type(content_type);
  // No Content-Type at all is taken as JSON: a body without a label is most likely a scene.
  return t.empty() || t == "application/json" ||
         (t.size() > 5 && t.compare(t.size() - 5, 5, "+json") == 0);
}

bool is_compressed(const std::string& content_encoding) {
  const std::string encoding = ascii_lower(content_encoding);
  return !encoding.empty() && encoding != "identity";
}

std::string vary_with(const std::string& vary, const std::string& field) {
  const std::string want = ascii_lower(field);
  size_t i = 0;
  while (i <= vary.size()) {
    size_t j = vary.find(',', i);
    if (j == std::string::npos) j = vary.size();
    if (media_type(vary.substr(i, j - i)) == want || media_type(vary.substr(i, j - i)) == "*")
      return vary;
    i = j + 1;
  }
  const bool empty = vary.find_first_not_of(" \t,") == std::string::npos;
  return empty ? field : vary + ", " + field;
}

bool etag_matches(const std::string& if_none_match, const std::string& etag) {
  if (if_none_match.empty()) return false;
  size_t i = 0;
  while (i < if_none_match.size()) {
    while (i < if_none_match.size() && (if_none_match[i] == ' ' || if_none_match[i] == ',')) ++i;
    size_t j = if_none_match.find(',', i);
    if (j == std::string::npos) j = if_none_match.size();
    std::string tag = if_none_match.substr(i, j - i);
    while (!tag.empty() && tag.back() == ' ') tag.pop_back();
    if (tag.rfind("W/", 0) == 0) tag = tag.substr(2);
    if (tag == "*" || tag == etag) return true;
    i = j + 1;
  }
  return false;
}

}  // namespace lightcast::server
