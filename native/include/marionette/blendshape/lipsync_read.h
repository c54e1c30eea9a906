#pragma once
// Read a lip-sync timing file: the cues (phoneme or mouth shape, start, end) in seconds.
//
// Three formats, told apart as the add-on always has: a name ending ".json" (any
// case) or a text whose first non-blank character is '{' is Rhubarb JSON, else TSV.
//   simple TSV    phoneme start end per line; an optional header line (three fields,
//                 the second not a number)
//   Rhubarb TSV   start shape per line; each cue ends where the next starts, the last
//                 lasts no time
//   Rhubarb JSON  {"mouthCues": [{"start": s, "end": e, "value": "A"}, ...], ...}
// TSV: blank lines and lines starting with '#' are skipped; fields are split at each
// tab and at each other run of whitespace (so two tabs make an empty field), every
// line having two fields or every line three. Lines end at \n, \r\n, \r and the other
// breaks Python's str.splitlines knows; whitespace is Python's str.isspace. Times are
// Python float() spellings (no '_' digit separators), finite and >= 0.
// JSON is strict RFC 8259 plus NaN / Infinity (as Python's json reads, then refused
// as times); a start or end may be a number or a string holding one, a value must be
// a string; other members (metadata) are read and ignored; nesting stops at 512.
// The text must be UTF-8.
//
// Bad input throws invalid_input naming "name:line:" and what is wrong, worded as
// the add-on's Python reader worded it ("t.tsv:2: 'soon' is not a time in seconds",
// "t.json:1: not Rhubarb JSON (mouthCues of start, end, value): ...", "cue 'A' ends
// (0.3 s) before it starts (0.5 s)"), and for zero cues.
#include <istream>
#include <string>
#include <vector>

namespace marionette {

struct lipsync_cue {
  std::string phoneme;  // as written (UTF-8)
  double start = 0, end = 0;
};

//   in               the file's bytes
//   name_for_errors  what errors call it; also decides JSON by its ".json" ending
std::vector<lipsync_cue> lipsync_read(std::istream& in, const std::string& name_for_errors);

// The file at `path` (errors name it as given; one that cannot be opened:
// "cannot read timing file 'path': reason").
std::vector<lipsync_cue> lipsync_read(const std::string& path);

}  // namespace marionette
