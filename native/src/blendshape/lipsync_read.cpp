#include "marionette/blendshape/lipsync_read.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string_view>
#include <utility>

#include "marionette/error.h"

// The add-on's Python reader (addon/blendshape/lipsync.py before this file) defined the
// formats; this one keeps its rules, down to its Unicode whitespace, line breaks and
// float() spellings, so that files it read still read the same.
namespace marionette {
namespace {

constexpr std::size_t npos = std::string_view::npos;

// Offset of the first byte that is not valid UTF-8 (as Python's strict decoder: no
// overlong forms, no surrogates, nothing past U+10FFFF), or npos.
std::size_t bad_utf8(std::string_view s) {
  std::size_t i = 0;
  const std::size_t n = s.size();
  while (i < n) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t len;
    unsigned lo = 0x80, hi = 0xBF;
    if (c >= 0xC2 && c <= 0xDF) len = 2;
    else if (c == 0xE0) len = 3, lo = 0xA0;
    else if (c == 0xED) len = 3, hi = 0x9F;
    else if (c >= 0xE1 && c <= 0xEF) len = 3;
    else if (c == 0xF0) len = 4, lo = 0x90;
    else if (c == 0xF4) len = 4, hi = 0x8F;
    else if (c >= 0xF1 && c <= 0xF3) len = 4;
    else return i;
    if (n - i < len) return i;
    const unsigned char c1 = static_cast<unsigned char>(s[i + 1]);
    if (c1 < lo || c1 > hi) return i;
    for (std::size_t k = 2; k < len; ++k)
      if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) return i;
    i += len;
  }
  return npos;
}

// The code point at s[i] of valid UTF-8, and its byte length.
char32_t code_point(std::string_view s, std::size_t i, std::size_t& len) {
  const unsigned char c = static_cast<unsigned char>(s[i]);
  if (c < 0x80) return len = 1, c;
  len = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : 2;
  char32_t u = c & (0x7F >> len);
  for (std::size_t k = 1; k < len; ++k) u = (u << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3F);
  return u;
}

// Python's str.isspace (what strip() removes and the regex \s matches).
bool is_space(char32_t u) {
  return (u >= 0x09 && u <= 0x0D) || (u >= 0x1C && u <= 0x20) || u == 0x85 || u == 0xA0 || u == 0x1680 ||
         (u >= 0x2000 && u <= 0x200A) || u == 0x2028 || u == 0x2029 || u == 0x202F || u == 0x205F || u == 0x3000;
}

// Python's str.splitlines breaks.
bool is_break(char32_t u) {
  return u == '\n' || u == '\r' || u == 0x0B || u == 0x0C || (u >= 0x1C && u <= 0x1E) || u == 0x85 || u == 0x2028 ||
         u == 0x2029;
}

// Byte offsets where lines start (the first is 0), in text of valid UTF-8.
std::vector<std::size_t> line_starts(std::string_view s) {
  std::vector<std::size_t> starts{0};
  for (std::size_t i = 0, len; i < s.size(); i += len) {
    const char32_t u = code_point(s, i, len);
    if (!is_break(u)) continue;
    if (u == '\r' && i + 1 < s.size() && s[i + 1] == '\n') ++len;
    starts.push_back(i + len);
  }
  return starts;
}

// 1-based line of byte offset `at`.
long line_of(const std::vector<std::size_t>& starts, std::size_t at) {
  return long(std::upper_bound(starts.begin(), starts.end(), at) - starts.begin());
}

// 'text' for messages, cut (at a character boundary) when long.
std::string quote(std::string_view t) {
  if (t.size() > 40) {
    std::size_t cut = 40;
    while (cut > 0 && (static_cast<unsigned char>(t[cut]) & 0xC0) == 0x80) --cut;
    return "'" + std::string(t.substr(0, cut)) + "...'";
  }
  return "'" + std::string(t) + "'";
}

std::string seconds(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}

