#include "marionette/mocap/bvh_read.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <string_view>
#include <unordered_set>
#include <vector>

#include "line_reader.h"
#include "marionette/error.h"

namespace marionette {
namespace {

using mocap_detail::line_reader;
using mocap_detail::next_token;
using mocap_detail::trim;

std::string quoted(std::string_view s) {
  if (s.empty()) return "the end of the line";
  if (s.size() > 40) s = s.substr(0, 40);
  return "'" + std::string(s) + "'";
}

enum class number_status { ok, not_a_number, not_finite };

// One whole token as a double (a leading '+' allowed, as printf writes none but some tools do).
number_status parse_number(std::string_view t, double& v) {
  const char* b = t.data();
  const char* e = b + t.size();
  if (b != e && *b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  if (r.ec == std::errc::result_out_of_range) return number_status::not_finite;
  if (r.ec != std::errc() || r.ptr != e) return number_status::not_a_number;
  return std::isfinite(v) ? number_status::ok : number_status::not_finite;
}

bool channel_from_name(std::string_view s, channel& c) {
  static constexpr std::string_view names[] = {"xposition", "yposition", "zposition",
                                               "xrotation", "yrotation", "zrotation"};
  if (s.size() != 9) return false;
  char low[9];
  for (int i = 0; i < 9; ++i) low[i] = char(s[i] >= 'A' && s[i] <= 'Z' ? s[i] - 'A' + 'a' : s[i]);
  for (int i = 0; i < 6; ++i)
    if (std::string_view(low, 9) == names[i]) {
      c = channel(i);
      return true;
    }
  return false;
}

// The bytes left in a seekable stream (files, strings), else -1.
long long remaining_bytes(std::istream& in) {
  const auto here = in.tellg();
  if (here < 0) return -1;
  in.seekg(0, std::ios::end);
  const auto end = in.tellg();
  in.seekg(here);
  if (end < 0 || !in) {
    in.clear();
    in.seekg(here);
    return -1;
  }
  return static_cast<long long>(end - here);
}

class parser {
 public:
  parser(std::istream& in, const std::string& name)
      : bytes_(remaining_bytes(in)),
        // 1 MB chunks; a small file gets a buffer of its own size.
        lines_(in, std::size_t(bytes_ >= 0 && bytes_ < (1 << 20) ? std::max(bytes_ + 1, 4096LL) : 1 << 20)),
        name_(name) {}

  take run() {
    expect_word("HIERARCHY", "HIERARCHY at the start of the file");
    hierarchy();
    motion();
    return std::move(take_);
  }

 private:
  [[noreturn]] void fail(long line, const std::string& what) const {  // an empty file's errors are on line 1
    throw invalid_input(name_ + ":" + std::to_string(std::max(line, 1L)) + ": " + what);
  }
  [[noreturn]] void fail(const std::string& what) const { fail(lines_.number(), what); }

  // The next token, across lines; empty at the end of the file.
  std::string_view token() {
    for (;;) {
      std::string_view t = next_token(rest_);
      if (!t.empty()) return t;
      if (!lines_.next(rest_)) {
        at_end_ = true;
        return {};
      }
    }
  }

  [[noreturn]] void fail_expected(const std::string& expected, std::string_view got) const {
    if (at_end_) fail("the file ends early: expected " + expected);
    fail("expected " + expected + ", got " + quoted(got));
  }

  void expect_word(std::string_view word, const std::string& expected) {
    const std::string_view t = token();
    if (t != word) fail_expected(expected, t);
  }

  double number(const std::string& expected) {
    const std::string_view t = token();
    double v;
    switch (parse_number(t, v)) {
      case number_status::ok: return v;
      case number_status::not_finite: fail(expected + " is not finite: " + quoted(t));
      case number_status::not_a_number: break;
    }
    fail_expected(expected, t);
  }

  // "ROOT name" / "JOINT name": the rest of the line (names may hold spaces); a
  // '{' ending the line opens the block.
  void open_joint(int parent, std::string_view keyword) {
    std::string_view name = trim(rest_);
    rest_ = {};
    bool brace = false;
    if (!name.empty() && name.back() == '{') {
      name = trim(name.substr(0, name.size() - 1));
      brace = true;
    }
    if (name.empty()) fail("expected a joint name after " + std::string(keyword));
    if (name.find_first_of("\r{}") != std::string_view::npos)
      fail("expected a joint name without braces or carriage returns, got " + quoted(name));
    std::string owned(name);
    if (!seen_.insert(owned).second) fail("duplicate joint name " + quoted(name));
    if (!brace) expect_word("{", "'{' after " + std::string(keyword) + " " + owned);
    take_.names.push_back(std::move(owned));
    take_.parents.push_back(parent);
    offsets_.push_back({0, 0, 0});
    ends_.push_back({nan_, nan_, nan_});
    take_.channels.emplace_back();
    take_.channel_start.push_back(columns_);
    has_offset_.push_back(false);
  }

  void offset(std::array<double, 3>& row) {
    for (double& v : row) v = number("3 numbers after OFFSET");
  }

  void channels(int j) {
    if (!take_.channels[j].empty()) fail("a second CHANNELS line for joint " + quoted(take_.names[j]));
    const std::string_view t = token();
    int n = -1;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), n);
    if (r.ec != std::errc() || r.ptr != t.data() + t.size() || n < 0 || n > 6)
      fail_expected("a channel count from 0 to 6 after CHANNELS", t);
    for (int k = 0; k < n; ++k) {
      const std::string_view c = token();
      channel ch;
      if (!channel_from_name(c, ch))
        fail_expected(std::to_string(n) + " channel names (Xposition ... Zrotation) after CHANNELS " +
                          std::to_string(n),
                      c);
      for (channel other : take_.channels[j])
        if (other == ch) fail("channel " + std::string(c) + " twice in joint " + quoted(take_.names[j]));
      take_.channels[j].push_back(ch);
    }
    columns_ += n;
  }

