#include "marionette/mocap/bvh_read.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "marionette/error.h"

using namespace marionette;

namespace {

take read(const std::string& text) {
  std::istringstream in(text);
  return bvh_read(in, "t.bvh");
}

// The message of the invalid_input that reading `text` throws ("" if none).
std::string error_of(const std::string& text) {
  try {
    read(text);
  } catch (const invalid_input& e) {
    return e.what();
  }
  return "";
}

const char* const two_joints =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "  OFFSET 1 2 3\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT Chest\n"
    "  {\n"
    "    OFFSET 0 4.5 -0.25\n"
    "    CHANNELS 3 Yrotation Xrotation Zrotation\n"
    "    End Site\n"
    "    {\n"
    "      OFFSET 0 1e-1 0\n"
    "    }\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.0333333\n"
    "1 2 3 10 20 30 40 50 60\n"
    "-1.5 +2 3e2 0 0 0 -0 1 2\n";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

}  // namespace

TEST(mocap_bvh_read, two_joint_hierarchy_and_motion) {
  const take t = read(two_joints);
  ASSERT_EQ(t.names, (std::vector<std::string>{"Hips", "Chest"}));
  EXPECT_EQ(t.parents, (std::vector<int>{-1, 0}));
  EXPECT_EQ(t.offsets.row(0), Eigen::RowVector3d(1, 2, 3));
  EXPECT_EQ(t.offsets.row(1), Eigen::RowVector3d(0, 4.5, -0.25));
  EXPECT_TRUE(t.end_sites.row(0).array().isNaN().all());
  EXPECT_EQ(t.end_sites.row(1), Eigen::RowVector3d(0, 0.1, 0));
  using c = channel;
  EXPECT_EQ(t.channels[0], (std::vector<channel>{c::x_position, c::y_position, c::z_position, c::z_rotation,
                                                 c::x_rotation, c::y_rotation}));
  EXPECT_EQ(t.channels[1], (std::vector<channel>{c::y_rotation, c::x_rotation, c::z_rotation}));
  EXPECT_EQ(t.channel_start, (std::vector<int>{0, 6}));
  EXPECT_EQ(t.axes.row(1), Eigen::RowVector4d(1, 0, 0, 0));
  EXPECT_DOUBLE_EQ(t.frame_time, 0.0333333);
  ASSERT_EQ(t.motion.rows(), 2);
  ASSERT_EQ(t.motion.cols(), 9);
  EXPECT_EQ(t.motion(0, 8), 60);
  EXPECT_EQ(t.motion(1, 0), -1.5);
  EXPECT_EQ(t.motion(1, 1), 2);
  EXPECT_EQ(t.motion(1, 2), 300);
}

TEST(mocap_bvh_read, crlf_tabs_and_blank_lines_read_the_same) {
  std::string crlf;
  for (char ch : std::string(two_joints)) {
    if (ch == '\n') crlf += "\r\n";
    else if (ch == ' ') crlf += " \t ";
    else crlf += ch;
  }
  crlf = replace(crlf, "MOTION", "\r\n\r\nMOTION");
  crlf = replace(crlf, "-1.5", "\r\n  \r\n-1.5");
  const take a = read(two_joints), b = read(crlf);
  EXPECT_EQ(a.names, b.names);
  EXPECT_EQ(a.offsets, b.offsets);
  EXPECT_EQ(a.motion, b.motion);
  EXPECT_EQ(a.channels, b.channels);
}

TEST(mocap_bvh_read, several_roots_and_zero_channel_joints) {
  const take t = read(
      "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n"
      "JOINT A1\n{\nOFFSET 1 0 0\nCHANNELS 0\n}\n}\n"
      "ROOT B\n{\nOFFSET 5 0 0\nJOINT B1\n{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n}\n}\n"
      "MOTION\nFrames: 3\nFrame Time: 0.01\n1 2 3 4\n5 6 7 8\n9 10 11 12\n");
  EXPECT_EQ(t.parents, (std::vector<int>{-1, 0, -1, 2}));
  EXPECT_TRUE(t.channels[1].empty());
  EXPECT_TRUE(t.channels[2].empty());  // no CHANNELS line at all
  EXPECT_EQ(t.channel_start, (std::vector<int>{0, 3, 3, 3}));
  EXPECT_EQ(t.motion(2, 3), 12);
}

TEST(mocap_bvh_read, a_stream_longer_than_the_read_chunk) {
  // 200k frames (several MB) cross many chunk boundaries, mid-number included.
  std::string s = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 2 Xrotation Yposition\n}\nMOTION\n"
                  "Frames: 200000\nFrame Time: 0.01\n";
  for (int f = 0; f < 200000; ++f) s += std::to_string(f) + ".25 " + std::to_string(-f) + "e-3\n";
  const take t = read(s);
  ASSERT_EQ(t.motion.rows(), 200000);
  for (int f = 0; f < 200000; f += 997) {
    EXPECT_EQ(t.motion(f, 0), f + 0.25);
    EXPECT_EQ(t.motion(f, 1), -f * 1e-3);
  }
}

