#include "marionette/mocap/asf_read.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <istream>
#include <limits>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "asf_lines.h"
#include "marionette/error.h"

namespace marionette {
namespace {

constexpr double nan_value = std::numeric_limits<double>::quiet_NaN();
constexpr double degrees_per_radian = 180.0 / 3.14159265358979323846;

using Lines = mocap_detail::asf_lines;

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

bool is_rotation(channel c) { return c >= channel::x_rotation; }

// An Euler order token ("XYZ", any case): the axes in the order they apply.
std::array<int, 3> euler_order(const Lines& r, std::string_view token) {
  const std::string s = lower(token);
  if (s.size() != 3 || std::count(s.begin(), s.end(), 'x') != 1 || std::count(s.begin(), s.end(), 'y') != 1 ||
      std::count(s.begin(), s.end(), 'z') != 1)
    r.fail("'" + std::string(token) + "' is not a rotation order (a permutation of XYZ)");
  return {s[0] - 'x', s[1] - 'x', s[2] - 'x'};
}

// The rotation of angles (about X, Y, Z, in degrees) applied in `order`, first to last.
Eigen::Quaterniond euler(const Eigen::Vector3d& degrees, const std::array<int, 3>& order) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (int k : order) q = Eigen::Quaterniond(Eigen::AngleAxisd(degrees(k) / degrees_per_radian,
                                                               Eigen::Vector3d::Unit(k))) * q;
  return q;
}

struct Bone {
  std::string name;
  int line = 0, name_line = 0;  // its 'begin' and 'name' lines
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
  double length = 0;
  bool has_direction = false, has_length = false;
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();  // angles about X, Y, Z in the ASF's unit
  std::array<int, 3> axis_order{0, 1, 2};
  std::vector<channel> dof;  // AMC value order
  int dof_line = 0, limits = 0, limits_line = 0;
};

struct Root {
  std::vector<channel> order;  // AMC value order
  std::array<int, 3> axis_order{0, 1, 2};
  Eigen::Vector3d position = Eigen::Vector3d::Zero(), orientation = Eigen::Vector3d::Zero();
  int orientation_line = 0, position_line = 0;
};

struct Skeleton {
  Root root;
  std::vector<Bone> bones;  // file order
  bool radians = false;     // :units angle
  bool has_root = false, has_hierarchy = false;
  struct Link { int line; std::vector<std::string> names; };
  std::vector<Link> hierarchy;
};

enum class Section { preamble, version, name, units, documentation, root, bonedata, hierarchy };

Section section_named(const Lines& r, std::string_view token) {
  static const std::pair<const char*, Section> sections[] = {
      {":version", Section::version}, {":name", Section::name}, {":units", Section::units},
      {":documentation", Section::documentation}, {":root", Section::root}, {":bonedata", Section::bonedata},
      {":hierarchy", Section::hierarchy}};
  const std::string s = lower(token);
  for (const auto& [name, section] : sections)
    if (s == name) return section;
  r.fail("unknown section '" + std::string(token) + "'");
}

// A dof or root-order token: rx ry rz (and tx ty tz for the root), any case.
channel channel_token(const Lines& r, std::string_view token, bool root) {
  const std::string s = lower(token);
  if (s.size() == 2 && (s[0] == 'r' || s[0] == 't') && s[1] >= 'x' && s[1] <= 'z') {
    const int axis = s[1] - 'x';
    if (s[0] == 'r') return static_cast<channel>(3 + axis);
    if (root) return static_cast<channel>(axis);
    r.fail("translation dof '" + std::string(token) + "' on a bone is not supported (only the root moves)");
  }
  if (s == "l" && !root) r.fail("length dof 'l' is not supported");
  r.fail("unknown " + std::string(root ? "root order" : "dof") + " token '" + std::string(token) + "'");
}

std::vector<channel> channel_list(const Lines& r, bool root) {
  std::vector<channel> list;
  for (size_t i = 1; i < r.size(); ++i) {
    const channel c = channel_token(r, r[i], root);
    if (std::find(list.begin(), list.end(), c) != list.end()) r.fail("'" + std::string(r[i]) + "' given twice");
    list.push_back(c);
  }
  return list;
}

void read_bone_line(const Lines& r, Bone& bone, bool& in_limits) {
  const std::string key = lower(r[0]);
  const bool number_first = std::isdigit(static_cast<unsigned char>(r[0][0])) || r[0][0] == '-' ||
                            r[0][0] == '+' || r[0][0] == '.' || key.rfind("inf", 0) == 0 ||
                            key.rfind("nan", 0) == 0;
  if (in_limits && number_first) {  // a limits line continued: "(-70.0 70.0)"
    for (size_t i = 0; i < r.size(); ++i) r.number_at(i, "limits", true);
    bone.limits += static_cast<int>(r.size());
    return;
  }
  in_limits = false;
  if (key == "id") {
    r.expect_size(2, "id");
  } else if (key == "name") {
    r.expect_size(2, "name");
    bone.name = std::string(r[1]);
    bone.name_line = r.number();
  } else if (key == "direction") {
    bone.direction = r.numbers(1, 3, "direction");
    bone.has_direction = true;
  } else if (key == "length") {
    bone.length = r.numbers(1, 1, "length")(0);
    if (bone.length < 0) r.fail("negative length");
    bone.has_length = true;
  } else if (key == "axis") {
    if (r.size() != 5) r.fail("expected 3 numbers and a rotation order after axis, got " + std::to_string(r.size() - 1) + " values");
    bone.axis_order = euler_order(r, r[4]);
    for (int k = 0; k < 3; ++k) bone.axis(k) = r.number_at(1 + k, "axis");
  } else if (key == "dof") {
    if (r.size() < 2) r.fail("dof lists no channels");
    bone.dof = channel_list(r, false);
    bone.dof_line = r.number();
  } else if (key == "limits") {
    for (size_t i = 1; i < r.size(); ++i) r.number_at(i, "limits", true);
    bone.limits = static_cast<int>(r.size()) - 1;
    bone.limits_line = r.number();
    in_limits = true;
  } else if (key == "bodymass" || key == "cofmass") {
    r.numbers(1, 1, key);
  } else {
    r.fail("unknown keyword '" + std::string(r[0]) + "' in a bone");
  }
}

void finish_bone(const Lines& r, const Bone& bone) {
  if (bone.name.empty()) r.fail("the bone begun on line " + std::to_string(bone.line) + " has no name");
  if (!bone.has_direction) r.fail("bone '" + bone.name + "' has no direction");
  if (!bone.has_length) r.fail("bone '" + bone.name + "' has no length");
  if (bone.direction.norm() == 0 && bone.length > 0) r.fail("bone '" + bone.name + "' has a zero direction");
  if (bone.limits_line && bone.limits != 2 * static_cast<int>(bone.dof.size()))
    r.fail_at(bone.limits_line, "limits give " + std::to_string(bone.limits) + " values for " +
                                    std::to_string(bone.dof.size()) + " dof (expected a (min max) pair for each)");
}

Skeleton read_asf(Lines& r) {
  Skeleton s;
  Section section = Section::preamble;
  std::vector<Section> seen;
  std::unordered_map<std::string, int> names{{"root", -1}};
  bool in_bone = false, in_limits = false, in_hierarchy = false, hierarchy_ended = false;
  Bone bone;
  while (r.next()) {
    if (r[0][0] == ':') {
      if (in_bone) r.fail("section " + std::string(r[0]) + " inside the bone begun on line " +
                          std::to_string(bone.line) + " (no 'end')");
      if (in_hierarchy) r.fail("section " + std::string(r[0]) + " inside :hierarchy (no 'end')");
      section = section_named(r, r[0]);
      if (std::find(seen.begin(), seen.end(), section) != seen.end()) r.fail("a second " + lower(r[0]) + " section");
      seen.push_back(section);
      if (section == Section::version) {
        r.expect_size(2, ":version");
        r.number_at(1, ":version");
      } else if (section == Section::name) {
        if (r.size() < 2) r.fail("expected a name after :name");
      } else if (section != Section::documentation && r.size() != 1) {
        r.fail("unexpected '" + std::string(r[1]) + "' after " + std::string(r[0]));
      }
      if (section == Section::root) s.has_root = true;
      if (section == Section::hierarchy) s.has_hierarchy = true;
      continue;
    }
    const std::string key = lower(r[0]);
    switch (section) {
      case Section::preamble:
        r.fail("expected a section keyword such as :version, got '" + std::string(r[0]) + "'");
      case Section::version:
      case Section::name:
        r.fail("unexpected '" + std::string(r[0]) + "' after the skeleton's " +
               (section == Section::version ? ":version" : ":name"));
      case Section::documentation:
        break;  // free text up to the next section
      case Section::units:
        if (key == "mass") {
          r.numbers(1, 1, "mass");
        } else if (key == "length") {
          if (r.numbers(1, 1, "length")(0) <= 0) r.fail("the length unit must be positive");
        } else if (key == "angle") {
          r.expect_size(2, "angle");
          const std::string unit = lower(r[1]);
          if (unit != "deg" && unit != "rad") r.fail("angle unit '" + std::string(r[1]) + "' is not deg or rad");
          s.radians = unit == "rad";
        } else {
          r.fail("unknown keyword '" + std::string(r[0]) + "' in :units");
        }
        break;
      case Section::root:
        if (key == "order") {
          s.root.order = channel_list(r, true);
        } else if (key == "axis") {
          r.expect_size(2, "axis");
          s.root.axis_order = euler_order(r, r[1]);
        } else if (key == "position") {
          s.root.position = r.numbers(1, 3, "position");
          s.root.position_line = r.number();
        } else if (key == "orientation") {
          s.root.orientation = r.numbers(1, 3, "orientation");
          s.root.orientation_line = r.number();
        } else {
          r.fail("unknown keyword '" + std::string(r[0]) + "' in :root");
        }
        break;
      case Section::bonedata:
        if (!in_bone) {
          if (key != "begin") r.fail("expected 'begin' in :bonedata, got '" + std::string(r[0]) + "'");
          r.expect_size(1, "begin");
          bone = Bone();
          bone.line = r.number();
          in_bone = true;
        } else if (key == "end") {
          r.expect_size(1, "end");
          finish_bone(r, bone);
          if (!names.emplace(bone.name, static_cast<int>(s.bones.size())).second)
            r.fail_at(bone.name_line, "duplicate bone name '" + bone.name + "'");
          s.bones.push_back(std::move(bone));
          in_bone = in_limits = false;
        } else if (key == "begin") {
          r.fail("'begin' inside the bone begun on line " + std::to_string(bone.line) + " (no 'end')");
        } else {
          read_bone_line(r, bone, in_limits);
        }
        break;
      case Section::hierarchy:
        if (hierarchy_ended) r.fail("unexpected '" + std::string(r[0]) + "' after the hierarchy's 'end'");
        if (!in_hierarchy) {
          if (key != "begin" || r.size() != 1) r.fail("expected 'begin' in :hierarchy, got '" + std::string(r[0]) + "'");
          in_hierarchy = true;
        } else if (key == "end" && r.size() == 1) {
          in_hierarchy = false;
          hierarchy_ended = true;
        } else {
          Skeleton::Link link{r.number(), {}};
          for (size_t i = 0; i < r.size(); ++i) link.names.emplace_back(r[i]);
          s.hierarchy.push_back(std::move(link));
        }
        break;
    }
  }
  if (in_bone) r.fail("the file ends inside the bone begun on line " + std::to_string(bone.line) + " (no 'end')");
  if (in_hierarchy) r.fail("the file ends inside :hierarchy (no 'end')");
  if (!s.has_root) r.fail("no :root section");
  if (!s.bones.empty() && !s.has_hierarchy) r.fail("no :hierarchy section for the bones");
  return s;
}

// Joint order (bone indices, -1 = root) depth first from root, and each one's parent
// among them; checks that :hierarchy names known bones and makes one tree.
void resolve_hierarchy(const Lines& r, const Skeleton& s, std::vector<int>& order, std::vector<int>& parent) {
  const int B = static_cast<int>(s.bones.size());
  std::unordered_map<std::string, int> index{{"root", B}};  // root is node B here
  for (int b = 0; b < B; ++b) index.emplace(s.bones[b].name, b);
  std::vector<std::vector<int>> children(B + 1);
  std::vector<int> parent_of(B + 1, -1), link_line(B + 1, 0);
  auto lookup = [&](int line, const std::string& name) {
    const auto it = index.find(name);
    if (it == index.end()) r.fail_at(line, "unknown bone '" + name + "' in :hierarchy");
    return it->second;
  };
  for (const auto& link : s.hierarchy) {
    const int p = lookup(link.line, link.names[0]);
    for (size_t i = 1; i < link.names.size(); ++i) {
      const int c = lookup(link.line, link.names[i]);
      if (c == B) r.fail_at(link.line, "root made a child of '" + link.names[0] + "' (a cycle)");
      if (c == p) r.fail_at(link.line, "'" + link.names[i] + "' made its own child (a cycle)");
      if (parent_of[c] >= 0)
        r.fail_at(link.line, "'" + link.names[i] + "' has a second parent, '" + link.names[0] + "' (line " +
                                 std::to_string(link_line[c]) + " gave it one)");
      parent_of[c] = p;
      link_line[c] = link.line;
      children[p].push_back(c);
    }
  }
  std::vector<int> joint_of(B + 1, -1);
  std::vector<int> stack{B};
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    joint_of[n] = static_cast<int>(order.size());
    order.push_back(n == B ? -1 : n);
    parent.push_back(n == B ? -1 : joint_of[parent_of[n]]);
    for (auto it = children[n].rbegin(); it != children[n].rend(); ++it) stack.push_back(*it);
  }
  for (int b = 0; b < B; ++b) {
    if (joint_of[b] >= 0) continue;
    if (parent_of[b] < 0) r.fail_at(s.bones[b].line, "bone '" + s.bones[b].name + "' is not in :hierarchy");
    r.fail_at(link_line[b], "'" + s.bones[b].name + "' is not reachable from root (a cycle)");
  }
}

