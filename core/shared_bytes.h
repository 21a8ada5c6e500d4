// Bytes held once however many objects name them: a model file sent as one multipart part and
// named by thousands of objects is one buffer, not a copy per object. Immutable once made; the
// buffer lives as long as any SharedBytes naming it (whatever owns it: a string, or the
// server's receive buffer).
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
  SharedBytes(std::string bytes) {  // NOLINT(google-explicit-constructor): a drop-in for string
    auto owned = std::make_shared<const std::string>(std::move(bytes));
    view_ = *owned;
    owner_ = std::move(owned);
  }
  SharedBytes(const char* bytes) : SharedBytes(std::string(bytes)) {}  // NOLINT
  // `view` lies in memory that `owner` keeps alive.
  SharedBytes(std::shared_ptr<const void> owner, std::string_view view)
      : owner_(std::move(owner)), view_(view) {}

  std::string_view view() const { return view_; }
  operator std::string_view() const { return view_; }  // NOLINT
  const char* data() const { return view_.data(); }
  size_t size() const { return view_.size(); }
  bool empty() const { return view_.empty(); }
  // Whether two values hold the very same bytes in memory (not only equal bytes).
  bool same_buffer(const SharedBytes& other) const {
    return view_.data() == other.view_.data() && view_.size() == other.view_.size();
  }

  friend bool operator==(const SharedBytes& a, const SharedBytes& b) {
    return a.view() == b.view();
  }
  friend bool operator==(const SharedBytes& a, std::string_view b) { return a.view() == b; }

 private:
  std::shared_ptr<const void> owner_;
  std::string_view view_;
};

}  // namespace lightcast