// Every bad file: its error names the line and what was expected.
TEST(mocap_bvh_read, bad_files_name_the_line) {
  const std::string good = two_joints;
  struct bad {
    std::string text, message;
  };
  const bad cases[] = {
      {good.substr(0, good.find("-1.5")), "t.bvh:19: the file ends after 1 of the 2 frames"},
      {good.substr(0, good.find("JOINT")), "t.bvh:6: the file ends early: expected '}' closing joint 'Hips'"},
      {replace(good, "40 50 60", "40 50"), "t.bvh:19: expected 9 numbers (one per channel) in frame 1, got 8"},
      {replace(good, "40 50 60", "40 50 60 70"), "t.bvh:19: more than 9 numbers (one per channel) in frame 1"},
      {replace(good, "-1.5", "abc"), "t.bvh:20: expected a number, got 'abc' (value 1 of frame 2)"},
      {replace(good, "-1.5", "1.5x"), "t.bvh:20: expected a number, got '1.5x'"},
      {replace(good, "-1.5", "nan"), "t.bvh:20: value 1 of frame 2 is not finite: 'nan'"},
      {replace(good, " 60", " -inf"), "t.bvh:19: value 9 of frame 1 is not finite: '-inf'"},
      {replace(good, " 60", " 1e999"), "t.bvh:19: value 9 of frame 1 is not finite"},
      {replace(good, "OFFSET 0 4.5", "OFFSET 0 nan"), "t.bvh:8: 3 numbers after OFFSET is not finite"},
      {replace(good, "OFFSET 0 4.5 -0.25", "OFFSET 0 4.5"), "t.bvh:9: expected 3 numbers after OFFSET, got 'CHANNELS'"},
      {replace(good, "  JOINT Chest", "  JIONT Chest"), "t.bvh:6: unknown keyword 'JIONT' in joint 'Hips'"},
      {replace(good, "JOINT Chest", "JOINT Hips"), "t.bvh:6: duplicate joint name 'Hips'"},
      {replace(good, "Frames: 2", "Frames: 0"), "t.bvh:17: the take has zero frames"},
      {replace(good, "Frames: 2", "Frames: 3"), "t.bvh:20: the file ends after 2 of the 3 frames"},
      {replace(good, "Frames: 2", "Frames: 1"), "t.bvh:20: more frames than the 1 that Frames: says"},
      {replace(good, "Frames: 2", "Frames: two"), "t.bvh:17: expected a frame count after Frames:, got 'two'"},
      {replace(good, "Frame Time: 0.0333333", "Frame Time: 0"), "t.bvh:18: the frame time must be positive"},
      {replace(good, "Yrotation Xrotation Zrotation", "Yrotation Xrot Zrotation"),
       "t.bvh:9: expected 3 channel names (Xposition ... Zrotation) after CHANNELS 3, got 'Xrot'"},
      {replace(good, "CHANNELS 3", "CHANNELS 7"), "t.bvh:9: expected a channel count from 0 to 6 after CHANNELS"},
      {replace(good, "Yrotation Xrotation Zrotation", "Yrotation Yrotation Zrotation"),
       "t.bvh:9: channel Yrotation twice in joint 'Chest'"},
      {replace(good, "  JOINT Chest\n  {", "  JOINT Chest\n"), "t.bvh:8: expected '{' after JOINT Chest, got 'OFFSET'"},
      {replace(good, "    }\n  }\n}\nMOTION", "    }\n  }\nMOTION"),
       "t.bvh:15: expected '}' closing joint 'Hips' before MOTION"},
      {replace(good, "HIERARCHY", "HIERARCHIE"), "t.bvh:1: expected HIERARCHY at the start of the file, got 'HIERARCHIE'"},
      {replace(good, "ROOT Hips", "ROOT"), "t.bvh:2: expected a joint name after ROOT"},
      {replace(good, "MOTION\n", "MOTION\nFrames: 2\n"), "t.bvh:18: expected 'Frame Time:' after Frames, got 'Frames:'"},
      {"", "t.bvh:1: the file ends early: expected HIERARCHY"},  // line 1 of an empty file, not 0
      {replace(good, "JOINT Chest", "JOINT Chest {{"), "t.bvh:6: expected a joint name without braces"},
      {replace(good, "JOINT Chest", "JOINT Ch\rest"), "t.bvh:6: expected a joint name without braces or carriage"},
  };
  for (const bad& b : cases) {
    const std::string e = error_of(b.text);
    EXPECT_EQ(e.substr(0, b.message.size()), b.message) << "got: " << e;
  }
}

TEST(mocap_bvh_read, names_keep_inner_spaces_and_an_attached_brace_opens_the_block) {
  const take t = read(replace(replace(two_joints, "ROOT Hips\n{", "ROOT Hips{"), "JOINT Chest", "JOINT Upper  Chest "));
  EXPECT_EQ(t.names, (std::vector<std::string>{"Hips", "Upper  Chest"}));
}

TEST(mocap_bvh_read, a_lying_frame_count_fails_without_claiming_its_memory) {
  const std::string e = error_of(replace(two_joints, "Frames: 2", "Frames: 4000000000000"));
  EXPECT_EQ(e.substr(0, 37), "t.bvh:20: the file ends after 2 of th");
}

TEST(mocap_bvh_read, a_missing_file_is_named) {
  try {
    bvh_read(std::string("/nonexistent/walk.bvh"));
    FAIL();
  } catch (const invalid_input& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/walk.bvh: cannot open the file");
  }
}
