// Reading the text forms of model files: a text as lines (OBJ, the PLY header) and as words
// across lines (the ASCII PLY body, ASCII STL). Only the splitting is shared: each format parses
// its own numbers (PLY as double, then checked as what it is used for: a float or a count; STL
// as a finite float; OBJ's by tinyobjloader), so that each keeps its rules and error messages.
// Header-only: the word loops run once per number of the file, and are meant to be inlined.
#pragma once

#include <cstddef>
#include <string_view>

namespace lightcast::io {

// What separates words within a line. '\r' is one, so that CRLF files read as LF ones.
constexpr bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}
constexpr bool is_space(char c) {
  return is_blank(c) || c == '\n';
}

// The lines of a text, split at '\n' (not part of the line; a '\r' before it is), numbered
// from 1. The last line need not end with '\n'.
class Lines {
 public:
  explicit Lines(std::string_view text) : text_(text) {}
  // The next line; false at the end of the text.
  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    size_t end = text_.find('\n', pos_);
    ended_ = end != std::string_view::npos;
    if (!ended_) end = text_.size();
    ++number_;
    line = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return true;
  }
  size_t number() const { return number_; }  // of the last line read; 0 before the first
  bool ended() const { return ended_; }      // whether a '\n' ended it
  size_t pos() const { return pos_; }        // the byte after that '\n'

 private:
  std::string_view text_;
  size_t pos_ = 0;
  size_t number_ = 0;
  bool ended_ = false;
};

// The words of a text (runs of characters that are not is_space), from `pos` on, counting the
// line breaks passed: line() is the line of the read position (`line` at `pos`).
class Words {
 public:
  explicit Words(std::string_view text, size_t pos = 0, size_t line = 1)
      : text_(text), pos_(pos), line_(line) {}

  // Moves past blanks and line breaks to the next word; false at the end of the text.
  bool skip_space() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++line_;
      } else if (!is_blank(c)) {
        return true;
      }
      ++pos_;
    }
    return false;
  }
  // The next word; empty at the end of the text.
  std::string_view next() {
    skip_space();
    const size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  // Past the rest of the current line, up to its '\n'.
  void skip_line() {
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
  }

  // For readers that parse in place (and for binary data after a text header).
  const char* here() const { return text_.data() + pos_; }
  const char* end() const { return text_.data() + text_.size(); }
  void advance(size_t n) { pos_ += n; }
  size_t pos() const { return pos_; }
  size_t line() const { return line_; }
  size_t remaining() const { return text_.size() - pos_; }

 private:
  std::string_view text_;
  size_t pos_;
  size_t line_;
};

}  // namespace lightcast::io
