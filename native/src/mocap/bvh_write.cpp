#include "marionette/mocap/bvh_write.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <charconv>
#include <fstream>
#include <string>
#include <vector>

#include "marionette/error.h"
#include "marionette/math/euler_matrix.h"
#include "marionette/math/euler_order.h"
#include "line_reader.h"
#include "take_pose.h"

namespace marionette {
namespace {

using namespace mocap_detail;  // is_space, channel helpers

void append_number(std::string& s, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  s.append(buf, r.ptr);
}

// How one joint is written.
struct joint_plan {
  bool positions = false;
  bool verbatim = false;        // rotation values copied from the take
  std::vector<channel> rotations;  // the rotation channels written, in order
  EulerOrder euler{};           // when converted: mathutils' order (R = R_k R_j R_i)
};

std::vector<channel> own_rotations(const take& t, int j) {
  std::vector<channel> r;
  for (channel c : t.channels[j])
    if (is_rotation(c)) r.push_back(c);
  return r;
}

std::vector<channel> parse_order(const std::string& order, int j) {
  std::vector<channel> r;
  unsigned mask = 0;
  for (char ch : order) {
    const int a = ch == 'X' || ch == 'x' ? 0 : ch == 'Y' || ch == 'y' ? 1 : ch == 'Z' || ch == 'z' ? 2 : -1;
    if (a < 0 || (mask & (1u << a))) break;
    mask |= 1u << a;
    r.push_back(channel(int(channel::x_rotation) + a));
  }
  require(order.size() == 3 && r.size() == 3,
          "bvh_write: rotation order '" + order + "' for joint " + std::to_string(j) +
              " is not one of XYZ, XZY, YXZ, YZX, ZXY, ZYX");
  return r;
}

joint_plan plan_joint(const take& t, int j, const bvh_write_options& o) {
  joint_plan p;
  p.positions = o.positions_all || t.parents[j] < 0 || has_position(t, j);
  const std::vector<channel> own = own_rotations(t, j);
  const std::string* order = nullptr;
  if (o.rotation_orders.size() == 1) order = &o.rotation_orders[0];
  else if (!o.rotation_orders.empty()) order = &o.rotation_orders[std::size_t(j)];
  if (order && order->empty()) order = nullptr;
  if (order) {
    p.rotations = parse_order(*order, j);
  } else {
    p.rotations = own;
    // An axis turns R_j about other axes than its channels': complete the order.
    if (!is_identity_axis(t, j))
      for (channel c : {channel::x_rotation, channel::y_rotation, channel::z_rotation})
        if (p.rotations.size() < 3 && std::find(p.rotations.begin(), p.rotations.end(), c) == p.rotations.end())
          p.rotations.push_back(c);
  }
  p.verbatim = is_identity_axis(t, j) && p.rotations == own;
  if (!p.verbatim) {
    // BVH's "ZXY" (R = Rz Rx Ry, Y applied first) is mathutils' "YXZ".
    std::string name;
    for (auto it = p.rotations.rbegin(); it != p.rotations.rend(); ++it) name += "XYZ"[channel_axis(*it)];
    p.euler = euler_order(name);
  }
  return p;
}

// Every joint's plan, once the take and the options are checked.
std::vector<joint_plan> plan(const take& t, const bvh_write_options& o) {
  check_take(t);
  const int J = int(t.names.size());
  require(o.rotation_orders.size() <= 1 || o.rotation_orders.size() == std::size_t(J),
          "bvh_write: " + std::to_string(o.rotation_orders.size()) + " rotation orders for " + std::to_string(J) +
              " joints (give none, one, or one per joint)");
  std::vector<joint_plan> plans;
  for (int j = 0; j < J; ++j) {
    // A name is the rest of its line: it must read back as itself.
    const std::string& n = t.names[j];
    require(n.find_first_of("{}") == std::string::npos && !is_space(n.front()) && !is_space(n.back()),
            "bvh_write: joint name '" + n + "' cannot be written in BVH (braces or surrounding whitespace)");
    plans.push_back(plan_joint(t, j, o));
  }
  return plans;
}

}  // namespace

void bvh_write(std::ostream& out, const take& t, const bvh_write_options& o) {
  const std::vector<joint_plan> plans = plan(t, o);
  const int J = int(t.names.size());

  // Depth-first order, children in take order: the order the file lists joints.
  std::vector<std::vector<int>> children(J);
  for (int j = 0; j < J; ++j)
    if (t.parents[j] >= 0) children[t.parents[j]].push_back(j);
  std::vector<int> order;
  std::string text = "HIERARCHY\n";
  const auto offset_line = [&](const std::string& pad, const auto& v) {
    text += pad + "OFFSET";
    for (int a = 0; a < 3; ++a) {
      text += ' ';
      append_number(text, v(a));
    }
    text += '\n';
  };
  // Iterative, so that a deep chain cannot overflow the stack: (joint, closing?).
  std::vector<std::pair<int, bool>> stack;
  for (int r = J - 1; r >= 0; --r)
    if (t.parents[r] < 0) stack.push_back({r, false});
  std::vector<int> depth(J, 0);
  while (!stack.empty()) {
    const auto [j, closing] = stack.back();
    stack.pop_back();
    const std::string pad(std::size_t(depth.at(j)), '\t');
    if (closing) {
      if (!std::isnan(t.end_sites(j, 0))) {
        text += pad + "\tEnd Site\n" + pad + "\t{\n";
        offset_line(pad + "\t\t", t.end_sites.row(j));
        text += pad + "\t}\n";
      }
      text += pad + "}\n";
      continue;
    }
    order.push_back(j);
    text += pad + (t.parents[j] < 0 ? "ROOT " : "JOINT ") + t.names[j] + "\n" + pad + "{\n";
    offset_line(pad + "\t", t.offsets.row(j));
    const joint_plan& p = plans[j];
    text += pad + "\tCHANNELS " + std::to_string((p.positions ? 3 : 0) + p.rotations.size());
    if (p.positions) text += " Xposition Yposition Zposition";
    for (channel c : p.rotations) text += std::string(" ") + channel_name(c);
    text += '\n';
    stack.push_back({j, true});
    for (auto it = children[j].rbegin(); it != children[j].rend(); ++it) {
      depth[*it] = depth[j] + 1;
      stack.push_back({*it, false});
    }
  }
  text += "MOTION\nFrames: " + std::to_string(t.motion.rows()) + "\nFrame Time: ";
  append_number(text, t.frame_time);
  text += '\n';

  // Converted joints carry their previous frame's angles (radians, about X, Y, Z).
  std::vector<Eigen::Vector3d> previous(J, Eigen::Vector3d::Zero());
  for (Eigen::Index f = 0; f < t.motion.rows(); ++f) {
    const double* row = t.motion.data() + f * t.motion.cols();
    bool first = true;
    const auto put = [&](double v) {
      if (!first) text += ' ';
      first = false;
      append_number(text, v);
    };
    for (int j : order) {
      const joint_plan& p = plans[j];
      if (p.positions) {
        const Eigen::Vector3d x = local_translation(t, j, row);
        for (int a = 0; a < 3; ++a) put(x(a));
      }
      if (p.verbatim) {
        const double* v = row + t.channel_start[j];
        for (std::size_t k = 0; k < t.channels[j].size(); ++k)
          if (is_rotation(t.channels[j][k])) put(v[k]);
      } else if (!p.rotations.empty()) {
        const Eigen::Matrix3d R = local_rotation(t, j, row).toRotationMatrix();
        previous[j] = matrix_to_euler_compatible(R, p.euler, previous[j]);
        for (channel c : p.rotations) put(previous[j](channel_axis(c)) / kDegree);
      }
    }
    text += '\n';
    if (text.size() > (std::size_t(1) << 20)) {
      out.write(text.data(), std::streamsize(text.size()));
      text.clear();
    }
  }
  out.write(text.data(), std::streamsize(text.size()));
  require(bool(out), "bvh_write: the stream failed while writing");
}

void bvh_write(const std::string& path, const take& t, const bvh_write_options& options) {
  plan(t, options);  // checked before the file is created: a bad take leaves nothing behind
  std::ofstream out(path, std::ios::binary);
  if (!out) throw invalid_input(path + ": cannot open the file for writing");
  bvh_write(out, t, options);
  out.close();
  if (!out) throw invalid_input(path + ": writing the file failed");
}

}  // namespace marionette