// Python's float(text) for ASCII spellings: [+-] digits [. digits] [e [+-] digits], inf,
// infinity, nan (any case). False when it is none; underflow gives 0, overflow inf.
bool python_float(std::string_view t, double& v) {
  const char* b = t.data();
  const char* e = b + t.size();
  if (b != e && *b == '+') {
    ++b;
    if (b != e && *b == '-') return false;
  }
  if (t.find('(') != npos) return false;  // from_chars' nan(...) is no Python spelling
  const auto r = std::from_chars(b, e, v);
  if (r.ptr != e) return false;
  if (r.ec == std::errc::result_out_of_range) {
    v = std::strtod(std::string(b, e).c_str(), nullptr);  // +-HUGE_VAL or the underflowed value
    return true;
  }
  return r.ec == std::errc();
}

class reader {
 public:
  reader(std::string text, const std::string& name) : text_(std::move(text)), name_(name) {}

  std::vector<lipsync_cue> run() {
    const std::size_t bad = bad_utf8(text_);
    if (bad != npos) {
      starts_ = line_starts(std::string_view(text_).substr(0, bad));
      fail(line_of(starts_, bad), "cannot read timing file: not UTF-8 text (byte " + std::to_string(bad) + ")");
    }
    starts_ = line_starts(text_);
    std::string lower = name_;
    for (char& c : lower) c = char(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    const bool json = (lower.size() >= 5 && lower.compare(lower.size() - 5, 5, ".json") == 0) ||
                      (skip_space(0) < text_.size() && text_[skip_space(0)] == '{');
    json ? read_json() : read_tsv();
    for (std::size_t k = 0; k < cues_.size(); ++k)
      if (cues_[k].end < cues_[k].start)
        fail(lines_[k], "cue " + quote(cues_[k].phoneme) + " ends (" + seconds(cues_[k].end) +
                            " s) before it starts (" + seconds(cues_[k].start) + " s)");
    return std::move(cues_);
  }

 private:
  [[noreturn]] void fail(long line, const std::string& what) const {
    throw invalid_input(name_ + ":" + std::to_string(line) + ": " + what);
  }

  // Offset of the first non-space character at or after i (Python whitespace).
  std::size_t skip_space(std::size_t i) const {
    for (std::size_t len; i < text_.size() && is_space(code_point(text_, i, len)); i += len) {
    }
    return i;
  }

  double time(std::string_view t, long line, const std::string& where = {}) const {
    double v;
    if (!python_float(t, v)) fail(line, where + quote(t) + " is not a time in seconds");
    if (!std::isfinite(v) || v < 0) fail(line, where + "time " + quote(t) + " must be finite and >= 0");
    return v;
  }

  void add(std::string_view phoneme, double start, double end, long line) {
    cues_.push_back({std::string(phoneme), start, end});
    lines_.push_back(line);
  }

  // ---- TSV -------------------------------------------------------------------------
  struct row {
    long line;
    std::vector<std::string_view> fields;
  };

  // The fields of line [a, b): strip, then split as re.split(r"\t|\s+") does (a tab
  // alone is one separator, any other run of whitespace another).
  static std::vector<std::string_view> fields_of(std::string_view s, std::size_t a, std::size_t b) {
    std::size_t last = a;  // end of the last non-space character
    for (std::size_t i = a, len; i < b; i += len)
      if (!is_space(code_point(s, i, len))) last = i + len;
    std::vector<std::string_view> out;
    std::size_t field = a, i = a;
    while (i < last) {
      std::size_t len;
      if (s[i] == '\t') {
        out.push_back(s.substr(field, i - field));
        field = ++i;
      } else if (is_space(code_point(s, i, len))) {
        out.push_back(s.substr(field, i - field));
        while (i < last && is_space(code_point(s, i, len))) i += len;
        field = i;
      } else {
        i += len;
      }
    }
    if (last > a) out.push_back(s.substr(field, last - field));
    return out;
  }

  void read_tsv() {
    std::vector<row> rows;
    const std::string_view s = text_;
    for (std::size_t k = 0; k < starts_.size(); ++k) {
      std::size_t a = starts_[k];
      std::size_t b = k + 1 < starts_.size() ? starts_[k + 1] : s.size();
      if (a == b) continue;  // the (empty) line after a final break: splitlines has none
      // Drop the line break itself.
      std::size_t len, i = a;
      while (i < b) {
        const char32_t u = code_point(s, i, len);
        if (is_break(u)) break;
        i += len;
      }
      b = i;
      const std::size_t first = skip_space(a);
      if (first >= b || s[first] == '#') continue;
      rows.push_back({long(k + 1), fields_of(s, first, b)});
    }
    double ignored;
    if (!rows.empty() && rows[0].fields.size() == 3 && !python_float(rows[0].fields[1], ignored))
      rows.erase(rows.begin());  // a header line
    const auto all = [&](std::size_t n) {
      return !rows.empty() && std::all_of(rows.begin(), rows.end(), [&](const row& r) { return r.fields.size() == n; });
    };
    if (all(2)) {  // Rhubarb TSV: start, shape
      std::vector<double> t;
      for (const row& r : rows) t.push_back(time(r.fields[0], r.line));
      for (std::size_t k = 0; k < rows.size(); ++k)
        add(rows[k].fields[1], t[k], k + 1 < rows.size() ? t[k + 1] : t[k], rows[k].line);
    } else if (all(3)) {
      for (const row& r : rows) {
        const double start = time(r.fields[1], r.line);  // start's error first, as Python's
        add(r.fields[0], start, time(r.fields[2], r.line), r.line);
      }
    } else {
      const std::string what = "neither phoneme/start/end TSV nor Rhubarb TSV (start, shape): ";
      if (rows.empty()) {  // the last line (of those splitlines counts)
        const std::size_t lines = starts_.size() - (starts_.back() == text_.size() ? 1 : 0);
        fail(long(std::max<std::size_t>(1, lines)), what + "no cue lines");
      }
      const std::size_t n = rows[0].fields.size();
      const row* odd = &rows[0];
      if (n == 2 || n == 3)
        odd = &*std::find_if(rows.begin(), rows.end(), [&](const row& r) { return r.fields.size() != n; });
      fail(odd->line, what + std::to_string(odd->fields.size()) + " fields");
    }
  }

  // ---- JSON ------------------------------------------------------------------------
  struct value {
    enum kind_t { null, boolean, number, string, array, object } kind = null;
    std::size_t at = 0;          // offset of its first character
    std::string text;            // a string's contents, a number's spelling
    double number_value = 0;
    std::vector<value> items;    // an array's items, an object's values
    std::vector<std::string> keys;  // an object's keys

    const value* member(const std::string& key) const {  // the last one wins, as in Python
      for (std::size_t k = keys.size(); k-- > 0;)
        if (keys[k] == key) return &items[k];
      return nullptr;
    }
  };

  static constexpr int max_depth = 512;

  [[noreturn]] void json_fail(std::size_t at, const std::string& what) const {
    fail(line_of(starts_, at), "not Rhubarb JSON (mouthCues of start, end, value): " + what);
  }

  void json_space() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\n' || text_[pos_] == '\r'))
      ++pos_;
  }

