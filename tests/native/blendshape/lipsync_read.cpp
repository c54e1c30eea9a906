#include "marionette/blendshape/lipsync_read.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "marionette/error.h"

using namespace marionette;

namespace {

std::vector<lipsync_cue> read(const std::string& text, const std::string& name = "t.tsv") {
  std::istringstream in(text);
  return lipsync_read(in, name);
}

// The message of the invalid_input that reading `text` throws ("" if none).
std::string error_of(const std::string& text, const std::string& name = "t.tsv") {
  try {
    read(text, name);
  } catch (const invalid_input& e) {
    return e.what();
  }
  return "";
}

void expect_cues(const std::vector<lipsync_cue>& got, const std::vector<lipsync_cue>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t k = 0; k < want.size(); ++k) {
    EXPECT_EQ(got[k].phoneme, want[k].phoneme) << k;
    EXPECT_EQ(got[k].start, want[k].start) << k;
    EXPECT_EQ(got[k].end, want[k].end) << k;
  }
}

}  // namespace

TEST(LipsyncRead, SimpleTsvWithHeaderCommentsBlankLinesAndCrlf) {
  expect_cues(read("phoneme\tstart\tend\r\n# a comment\r\n\r\nsil\t0\t0.5\r\n  M\t0.5\t1\r\nAA 1 1.5"),
              {{"sil", 0, 0.5}, {"M", 0.5, 1}, {"AA", 1, 1.5}});
}

TEST(LipsyncRead, RhubarbTsvCuesEndWhereTheNextStarts) {
  expect_cues(read("0.00\tX\n0.25\tA\n0.75\tX\n"), {{"X", 0, 0.25}, {"A", 0.25, 0.75}, {"X", 0.75, 0.75}});
}

TEST(LipsyncRead, RhubarbJson) {
  const std::string json = R"({"metadata": {"soundFile": "a.wav", "duration": 0.5},
  "mouthCues": [
    {"start": 0.00, "end": 0.25, "value": "X"},
    {"value": "\u00e9\ud83d\ude00", "start": "0.25", "end": 5e-1}
  ]})";
  expect_cues(read(json, "t.json"), {{"X", 0, 0.25}, {"\xc3\xa9\xf0\x9f\x98\x80", 0.25, 0.5}});
  // Told by its first character whatever the name; by the name whatever the text.
  expect_cues(read("  \n" + json, "t.tsv"), {{"X", 0, 0.25}, {"\xc3\xa9\xf0\x9f\x98\x80", 0.25, 0.5}});
  EXPECT_NE(error_of("0\tX\n", "T.JSON").find("T.JSON:1: not Rhubarb JSON (mouthCues of start, end, value)"),
            std::string::npos);
}

TEST(LipsyncRead, FieldsSplitAsPythonsRegexDoes) {
  // A tab alone is one separator, so two tabs leave an empty field; other whitespace
  // runs (with tabs in them) are one, Unicode spaces included (U+00A0, U+3000).
  EXPECT_EQ(error_of("A\t0\t1\nB\t\t1\t2\n"),
            "t.tsv:2: neither phoneme/start/end TSV nor Rhubarb TSV (start, shape): 4 fields");
  expect_cues(read("A \t0\xc2\xa0\xc2\xa0" "1\nB\xe3\x80\x80" "1 2\n"), {{"A", 0, 1}, {"B", 1, 2}});
  // Python's other line breaks count lines (U+2028, form feed).
  EXPECT_EQ(error_of("A\t0\t1\xe2\x80\xa8\x0c" "B\tx\t2\n"), "t.tsv:3: 'x' is not a time in seconds");
}

TEST(LipsyncRead, TimesArePythonFloatSpellings) {
  expect_cues(read("A +1 2.\nB 0 1e-400\nC .5 1\n"), {{"A", 1, 2}, {"B", 0, 0}, {"C", 0.5, 1}});
  EXPECT_EQ(error_of("A\t0\t1\nB\t+-1\t2\n"), "t.tsv:2: '+-1' is not a time in seconds");
  EXPECT_EQ(error_of("A\t0\t1\nB\tnan(1)\t2\n"), "t.tsv:2: 'nan(1)' is not a time in seconds");
  EXPECT_EQ(error_of("A\t0\t1\nB\t0x1\t2\n"), "t.tsv:2: '0x1' is not a time in seconds");
  EXPECT_EQ(error_of("A\t0\tinf\n"), "t.tsv:1: time 'inf' must be finite and >= 0");
  EXPECT_EQ(error_of("A\t0\t1e999\n"), "t.tsv:1: time '1e999' must be finite and >= 0");
  EXPECT_EQ(error_of("0\tA\n-1\tB\n"), "t.tsv:2: time '-1' must be finite and >= 0");
}

