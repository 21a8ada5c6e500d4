#include "api/json_reader.h"

#include <charconv>
#include <cmath>
#include <limits>

namespace lightcast::api {

using simdjson::dom::element_type;

std::string pointer_escape(std::string_view key) {
  std::string out;
  out.reserve(key.size());
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string format_number(double value) {
  char buf[32];
  const auto result = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, result.ptr);
}

size_t element_count(simdjson::dom::array array) {
  constexpr size_t kSaturated = 0xFFFFFF;
  const size_t n = array.size();
  if (n < kSaturated) return n;
  size_t count = 0;
  for ([[maybe_unused]] simdjson::dom::element e : array) ++count;
  return count;
}

std::string JsonValue::quote(std::string_view text) {
  constexpr size_t kMax = 64;
  std::string out = "'";
  out.append(text.substr(0, kMax));
  out.append(text.size() > kMax ? "...'" : "'");
  return out;
}

std::string JsonValue::type_name() const {
  switch (element_.type()) {
    case element_type::ARRAY:
      return "an array";
    case element_type::OBJECT:
      return "an object";
    case element_type::INT64:
    case element_type::UINT64:
    case element_type::DOUBLE:
      return "a number";
    case element_type::STRING:
      return "a string";
    case element_type::BOOL:
      return "a boolean";
    case element_type::NULL_VALUE:
      return "null";
  }
  return "a value";
}

void JsonValue::fail(std::string message) const {
  throw ApiException(invalid_scene(path_, std::move(message)));
}

void JsonValue::fail_too_large(std::string message) const {
  throw ApiException(too_large(path_, std::move(message)));
}

void JsonValue::expected(std::string_view what) const {
  fail(label_ + ": expected " + std::string(what) + ", got " + type_name());
}

double JsonValue::number() const {
  double d;
  if (element_.get_double().get(d) != simdjson::SUCCESS) expected("a number");
  return d;
}

float JsonValue::to_float() const {
  const double d = number();
  // simdjson refuses non-finite input; a finite double can still overflow a float.
  if (!(std::abs(d) <= std::numeric_limits<float>::max())) {
    fail(label_ + " " + format_number(d) + " is out of range for a 32-bit float");
  }
  return static_cast<float>(d);
}

float JsonValue::float_in(double lo, double hi) const {
  const double d = number();
  if (!(d >= lo && d <= hi)) {
    fail(label_ + " must be in " + format_number(lo) + ".." + format_number(hi) + ", got " +
         format_number(d));
  }
  return to_float();
}

float JsonValue::float_positive() const {
  const float f = to_float();
  if (!(f > 0.0f)) fail(label_ + " must be > 0, got " + format_number(number()));
  return f;
}

float JsonValue::float_non_negative() const {
  const float f = to_float();
  if (!(f >= 0.0f)) fail(label_ + " must be >= 0, got " + format_number(number()));
  return f;
}

int64_t JsonValue::integer(int64_t lo, int64_t hi) const {
  const std::string range = format_number(double(lo)) + ".." + format_number(double(hi));
  switch (element_.type()) {
    case element_type::INT64: {
      const int64_t v = element_.get_int64().value_unsafe();
      if (v < lo || v > hi) fail(label_ + " must be in " + range + ", got " + std::to_string(v));
      return v;
    }
    case element_type::UINT64: {  // only values above INT64_MAX are stored as uint64
      fail(label_ + " must be in " + range + ", got " +
           std::to_string(element_.get_uint64().value_unsafe()));
    }
    case element_type::DOUBLE: {
      // 3.0 or 6.4e2 are integers written another way; 1.5 is not.
      const double d = element_.get_double().value_unsafe();
      if (d != std::floor(d)) fail(label_ + " must be an integer, got " + format_number(d));
      if (d < double(lo) || d > double(hi)) {
        fail(label_ + " must be in " + range + ", got " + format_number(d));
      }
      return static_cast<int64_t>(d);
    }
    default:
      expected("an integer");
  }
}

int64_t JsonValue::integer_up_to_limit(int64_t lo, int64_t limit) const {
  const double d = number();
  if (d > double(limit) && d == std::floor(d)) {
    const std::string shown = element_.is_int64()
                                  ? std::to_string(element_.get_int64().value_unsafe())
                                  : format_number(d);
    fail_too_large(label_ + " " + shown + " is over the limit of " + std::to_string(limit));
  }
  return integer(lo, limit);
}

bool JsonValue::boolean() const {
  bool b;
  if (element_.get_bool().get(b) != simdjson::SUCCESS) expected("true or false");
  return b;
}

std::string_view JsonValue::string() const {
  std::string_view s;
  if (element_.get_string().get(s) != simdjson::SUCCESS) expected("a string");
  return s;
}

simdjson::dom::array JsonValue::array() const {
  simdjson::dom::array a;
  if (element_.get_array().get(a) != simdjson::SUCCESS) expected("an array");
  return a;
}

simdjson::dom::array JsonValue::array_of_size(std::initializer_list<size_t> sizes,
                                              std::string_view what) const {
  if (!is_array()) expected(what);
  const simdjson::dom::array a = array();
  const size_t n = element_count(a);
  for (size_t s : sizes) {
    if (n == s) return a;
  }
  fail(label_ + ": expected " + std::string(what) + ", got an array of " + std::to_string(n) +
       (n == 1 ? " element" : " elements"));
}

JsonObject JsonValue::object(std::initializer_list<std::string_view> allowed) const {
  simdjson::dom::object o;
  if (element_.get_object().get(o) != simdjson::SUCCESS) expected("an object");
  return JsonObject(o, path_, allowed);
}

JsonValue JsonValue::element_at(simdjson::dom::element element, size_t index) const {
  return JsonValue(element, element_path(index), label_ + "[" + std::to_string(index) + "]");
}

JsonObject::JsonObject(simdjson::dom::object object, std::string path,
                       std::initializer_list<std::string_view> allowed)
    : path_(std::move(path)) {
  members_.reserve(allowed.size());
  for (std::string_view key : allowed) members_.push_back(Member{key, {}, false, false, 0});
  // One pass over the document's members; each is matched against the short allowed list, so a
  // huge object costs its size times that list, never its size squared.
  size_t order = 0;
  for (const auto [key, value] : object) {
    Member* m = find(key);
    if (!m) fail("unknown field " + JsonValue::quote(key), key);
    if (m->present) fail("field " + JsonValue::quote(key) + " is given twice", key);
    m->value = value;
    m->present = true;
    m->order = order++;
  }
}

JsonObject::Member* JsonObject::find(std::string_view key) {
  for (Member& m : members_) {
    if (m.key == key) return &m;
  }
  return nullptr;
}

const JsonObject::Member* JsonObject::find(std::string_view key) const {
  for (const Member& m : members_) {
    if (m.key == key) return &m;
  }
  return nullptr;
}

bool JsonObject::has(std::string_view key) const {
  const Member* m = find(key);
  return m && m->present;
}

std::optional<JsonValue> JsonObject::take(std::string_view key) {
  Member* m = find(key);
  if (!m || !m->present) return std::nullopt;
  m->used = true;
  return JsonValue(m->value, child_path(key), std::string(key));
}

std::optional<JsonValue> JsonObject::take_non_null(std::string_view key) {
  auto v = take(key);
  if (v && v->is_null()) return std::nullopt;
  return v;
}

JsonValue JsonObject::require(std::string_view key) {
  auto v = take(key);
  if (!v) fail("missing required field " + JsonValue::quote(key), key);
  return *v;
}

void JsonObject::finish(std::string_view context) const {
  const Member* first = nullptr;
  for (const Member& m : members_) {
    if (m.present && !m.used && (!first || m.order < first->order)) first = &m;
  }
  if (first) {
    throw ApiException(
        invalid_scene(child_path(first->key),
                      "unknown field " + JsonValue::quote(first->key) + std::string(context)));
  }
}

void JsonObject::fail(std::string message) const {
  throw ApiException(invalid_scene(path_, std::move(message)));
}

void JsonObject::fail(std::string message, std::string_view key) const {
  throw ApiException(invalid_scene(child_path(key), std::move(message)));
}

void read_float_array(const JsonValue& value, simdjson::dom::array array, std::vector<float>& out) {
  out.resize(element_count(array));
  float* o = out.data();
  size_t i = 0;
  for (simdjson::dom::element e : array) {
    double d;
    if (e.get_double().get(d) != simdjson::SUCCESS) value.element_at(e, i).expected("a number");
    if (!(std::abs(d) <= std::numeric_limits<float>::max())) value.element_at(e, i).to_float();
    o[i++] = static_cast<float>(d);
  }
}

void read_uint32_array(const JsonValue& value, simdjson::dom::array array,
                       std::vector<uint32_t>& out) {
  out.resize(element_count(array));
  uint32_t* o = out.data();
  size_t i = 0;
  for (simdjson::dom::element e : array) {
    int64_t v;
    // The common case, a plain non-negative integer, in one test; all else via integer().
    if (e.get_int64().get(v) != simdjson::SUCCESS || v < 0 || v > int64_t{UINT32_MAX}) {
      v = value.element_at(e, i).integer(0, UINT32_MAX);
    }
    o[i++] = static_cast<uint32_t>(v);
  }
}

}  // namespace lightcast::api