  std::string got() const {  // the whole character (a cut one would make the message not UTF-8)
    if (pos_ >= text_.size()) return "the end of the file";
    std::size_t len;
    code_point(text_, pos_, len);
    return quote(std::string_view(text_).substr(pos_, len));
  }

  void expect(char c, const char* what) {
    json_space();
    if (pos_ >= text_.size() || text_[pos_] != c) json_fail(pos_, std::string("expected ") + what + ", got " + got());
    ++pos_;
  }

  bool literal(std::string_view word) {
    if (text_.compare(pos_, word.size(), word) != 0) return false;
    pos_ += word.size();
    return true;
  }

  value parse_value(int depth) {
    json_space();
    value v;
    v.at = pos_;
    if (depth > max_depth) json_fail(pos_, "nested deeper than " + std::to_string(max_depth));
    if (pos_ >= text_.size()) json_fail(pos_, "expected a value, got the end of the file");
    const char c = text_[pos_];
    if (c == '{') {
      v.kind = value::object;
      ++pos_;
      json_space();
      if (pos_ < text_.size() && text_[pos_] == '}') return ++pos_, v;
      for (;;) {
        json_space();
        if (pos_ >= text_.size() || text_[pos_] != '"') json_fail(pos_, "expected a member name, got " + got());
        v.keys.push_back(parse_string());
        expect(':', "':'");
        v.items.push_back(parse_value(depth + 1));
        json_space();
        if (pos_ < text_.size() && text_[pos_] == ',') {
          ++pos_;
          continue;
        }
        expect('}', "',' or '}'");
        return v;
      }
    }
    if (c == '[') {
      v.kind = value::array;
      ++pos_;
      json_space();
      if (pos_ < text_.size() && text_[pos_] == ']') return ++pos_, v;
      for (;;) {
        v.items.push_back(parse_value(depth + 1));
        json_space();
        if (pos_ < text_.size() && text_[pos_] == ',') {
          ++pos_;
          continue;
        }
        expect(']', "',' or ']'");
        return v;
      }
    }
    if (c == '"') {
      v.kind = value::string;
      v.text = parse_string();
      return v;
    }
    if (literal("true") || literal("false")) return v.kind = value::boolean, v;
    if (literal("null")) return v;
    if (literal("NaN") || literal("Infinity") || literal("-Infinity")) {
      v.kind = value::number;
      v.text = text_.substr(v.at, pos_ - v.at);
      v.number_value = v.text == "NaN" ? std::nan("") : v.text[0] == '-' ? -HUGE_VAL : HUGE_VAL;
      return v;
    }
    if (c == '-' || (c >= '0' && c <= '9')) return parse_number();
    json_fail(pos_, "expected a value, got " + got());
  }