TEST(LipsyncRead, ErrorsNameTheLine) {
  EXPECT_EQ(error_of("AA\t0\t0.5\nB\tsoon\tlater\n"), "t.tsv:2: 'soon' is not a time in seconds");
  EXPECT_EQ(error_of("A\t0\t1\n\nB\t2\t1.5\n"), "t.tsv:3: cue 'B' ends (1.5 s) before it starts (2 s)");
  EXPECT_EQ(error_of("0.5\tA\n0.25\tB\n"), "t.tsv:1: cue 'A' ends (0.25 s) before it starts (0.5 s)");
  EXPECT_EQ(error_of("A\t0\t1\n0\tB\n"), "t.tsv:2: neither phoneme/start/end TSV nor Rhubarb TSV (start, shape): 2 fields");
  EXPECT_EQ(error_of("A\n"), "t.tsv:1: neither phoneme/start/end TSV nor Rhubarb TSV (start, shape): 1 fields");
  EXPECT_EQ(error_of(""), "t.tsv:1: neither phoneme/start/end TSV nor Rhubarb TSV (start, shape): no cue lines");
  EXPECT_EQ(error_of("phoneme\tstart\tend\n# nothing\n"),
            "t.tsv:2: neither phoneme/start/end TSV nor Rhubarb TSV (start, shape): no cue lines");
  EXPECT_EQ(error_of("A\t0\t1\nB\t1\t\xff\n"), "t.tsv:2: cannot read timing file: not UTF-8 text (byte 10)");
  EXPECT_EQ(error_of("A\t0\t1\n\xed\xa0\x80\n"), "t.tsv:2: cannot read timing file: not UTF-8 text (byte 6)");
}

TEST(LipsyncRead, JsonErrorsNameTheLine) {
  const std::string bad = "not Rhubarb JSON (mouthCues of start, end, value): ";
  EXPECT_EQ(error_of("{not json", "t.json"), "t.json:1: " + bad + "expected a member name, got 'n'");
  EXPECT_EQ(error_of("{\"mouthCues\": [\n{\"start\": 0, \"end\": 1, \"value\": \"A\"},\n]}", "t.json"),
            "t.json:3: " + bad + "expected a value, got ']'");
  EXPECT_EQ(error_of("{\"metadata\": {}}", "t.json"), "t.json:1: " + bad + "no 'mouthCues'");
  EXPECT_EQ(error_of("[]", "t.json"), "t.json:1: " + bad + "expected an object");
  EXPECT_EQ(error_of("{\"mouthCues\": {}}", "t.json"), "t.json:1: " + bad + "mouthCues: expected an array");
  EXPECT_EQ(error_of("{\"mouthCues\":\n []}", "t.json"), "t.json:2: timing file has no cues");
  EXPECT_EQ(error_of("{\"mouthCues\": [{\"start\": 0,\n \"end\": -0.5, \"value\": \"A\"}]}", "t.json"),
            "t.json:2: " + bad + "cue 0: time -0.5 must be finite and >= 0");
  EXPECT_EQ(error_of("{\"mouthCues\": [{\"start\": NaN, \"end\": 1, \"value\": \"A\"}]}", "t.json"),
            "t.json:1: " + bad + "cue 0: time NaN must be finite and >= 0");
  EXPECT_EQ(error_of("{\"mouthCues\": [{\"start\": \"soon\", \"end\": 1, \"value\": \"A\"}]}", "t.json"),
            "t.json:1: " + bad + "cue 0: 'soon' is not a time in seconds");
  EXPECT_EQ(error_of("{\"mouthCues\": [{\"start\": 0, \"end\": 1}]}", "t.json"), "t.json:1: " + bad + "cue 0: no 'value'");
  EXPECT_EQ(error_of("{\"mouthCues\": [{\"start\": 0, \"end\": 1, \"value\": 3}]}", "t.json"),
            "t.json:1: " + bad + "cue 0: value: expected a string");
  EXPECT_EQ(error_of("{\"mouthCues\": [{\"start\": true, \"end\": 1, \"value\": \"A\"}]}", "t.json"),
            "t.json:1: " + bad + "cue 0: start: expected a number");
  EXPECT_EQ(error_of("{\"mouthCues\": [\n{\"start\": 1, \"end\": 0.5, \"value\": \"A\"}]}", "t.json"),
            "t.json:2: cue 'A' ends (0.5 s) before it starts (1 s)");
  EXPECT_EQ(error_of("{\"mouthCues\": []} x", "t.json"), "t.json:1: " + bad + "extra data after the JSON value");
  EXPECT_EQ(error_of("{\"mouthCues\": [\"\\ud800\"]}", "t.json"), "t.json:1: " + bad + "a lone surrogate \\u escape");
  EXPECT_EQ(error_of("{\"a\": 01}", "t.json"), "t.json:1: " + bad + "expected ',' or '}', got '1'");
  EXPECT_EQ(error_of("{\"a\": \"x\ny\"}", "t.json"), "t.json:1: " + bad + "control character in a string");
  EXPECT_EQ(error_of(std::string(600, '['), "t.json"), "t.json:1: " + bad + "nested deeper than 512");
}

TEST(LipsyncRead, FromAFile) {
  const std::string path = testing::TempDir() + "lipsync_read_test.tsv";
  std::ofstream(path, std::ios::binary) << "0\tA\n0.5\tX\n";
  expect_cues(lipsync_read(path), {{"A", 0, 0.5}, {"X", 0.5, 0.5}});
  std::remove(path.c_str());
  try {
    lipsync_read(path);
    FAIL() << "read a missing file";
  } catch (const invalid_input& e) {
    EXPECT_EQ(std::string(e.what()).rfind("cannot read timing file '" + path + "': ", 0), 0u) << e.what();
  }
}
