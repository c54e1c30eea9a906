#pragma once
// The ASF/AMC reader's view of a text stream: lines of tokens, read in 1 MB chunks
// (line_reader), with the reader's error convention ("name:line: message").
#include <Eigen/Core>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

#include "line_reader.h"
#include "marionette/error.h"

namespace marionette::mocap_detail {

// A text file as lines of tokens. '#' starts a comment; commas and parentheses are
// whitespace (the ASF definition says so, and limits are written "(-160.0 20.0)"); so is
// CR, so CRLF files read the same. Blank lines are skipped.
class asf_lines {
 public:
  asf_lines(std::istream& in, const std::string& name) : reader_(in, chunk_for(in)), name_(name) {}

  // The next line with tokens; false at the end of the file (number() is then the last line).
  bool next() {
    std::string_view line;
    while (reader_.next(line)) {
      number_ = static_cast<int>(reader_.number());
      bytes_ += line.size() + 1;
      split(line);
      if (!tokens_.empty()) return true;
    }
    tokens_.clear();
    return false;
  }

  std::string_view operator[](size_t i) const { return tokens_[i]; }
  size_t size() const { return tokens_.size(); }
  int number() const { return number_; }
  std::size_t bytes() const { return bytes_; }  // read so far (about: CRs not counted)
  const std::string& name() const { return name_; }

  [[noreturn]] void fail(const std::string& message) const { fail_at(number_, message); }
  [[noreturn]] void fail_at(int line, const std::string& message) const {
    throw invalid_input(name_ + ":" + std::to_string(std::max(line, 1)) + ": " + message);
  }

  // Token i as a finite number (+-inf too when allow_infinite).
  double number_at(size_t i, std::string_view what, bool allow_infinite = false) const {
    const std::string_view s = tokens_[i];
    const char* b = s.data();
    const char* e = b + s.size();
    if (b != e && *b == '+' && e - b > 1 && b[1] != '-') ++b;
    double v = 0;
    const auto [p, ec] = std::from_chars(b, e, v);
    if (ec != std::errc() || p != e) fail("'" + std::string(s) + "' is not a number (" + std::string(what) + ")");
    if (std::isnan(v) || (!allow_infinite && std::isinf(v)))
      fail(std::string(what) + ": NaN or infinite value '" + std::string(s) + "'");
    return v;
  }

  // Tokens first .. end as exactly `count` numbers after the keyword `what`.
  Eigen::VectorXd numbers(size_t first, size_t count, std::string_view what) const {
    if (size() != first + count)
      fail("expected " + std::to_string(count) + (count == 1 ? " number" : " numbers") + " after " +
           std::string(what) + ", got " + std::to_string(size() - first));
    Eigen::VectorXd v(count);
    for (size_t k = 0; k < count; ++k) v(k) = number_at(first + k, what);
    return v;
  }

  void expect_size(size_t n, std::string_view what) const {
    if (size() != n)
      fail("expected " + std::to_string(n - 1) + (n == 2 ? " value" : " values") + " after " + std::string(what) +
           ", got " + std::to_string(size() - 1));
  }

 private:
  static bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == ',' || c == '(' || c == ')' || c == '\v' || c == '\f';
  }
  void split(std::string_view text) {
    tokens_.clear();
    const size_t end = std::min(text.find('#'), text.size());
    size_t i = 0;
    while (i < end) {
      while (i < end && is_space(text[i])) ++i;
      size_t j = i;
      while (j < end && !is_space(text[j])) ++j;
      if (j > i) tokens_.push_back(text.substr(i, j - i));
      i = j;
    }
  }

  mocap_detail::line_reader reader_;  // 1 MB chunks at most: an AMC is never held whole
  const std::string& name_;
  std::vector<std::string_view> tokens_;
  int number_ = 0;
  std::size_t bytes_ = 0;
};

}  // namespace marionette::mocap_detail