  void hierarchy() {
    std::vector<int> open;  // joints whose '{' is open, innermost last
    for (;;) {
      const std::string_view t = token();
      if (open.empty()) {
        if (t == "ROOT") {
          open_joint(-1, "ROOT");
          open.push_back(int(take_.names.size()) - 1);
          continue;
        }
        if (t == "MOTION" && !take_.names.empty()) return;
        if (take_.names.empty()) fail_expected("ROOT", t);
        fail_expected("ROOT or MOTION", t);
      }
      const int j = open.back();
      if (t == "OFFSET") {
        offset(offsets_[j]);
        has_offset_[j] = true;
      } else if (t == "CHANNELS") {
        channels(j);
      } else if (t == "JOINT") {
        open_joint(j, "JOINT");
        open.push_back(int(take_.names.size()) - 1);
      } else if (t == "End") {
        expect_word("Site", "'Site' after End");
        if (!std::isnan(ends_[j][0])) fail("a second End Site in joint " + quoted(take_.names[j]));
        expect_word("{", "'{' after End Site");
        expect_word("OFFSET", "OFFSET in End Site");
        offset(ends_[j]);
        expect_word("}", "'}' closing End Site");
      } else if (t == "}") {
        if (!has_offset_[j]) fail("joint " + quoted(take_.names[j]) + " has no OFFSET");
        open.pop_back();
      } else if (at_end_) {
        fail("the file ends early: expected '}' closing joint " + quoted(take_.names[j]));
      } else if (t == "MOTION" || t == "ROOT") {
        fail("expected '}' closing joint " + quoted(take_.names[j]) + " before " + std::string(t));
      } else {
        fail("unknown keyword " + quoted(t) + " in joint " + quoted(take_.names[j]) +
             " (expected OFFSET, CHANNELS, JOINT, End Site or '}')");
      }
    }
  }

  // "Frames:" or "Frames :"; "Frame Time:" likewise.
  void label(std::string_view word, const std::string& expected) {
    const std::string_view t = token();
    if (t.size() == word.size() + 1 && t.substr(0, word.size()) == word && t.back() == ':') return;
    if (t == word) {
      expect_word(":", expected);
      return;
    }
    fail_expected(expected, t);
  }