// The bone from its joint to its tip: unit direction times length.
Eigen::RowVector3d bone_vector(const Bone& bone) {
  if (bone.length == 0) return Eigen::RowVector3d::Zero();
  return bone.direction.normalized().transpose() * bone.length;
}

// How one joint's AMC values land in the take: value v goes to column column[v] of
// the motion, times scale[v] (degrees per angle unit for rotations), plus add[v].
struct ValueMap {
  std::vector<int> column;
  std::vector<double> add;
  std::vector<bool> rotation;
};

// The take's channels for values in AMC order: positions first (file order), then the
// rotations reversed, since the first listed applies first and take.h's R multiplies
// its channels left to right.
std::vector<channel> take_channels(const std::vector<channel>& source, std::vector<int>& slot) {
  std::vector<channel> out;
  slot.assign(source.size(), 0);
  for (size_t v = 0; v < source.size(); ++v)
    if (!is_rotation(source[v])) {
      slot[v] = static_cast<int>(out.size());
      out.push_back(source[v]);
    }
  for (size_t v = source.size(); v-- > 0;)
    if (is_rotation(source[v])) {
      slot[v] = static_cast<int>(out.size());
      out.push_back(source[v]);
    }
  return out;
}

// size: the stream's length if known (else 0), to reserve the motion after the first frame
// instead of growing it (each regrowth copies it and faults in fresh pages).
void read_amc(Lines& r, std::size_t size, const std::string& asf_name, bool radians,
              const std::vector<std::string>& names, const std::vector<ValueMap>& maps, int columns,
              take::Motion& motion) {
  std::unordered_map<std::string, int> index;
  for (size_t j = 0; j < names.size(); ++j) index.emplace(names[j], static_cast<int>(j));
  const int J = static_cast<int>(names.size());
  std::vector<int> seen(J, -1);
  std::vector<double> row(columns, 0.0);
  motion.resize(0, columns);
  long frame_number = 0;
  int frames = 0;  // frames finished
  bool in_frame = false;
  std::string key;
  std::vector<int> sequence;  // joints in the order of the first frame's lines
  size_t line_in_frame = 0;
  auto finish_frame = [&](bool at_end) {
    for (int j = 0; j < J; ++j)
      if (!maps[j].column.empty() && seen[j] != frames)
        r.fail("frame " + std::to_string(frame_number) + " has no line for '" + names[j] + "'" +
               (at_end ? " (the file ends)" : ""));
    if (frames == motion.rows()) {  // room for the frames the file's size suggests, else twice as many
      const double guess = frames == 0 && size > r.bytes() ? 1.02 * double(size) / double(r.bytes()) + 2 : 256.0;
      motion.conservativeResize(frames == 0 ? Eigen::Index(guess) : 2 * frames, columns);
    }
    motion.row(frames) = Eigen::Map<const Eigen::RowVectorXd>(row.data(), columns);
    ++frames;
  };
  while (r.next()) {
    const std::string_view first = r[0];
    if (first[0] == ':') {
      if (in_frame) r.fail("header line '" + std::string(first) + "' after the first frame");
      const std::string k = lower(first);
      if (k == ":degrees") radians = false;
      else if (k == ":radians") radians = true;
      else if (k != ":fully-specified") r.fail("unknown keyword '" + std::string(first) + "'");
      if (r.size() != 1) r.fail("unexpected '" + std::string(r[1]) + "' after " + std::string(first));
      continue;
    }
    long n = 0;
    if (r.size() == 1) {
      const auto [p, ec] = std::from_chars(first.data(), first.data() + first.size(), n);
      if (ec == std::errc() && p == first.data() + first.size()) {
        if (in_frame) {
          finish_frame(false);
          if (n != frame_number + 1)
            r.fail("expected frame " + std::to_string(frame_number + 1) + ", got " + std::to_string(n));
        }
        frame_number = n;
        in_frame = true;
        line_in_frame = 0;
        continue;
      }
    }
    if (!in_frame) r.fail("expected a frame number, got '" + std::string(first) + "'");
    // Files list the bones in one order every frame: try the first frame's order before hashing.
    int j = -1;
    if (line_in_frame < sequence.size() && names[sequence[line_in_frame]] == first) {
      j = sequence[line_in_frame];
    } else {
      key.assign(first);
      const auto it = index.find(key);
      if (it == index.end()) r.fail("'" + key + "' is not a bone of " + asf_name);
      j = it->second;
    }
    if (frames == 0) sequence.push_back(j);
    ++line_in_frame;
    const std::string& name = names[j];
    if (seen[j] == frames) r.fail("a second line for '" + name + "' in frame " + std::to_string(frame_number));
    seen[j] = frames;
    const ValueMap& m = maps[j];
    if (r.size() - 1 != m.column.size())
      r.fail("'" + name + "' has " + std::to_string(m.column.size()) + " dof in " + asf_name + ", this line has " +
             std::to_string(r.size() - 1) + " values");
    for (size_t v = 0; v < m.column.size(); ++v) {
      const double x = r.number_at(v + 1, name);
      row[m.column[v]] = (m.rotation[v] && radians ? x * degrees_per_radian : x) + m.add[v];
    }
  }
  if (in_frame) finish_frame(true);
  if (frames == 0) r.fail("no frames");
  motion.conservativeResize(frames, columns);  // row-major, same columns: a realloc, no copy
}

}  // namespace

