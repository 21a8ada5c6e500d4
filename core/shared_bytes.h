// Bytes held once however many objects name them: a model file sent as one multipart part and
// named by thousands of objects is one buffer, not a copy per object. Immutable once made.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

namespace lightcast {

class SharedBytes {
 public:
  SharedBytes() = default;
  // Takes the string over (moved, not copied, when given an rvalue).
  SharedBytes(std::string bytes)  // NOLINT(google-explicit-constructor): a drop-in for string
      : bytes_(std::make_shared<const std::string>(std::move(bytes))) {}
  SharedBytes(const char* bytes) : SharedBytes(std::string(bytes)) {}  // NOLINT

  std::string_view view() const { return bytes_ ? std::string_view(*bytes_) : std::string_view(); }
  operator std::string_view() const { return view(); }  // NOLINT
  const char* data() const { return view().data(); }
  size_t size() const { return bytes_ ? bytes_->size() : 0; }
  bool empty() const { return size() == 0; }
  // Whether two values hold the very same buffer (not only equal bytes).
  bool same_buffer(const SharedBytes& other) const { return bytes_ == other.bytes_; }

  friend bool operator==(const SharedBytes& a, const SharedBytes& b) {
    return a.view() == b.view();
  }
  friend bool operator==(const SharedBytes& a, std::string_view b) { return a.view() == b; }

 private:
  std::shared_ptr<const std::string> bytes_;
};

}  // namespace lightcast
