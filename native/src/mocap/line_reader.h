#pragma once
// Lines of a text stream, read in fixed chunks so that a large file never sits
// in memory whole. A line is a view into the chunk buffer, valid until the next
// call; '\n', "\r\n" and a last line without a newline all end a line.
#include <algorithm>
#include <cstring>
#include <istream>
#include <string_view>
#include <vector>

namespace marionette::mocap_detail {

class line_reader {
 public:
  explicit line_reader(std::istream& in, std::size_t chunk = std::size_t(1) << 20) : in_(in), buffer_(chunk) {}

  // The next line without its end of line, or false at the end of the stream.
  bool next(std::string_view& line) {
    for (;;) {
      const char* begin = buffer_.data() + start_;
      const char* end = buffer_.data() + size_;
      if (const void* nl = std::memchr(begin, '\n', std::size_t(end - begin))) {
        const char* e = static_cast<const char*>(nl);
        start_ = std::size_t(e + 1 - buffer_.data());
        return emit(begin, e, line);
      }
      if (eof_) {
        if (begin == end) return false;
        start_ = size_;
        return emit(begin, end, line);
      }
      refill();
    }
  }

  // 1-based number of the line last returned.
  long number() const { return number_; }

 private:
  bool emit(const char* b, const char* e, std::string_view& line) {
    if (e > b && e[-1] == '\r') --e;
    line = std::string_view(b, std::size_t(e - b));
    ++number_;
    return true;
  }

  // Keep the unfinished line at the front, fill the rest; a line longer than
  // the buffer doubles it.
  void refill() {
    const std::size_t rest = size_ - start_;
    std::memmove(buffer_.data(), buffer_.data() + start_, rest);
    start_ = 0;
    size_ = rest;
    if (size_ == buffer_.size()) buffer_.resize(buffer_.size() * 2);
    in_.read(buffer_.data() + size_, std::streamsize(buffer_.size() - size_));
    const std::size_t got = std::size_t(in_.gcount());
    size_ += got;
    if (got == 0 || !in_) eof_ = true;
  }

  std::istream& in_;
  std::vector<char> buffer_;
  std::size_t start_ = 0, size_ = 0;
  bool eof_ = false;
  long number_ = 0;
};

// The chunk for reading `in`: `chunk`, or for a seekable stream (a file, a string) with
// less left, a buffer just over its size (so small files do not zero a whole chunk).
inline std::size_t chunk_for(std::istream& in, std::size_t chunk = std::size_t(1) << 20) {
  const auto here = in.tellg();
  if (here < 0) return chunk;
  in.seekg(0, std::ios::end);
  const auto end = in.tellg();
  in.seekg(here);
  if (end < here) return chunk;
  return std::min(chunk, std::max(std::size_t(end - here) + 1, std::size_t(4096)));
}

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// Split off the next whitespace-separated token of `s` (empty when none is left).
inline std::string_view next_token(std::string_view& s) {
  std::size_t a = 0;
  while (a < s.size() && is_space(s[a])) ++a;
  std::size_t b = a;
  while (b < s.size() && !is_space(s[b])) ++b;
  const std::string_view t = s.substr(a, b - a);
  s.remove_prefix(b);
  return t;
}

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

}  // namespace marionette::mocap_detail
