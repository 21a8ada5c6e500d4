#include "api/json_number_fallback.h"

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "api/json_reader.h"

namespace lightcast::api {
namespace {

// nlohmann's SAX parser is iterative (no recursion on nesting) and keeps no document: memory is
// this path stack plus one token.
class NumberLocator : public nlohmann::json_sax<nlohmann::json> {
 public:
  std::optional<ApiError> found;

  bool null() override { return value_done(); }
  bool boolean(bool) override { return value_done(); }
  bool number_integer(number_integer_t) override { return value_done(); }
  bool number_unsigned(number_unsigned_t) override { return value_done(); }
  bool number_float(number_float_t, const string_t& text) override {
    // nlohmann turns an integer beyond 64 bits into a double; simdjson (rightly) refuses it.
    if (text.find_first_of(".eE") == std::string::npos) {
      found = invalid_scene(
          path(), "integer " + JsonValue::quote(text) + " is out of range (more than 64 bits)");
      return false;
    }
    return value_done();
  }
  bool string(string_t&) override { return value_done(); }
  bool binary(binary_t&) override { return value_done(); }
  bool start_object(std::size_t) override { return push(false); }
  bool key(string_t& key) override {
    stack_.back().key = key;
    return true;
  }
  bool end_object() override { return pop(); }
  bool start_array(std::size_t) override { return push(true); }
  bool end_array() override { return pop(); }
  bool parse_error(std::size_t, const std::string& token,
                   const nlohmann::detail::exception& e) override {
    constexpr int kNumberOverflow = 406;  // out_of_range.406: "number overflow parsing ..."
    if (e.id == kNumberOverflow) {
      found = invalid_scene(
          path(), "number " + JsonValue::quote(token) + " is out of range (not a finite double)");
    }
    return false;
  }

 private:
  struct Frame {
    bool array = false;
    size_t index = 0;  // arrays: index of the current element
    std::string key;   // objects: key of the current member
  };

  bool value_done() {
    if (!stack_.empty() && stack_.back().array) ++stack_.back().index;
    return true;
  }
  bool push(bool array) {
    constexpr size_t kMaxDepth = 1024;  // simdjson already refused anything near this deep
    if (stack_.size() >= kMaxDepth) return false;
    stack_.push_back(Frame{array, 0, {}});
    return true;
  }
  bool pop() {
    stack_.pop_back();
    return value_done();
  }
  std::string path() const {
    std::string p;
    for (const Frame& f : stack_) {
      p += '/';
      p += f.array ? std::to_string(f.index) : pointer_escape(f.key);
    }
    return p;
  }

  std::vector<Frame> stack_;
};

}  // namespace

std::optional<ApiError> locate_number_error(std::string_view body) {
  // This parse is several times slower than simdjson's; past this size the caller's generic 400
  // is the cheaper answer.
  constexpr size_t kMaxBytes = size_t{64} << 20;
  if (body.size() > kMaxBytes) return std::nullopt;
  NumberLocator locator;
  try {
    nlohmann::json::sax_parse(body.begin(), body.end(), &locator);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  return locator.found;
}

}  // namespace lightcast::api
