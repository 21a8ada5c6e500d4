// A walker over a simdjson DOM that knows the JSON Pointer of every value it hands out, so that
// every validation error names its field. Errors are thrown as ApiException (422 invalid_scene
// unless said otherwise) and caught by parse_scene. Internal to api/: simdjson types stay here.
#pragma once

#include <simdjson.h>

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "api/api_error.h"

namespace lightcast::api {

// RFC 6901: "~" -> "~0", "/" -> "~1".
std::string pointer_escape(std::string_view key);

// Shortest text that reads back as the same double (for messages).
std::string format_number(double value);

// The number of elements of an array. simdjson 3.0's array::size() saturates at 0xFFFFFF
// (16,777,215) without saying so; a mesh array can be longer, so count those by walking them.
size_t element_count(simdjson::dom::array array);

class JsonObject;

class JsonValue {
 public:
  // `label` names the value in messages: its key, or "parent[i]" for an array element.
  JsonValue(simdjson::dom::element element, std::string path, std::string label)
      : element_(element), path_(std::move(path)), label_(std::move(label)) {}

  simdjson::dom::element element() const { return element_; }
  const std::string& path() const { return path_; }
  const std::string& label() const { return label_; }

  bool is_null() const { return element_.is_null(); }
  bool is_string() const { return element_.is_string(); }
  bool is_array() const { return element_.is_array(); }
  bool is_object() const { return element_.is_object(); }
  // "a string", "an array", ... for "expected X, got Y" messages.
  std::string type_name() const;

  double number() const;                          // any JSON number (all are finite after parsing)
  float to_float() const;                         // a number that fits a float
  float float_in(double lo, double hi) const;     // inclusive range
  float float_positive() const;                   // > 0
  float float_non_negative() const;               // >= 0
  int64_t integer(int64_t lo, int64_t hi) const;  // integral value in [lo, hi]
  // An integer >= lo; above `limit` it is 413 too_large, however it is written (2e9, 1e300).
  int64_t integer_up_to_limit(int64_t lo, int64_t limit) const;
  bool boolean() const;
  std::string_view string() const;
  simdjson::dom::array array() const;
  // The array, which must have one of the given lengths.
  simdjson::dom::array array_of_size(std::initializer_list<size_t> sizes,
                                     std::string_view what) const;
  JsonObject object(std::initializer_list<std::string_view> allowed) const;

  // The string, which must be one of the names; returns the matching value.
  template <class E>
  E enumeration(std::initializer_list<std::pair<std::string_view, E>> names) const {
    const std::string_view s = string();
    for (const auto& [name, value] : names) {
      if (s == name) return value;
    }
    std::string list;
    for (const auto& [name, value] : names) list += (list.empty() ? "" : ", ") + std::string(name);
    fail(label_ + " must be one of " + list + ", got " + quote(s));
  }

  // Element i of an array value (path /.../i, label "label[i]").
  JsonValue element_at(simdjson::dom::element element, size_t index) const;
  std::string element_path(size_t index) const { return path_ + "/" + std::to_string(index); }

  [[noreturn]] void fail(std::string message) const;
  [[noreturn]] void fail_too_large(std::string message) const;
  [[noreturn]] void expected(std::string_view what) const;

  // 'text', cut to a readable length.
  static std::string quote(std::string_view text);

 private:
  simdjson::dom::element element_;
  std::string path_;
  std::string label_;
};

// The members of a JSON object, checked against the keys the schema allows: an unknown or
// repeated key is an error at once. take() hands out a member and marks it used; finish()
// rejects members that are allowed somewhere but were not used here (fields of another type).
class JsonObject {
 public:
  JsonObject(simdjson::dom::object object, std::string path,
             std::initializer_list<std::string_view> allowed);

  const std::string& path() const { return path_; }
  bool has(std::string_view key) const;
  std::optional<JsonValue> take(std::string_view key);
  // Like take, but a JSON null counts as absent (for fields whose default is written null).
  std::optional<JsonValue> take_non_null(std::string_view key);
  JsonValue require(std::string_view key);
  // `context` completes "unknown field 'x'" (e.g. " for a sphere").
  void finish(std::string_view context = {}) const;
  [[noreturn]] void fail(std::string message) const;
  [[noreturn]] void fail(std::string message, std::string_view key) const;  // at /path/key
  std::string child_path(std::string_view key) const { return path_ + "/" + pointer_escape(key); }

 private:
  struct Member {
    std::string_view key;
    simdjson::dom::element value;
    bool present = false;
    bool used = false;
    size_t order = 0;  // position in the document, to report the first stray field
  };
  Member* find(std::string_view key);
  const Member* find(std::string_view key) const;

  std::string path_;
  std::vector<Member> members_;  // one per allowed key
};

// Flat numeric arrays, the bulk of a mesh: read without making a JsonValue per element; the
// element path is only built for an error. Floats must fit a float.
void read_float_array(const JsonValue& value, simdjson::dom::array array, std::vector<float>& out);
// Unsigned 32-bit integers (indices, smoothing groups).
void read_uint32_array(const JsonValue& value, simdjson::dom::array array,
                       std::vector<uint32_t>& out);

}  // namespace lightcast::api