  // -?(0|[1-9][0-9]*)(.[0-9]+)?([eE][+-]?[0-9]+)?
  value parse_number() {
    value v;
    v.kind = value::number;
    v.at = pos_;
    const auto digits = [&] {
      const std::size_t from = pos_;
      while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') ++pos_;
      return pos_ - from;
    };
    if (text_[pos_] == '-') ++pos_;
    if (pos_ < text_.size() && text_[pos_] == '0') ++pos_;
    else if (digits() == 0) json_fail(pos_, "expected a digit, got " + got());
    if (pos_ < text_.size() && text_[pos_] == '.') {
      ++pos_;
      if (digits() == 0) json_fail(pos_, "expected a digit after '.', got " + got());
    }
    if (pos_ < text_.size() && (text_[pos_] == 'e' || text_[pos_] == 'E')) {
      ++pos_;
      if (pos_ < text_.size() && (text_[pos_] == '+' || text_[pos_] == '-')) ++pos_;
      if (digits() == 0) json_fail(pos_, "expected an exponent, got " + got());
    }
    v.text = text_.substr(v.at, pos_ - v.at);
    python_float(v.text, v.number_value);  // the grammar above is a float() spelling
    return v;
  }

  static void put_utf8(std::string& out, char32_t u) {
    if (u < 0x80) {
      out += char(u);
    } else if (u < 0x800) {
      out += char(0xC0 | (u >> 6));
      out += char(0x80 | (u & 0x3F));
    } else if (u < 0x10000) {
      out += char(0xE0 | (u >> 12));
      out += char(0x80 | ((u >> 6) & 0x3F));
      out += char(0x80 | (u & 0x3F));
    } else {
      out += char(0xF0 | (u >> 18));
      out += char(0x80 | ((u >> 12) & 0x3F));
      out += char(0x80 | ((u >> 6) & 0x3F));
      out += char(0x80 | (u & 0x3F));
    }
  }

  char32_t hex4() {
    if (text_.size() - pos_ < 4) json_fail(pos_, "expected 4 hex digits after \\u");
    char32_t u = 0;
    for (int k = 0; k < 4; ++k) {
      const char h = text_[pos_ + k];
      const int d = h >= '0' && h <= '9' ? h - '0' : h >= 'a' && h <= 'f' ? h - 'a' + 10 : h >= 'A' && h <= 'F' ? h - 'A' + 10 : -1;
      if (d < 0) json_fail(pos_, "expected 4 hex digits after \\u");
      u = u * 16 + char32_t(d);
    }
    pos_ += 4;
    return u;
  }