  void motion() {
    label("Frames", "'Frames:' after MOTION");
    const std::string_view ft = token();
    long long frames = -1;
    const auto r = std::from_chars(ft.data(), ft.data() + ft.size(), frames);
    if (r.ec != std::errc() || r.ptr != ft.data() + ft.size() || frames < 0)
      fail_expected("a frame count after Frames:", ft);
    if (frames == 0) fail("the take has zero frames (Frames: 0)");
    expect_word("Frame", "'Frame Time:' after Frames");
    label("Time", "'Frame Time:' after Frames");
    const double dt = number("the frame time after Frame Time:");
    if (!(dt > 0)) fail("the frame time must be positive, got " + std::to_string(dt));
    if (!trim(rest_).empty()) fail("unexpected " + quoted(trim(rest_)) + " after the frame time");

    const int J = int(take_.names.size());
    take_.offsets.resize(J, 3);
    take_.end_sites.resize(J, 3);
    take_.axes.resize(J, 4);
    for (int j = 0; j < J; ++j) {
      for (int a = 0; a < 3; ++a) {
        take_.offsets(j, a) = offsets_[j][a];
        take_.end_sites(j, a) = ends_[j][a];
      }
      take_.axes.row(j) << 1, 0, 0, 0;
    }
    take_.frame_time = dt;
    frames_ = frames;
    rows();
  }

  // The frames, one line each, parsed straight into take.motion. The rows are
  // reserved from Frames, capped by what the rest of the stream can hold (a
  // number takes at least 2 bytes) or, unseekable, 2^24 numbers, so that a lying
  // header cannot claim memory the file does not fill; past the cap they grow by
  // doubling.
  void rows() {
    const long long C = columns_;
    auto& M = take_.motion;
    const long long cap = !C ? frames_ : bytes_ >= 0 ? bytes_ / (2 * C) + 1 : std::max<long long>(1, (1LL << 24) / C);
    long long allocated = std::min(frames_, cap);
    M.resize(allocated, C);
    std::string_view line;
    long long f = 0;
    while (f < frames_) {
      if (!lines_.next(line)) {
        if (C == 0) break;
        fail("the file ends after " + std::to_string(f) + " of the " + std::to_string(frames_) +
             " frames that Frames: says");
      }
      const char* p = line.data();
      const char* e = p + line.size();
      while (p < e && mocap_detail::is_space(*p)) ++p;
      if (p == e) continue;  // blank lines between frames are whitespace
      if (C == 0) fail("frame data, but the hierarchy has no channels");
      if (f == allocated) {
        allocated = std::min(frames_, 2 * allocated);
        M.conservativeResize(allocated, C);
      }
      double* out = M.data() + f * C;
      for (long long c = 0; c < C; ++c) {
        while (p < e && mocap_detail::is_space(*p)) ++p;
        if (p == e)
          fail("expected " + std::to_string(C) + " numbers (one per channel) in frame " + std::to_string(f + 1) +
               ", got " + std::to_string(c));
        const char* b = p;
        if (*p == '+') ++p;
        const auto r = std::from_chars(p, e, out[c]);
        if (r.ec != std::errc() || (r.ptr != e && !mocap_detail::is_space(*r.ptr)) || !std::isfinite(out[c])) {
          const char* q = b;
          while (q < e && !mocap_detail::is_space(*q)) ++q;
          const std::string_view t(b, std::size_t(q - b));
          double v;
          if (parse_number(t, v) == number_status::not_finite || r.ec == std::errc::result_out_of_range)
            fail("value " + std::to_string(c + 1) + " of frame " + std::to_string(f + 1) + " is not finite: " +
                 quoted(t));
          fail("expected a number, got " + quoted(t) + " (value " + std::to_string(c + 1) + " of frame " +
               std::to_string(f + 1) + ")");
        }
        p = r.ptr;
      }
      while (p < e && mocap_detail::is_space(*p)) ++p;
      if (p != e)
        fail("more than " + std::to_string(C) + " numbers (one per channel) in frame " + std::to_string(f + 1));
      ++f;
    }
    if (C == 0) M.resize(frames_, 0);
    while (lines_.next(line))
      if (!trim(line).empty())
        fail("more frames than the " + std::to_string(frames_) + " that Frames: says");
  }

  long long bytes_ = -1;  // the stream's size when known
  line_reader lines_;
  std::string name_;
  std::string_view rest_;  // what is left of the current line
  bool at_end_ = false;
  take take_;
  std::unordered_set<std::string> seen_;
  std::vector<std::array<double, 3>> offsets_, ends_;
  std::vector<bool> has_offset_;
  int columns_ = 0;
  long long frames_ = 0;
  static constexpr double nan_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace

take bvh_read(std::istream& in, const std::string& name_for_errors) { return parser(in, name_for_errors).run(); }

take bvh_read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw invalid_input(path + ": cannot open the file");
  return bvh_read(in, path);
}

}  // namespace marionette
