// A bounds-checked tokenizer over untrusted text (OFF, OBJ, ASCII PLY): it never reads past the
// end of the buffer and reports failure instead of throwing.
#pragma once

#include <charconv>
#include <cstdint>
#include <string_view>

namespace md {

class TextScanner {
 public:
  explicit TextScanner(std::string_view text) : text_(text) {}

  // Skips spaces, newlines and '#' comments to the next token.
  void skip_space_and_comments() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '#') {
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      } else if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v') {
        ++pos_;
      } else {
        return;
      }
    }
  }
  // Next whitespace-delimited token (empty at the end of the input).
  std::string_view token() {
    skip_space_and_comments();
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  bool number(double& out) {
    const std::string_view t = token();
    const char* begin = t.data();
    if (!t.empty() && t[0] == '+') ++begin;  // from_chars rejects a leading '+'
    const auto r = std::from_chars(begin, t.data() + t.size(), out);
    return !t.empty() && r.ec == std::errc() && r.ptr == t.data() + t.size();
  }
  bool integer(int64_t& out) {
    const std::string_view t = token();
    const auto r = std::from_chars(t.data(), t.data() + t.size(), out);
    return !t.empty() && r.ec == std::errc() && r.ptr == t.data() + t.size();
  }
  // The rest of the current line (without the newline), and moves to the next line.
  std::string_view line() {
    const std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    std::string_view l = text_.substr(start, pos_ - start);
    if (pos_ < text_.size()) ++pos_;
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    return l;
  }
  bool at_end() const { return pos_ >= text_.size(); }
  std::size_t position() const { return pos_; }
  std::size_t remaining() const { return text_.size() - pos_; }

 private:
  static bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
  }
  std::string_view text_;
  std::size_t pos_ = 0;
};

}  // namespace md