take asf_read(std::istream& asf, std::istream* amc, const std::string& asf_name, const std::string& amc_name,
              double frame_time) {
  require(std::isfinite(frame_time) && frame_time > 0, "asf_read: frame_time must be a positive number of seconds");
  Lines r(asf, asf_name);
  const Skeleton s = read_asf(r);
  std::vector<int> order, parent;
  resolve_hierarchy(r, s, order, parent);
  const double to_degrees = s.radians ? degrees_per_radian : 1.0;

  const int J = static_cast<int>(order.size());
  take t;
  t.frame_time = frame_time;
  t.parents = parent;
  t.offsets.setZero(J, 3);
  t.end_sites.setConstant(J, 3, nan_value);
  t.axes.setZero(J, 4);
  t.channels.resize(J);
  t.channel_start.resize(J);
  std::vector<ValueMap> maps(J);
  std::vector<bool> has_children(J, false);
  for (int j = 1; j < J; ++j) has_children[parent[j]] = true;
  int columns = 0;
  for (int j = 0; j < J; ++j) {
    const int b = order[j];
    std::vector<channel> source;
    Eigen::Quaterniond axis = Eigen::Quaterniond::Identity();
    if (b < 0) {
      t.names.push_back("root");
      t.offsets.row(j) = s.root.position.transpose();
      source = s.root.order;
      if (s.root.orientation.norm() != 0)
        r.fail_at(s.root.orientation_line, "a non-zero root orientation is not supported (CMU and Vicon write 0 0 0)");
    } else {
      const Bone& bone = s.bones[b];
      t.names.push_back(bone.name);
      const int pb = order[parent[j]];
      if (pb >= 0) {
        t.offsets.row(j) = bone_vector(s.bones[pb]);
      }
      if (!has_children[j])
        t.end_sites.row(j) = bone_vector(bone);
      axis = euler(bone.axis * to_degrees, bone.axis_order);
      source = bone.dof;
    }
    t.axes.row(j) << axis.w(), axis.x(), axis.y(), axis.z();
    std::vector<int> slot;
    t.channels[j] = take_channels(source, slot);
    t.channel_start[j] = columns;
    ValueMap& m = maps[j];
    for (size_t v = 0; v < source.size(); ++v) {
      m.column.push_back(columns + slot[v]);
      m.rotation.push_back(is_rotation(source[v]));
      // The root's preset position offsets its motion (the Acclaim definition); an axis
      // without a channel cannot carry it.
      m.add.push_back(b < 0 && !is_rotation(source[v]) ? s.root.position(static_cast<int>(source[v])) : 0.0);
    }
    if (b < 0)
      for (int k = 0; k < 3; ++k)
        if (s.root.position(k) != 0 && !source.empty() &&
            std::find(source.begin(), source.end(), static_cast<channel>(k)) == source.end() &&
            std::any_of(source.begin(), source.end(), [](channel c) { return !is_rotation(c); }))
          r.fail_at(s.root.position_line, "a non-zero root position on an axis the root order does not move is not supported");
    columns += static_cast<int>(source.size());
  }
  if (amc) {
    std::size_t size = 0;
    const auto start = amc->tellg();
    if (start != std::istream::pos_type(-1) && amc->seekg(0, std::ios::end)) {
      size = static_cast<std::size_t>(amc->tellg() - start);
      amc->seekg(start);
    }
    amc->clear();
    Lines a(*amc, amc_name);
    read_amc(a, size, asf_name, s.radians, t.names, maps, columns, t.motion);
  } else {
    t.motion.resize(0, columns);
  }
  return t;
}

take asf_read(const std::string& asf_path, const std::string& amc_path, double frame_time) {
  std::ifstream asf(asf_path, std::ios::binary);
  require(asf.is_open(), "cannot open '" + asf_path + "'");
  if (amc_path.empty()) return asf_read(asf, nullptr, asf_path, amc_path, frame_time);
  std::ifstream amc(amc_path, std::ios::binary);
  require(amc.is_open(), "cannot open '" + amc_path + "'");
  return asf_read(asf, &amc, asf_path, amc_path, frame_time);
}

}  // namespace marionette