  // At the opening quote; the contents, escapes decoded.
  std::string parse_string() {
    const std::size_t open = pos_++;
    std::string out;
    for (;;) {
      if (pos_ >= text_.size()) json_fail(open, "unterminated string");
      const char c = text_[pos_];
      if (c == '"') {
        ++pos_;
        return out;
      }
      if (static_cast<unsigned char>(c) < 0x20) json_fail(pos_, "control character in a string");
      if (c != '\\') {
        out += c;
        ++pos_;
        continue;
      }
      if (++pos_ >= text_.size()) json_fail(open, "unterminated string");
      const char e = text_[pos_++];
      switch (e) {
        case '"': case '\\': case '/': out += e; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          char32_t u = hex4();
          if (u >= 0xDC00 && u <= 0xDFFF) json_fail(pos_, "a lone surrogate \\u escape");
          if (u >= 0xD800 && u <= 0xDBFF) {
            if (text_.compare(pos_, 2, "\\u") != 0) json_fail(pos_, "a lone surrogate \\u escape");
            pos_ += 2;
            const char32_t low = hex4();
            if (low < 0xDC00 || low > 0xDFFF) json_fail(pos_, "a lone surrogate \\u escape");
            u = 0x10000 + ((u - 0xD800) << 10) + (low - 0xDC00);
          }
          put_utf8(out, u);
          break;
        }
        default: {
          std::size_t len;
          code_point(text_, pos_ - 1, len);
          json_fail(pos_ - 1, "invalid escape \\" + text_.substr(pos_ - 1, len));
        }
      }
    }
  }

  double json_time(const value& c, const char* key, const std::string& cue) {
    const value* t = c.member(key);
    if (!t) json_fail(c.at, cue + "no '" + key + "'");
    const long line = line_of(starts_, t->at);
    const std::string where = "not Rhubarb JSON (mouthCues of start, end, value): " + cue;
    if (t->kind == value::string) return time(t->text, line, where);
    if (t->kind != value::number) json_fail(t->at, cue + key + ": expected a number");
    if (!std::isfinite(t->number_value) || t->number_value < 0)
      fail(line, where + "time " + t->text + " must be finite and >= 0");
    return t->number_value;
  }

  void read_json() {
    const value top = parse_value(0);
    json_space();
    if (pos_ < text_.size()) json_fail(pos_, "extra data after the JSON value");
    if (top.kind != value::object) json_fail(top.at, "expected an object");
    const value* cues = top.member("mouthCues");
    if (!cues) json_fail(top.at, "no 'mouthCues'");
    if (cues->kind != value::array) json_fail(cues->at, "mouthCues: expected an array");
    for (std::size_t k = 0; k < cues->items.size(); ++k) {
      const value& c = cues->items[k];
      const std::string cue = "cue " + std::to_string(k) + ": ";
      if (c.kind != value::object) json_fail(c.at, cue + "expected an object");
      const value* v = c.member("value");
      if (!v) json_fail(c.at, cue + "no 'value'");
      if (v->kind != value::string) json_fail(v->at, cue + "value: expected a string");
      const double start = json_time(c, "start", cue);
      const double end = json_time(c, "end", cue);
      add(v->text, start, end, line_of(starts_, c.at));
    }
    if (cues_.empty()) fail(line_of(starts_, cues->at), "timing file has no cues");
  }

  std::string text_;
  const std::string& name_;
  std::vector<std::size_t> starts_;
  std::size_t pos_ = 0;
  std::vector<lipsync_cue> cues_;
  std::vector<long> lines_;
};

}  // namespace

std::vector<lipsync_cue> lipsync_read(std::istream& in, const std::string& name_for_errors) {
  std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  return reader(std::move(text), name_for_errors).run();
}

std::vector<lipsync_cue> lipsync_read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw invalid_input("cannot read timing file '" + path + "': " + std::strerror(errno));
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw invalid_input("cannot read timing file '" + path + "': a folder");
  return lipsync_read(in, path);
}

}  // namespace marionette
