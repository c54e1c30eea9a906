// Bindings for the BVH and ASF/AMC readers, the BVH writer and the take's forward
// kinematics (marionette/mocap/). A take crosses as the plain dict of take.h:
//   {'names': [str], 'parents': int32 (J,), 'offsets': (J,3), 'end_sites': (J,3),
//    'channels': [[str]], 'channel_start': int32 (J,), 'axes': (J,4),
//    'frame_time': float, 'motion': (F,C)}
// Results are numpy arrays over the kernels' own buffers (no copy); the kernels
// run with the GIL released.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "arrays.h"
#include "marionette/error.h"
#include "marionette/mocap/asf_read.h"
#include "marionette/mocap/bvh_read.h"
#include "marionette/mocap/bvh_write.h"
#include "marionette/mocap/take_local_rotations.h"
#include "marionette/mocap/take_world_positions.h"

namespace py = pybind11;
using namespace pybind11::literals;
using marionette::invalid_input;
using marionette::take;

namespace {

// A numpy array that owns `m` (moved to the heap), of `shape`.
template <typename M>
py::array_t<double> owning_array(M&& m, std::vector<py::ssize_t> shape) {
  auto* held = new std::decay_t<M>(std::move(m));
  py::capsule owner(held, [](void* p) { delete static_cast<std::decay_t<M>*>(p); });
  return py::array_t<double>(shape, held->data(), owner);
}

py::array_t<std::int32_t> int32_array(const std::vector<int>& v) {
  py::array_t<std::int32_t> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::dict take_to_dict(take&& t) {
  const auto J = static_cast<py::ssize_t>(t.names.size());
  py::list names, channels;
  for (const auto& n : t.names) names.append(n);
  for (const auto& list : t.channels) {
    py::list c;
    for (auto ch : list) c.append(marionette::channel_name(ch));
    channels.append(c);
  }
  const auto F = static_cast<py::ssize_t>(t.motion.rows()), C = static_cast<py::ssize_t>(t.motion.cols());
  return py::dict("names"_a = names, "parents"_a = int32_array(t.parents),
                  "offsets"_a = owning_array(std::move(t.offsets), {J, 3}),
                  "end_sites"_a = owning_array(std::move(t.end_sites), {J, 3}), "channels"_a = channels,
                  "channel_start"_a = int32_array(t.channel_start),
                  "axes"_a = owning_array(std::move(t.axes), {J, 4}), "frame_time"_a = t.frame_time,
                  "motion"_a = owning_array(std::move(t.motion), {F, C}));
}

py::object item(const py::dict& d, const char* key) {
  if (!d.contains(key)) throw invalid_input(std::string("take: missing '") + key + "'");
  return d[key];
}

// A float64 (rows, cols) array of the dict's `key`, NaN allowed (check_take judges).
py::array_t<double, py::array::c_style> float_rows(const py::handle& obj, const std::string& key, py::ssize_t rows,
                                                    py::ssize_t cols) {
  const std::string name = "take['" + key + "']";
  const py::array a = marionette::bind::numeric_array(obj, name.c_str(), 2, false);
  auto f = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!f) throw invalid_input(name + ": could not read as a float array");
  if ((rows >= 0 && f.shape(0) != rows) || (cols >= 0 && f.shape(1) != cols))
    throw invalid_input(name + ": expected shape (" + (rows >= 0 ? std::to_string(rows) : std::string("F")) + ", " +
                        (cols >= 0 ? std::to_string(cols) : std::string("C")) + "), got " +
                        marionette::bind::shape_string(f));
  return f;
}

marionette::channel channel_of(const std::string& s, std::size_t j, std::size_t k) {
  for (int c = 0; c < 6; ++c)
    if (s == marionette::channel_name(marionette::channel(c))) return marionette::channel(c);
  throw invalid_input("take['channels'][" + std::to_string(j) + "][" + std::to_string(k) + "]: '" + s +
                      "' is not one of Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation");
}

// The take of a dict, checked whole (check_take) so that a bad dict raises ValueError.
take take_from_dict(const py::handle& obj) {
  if (!py::isinstance<py::dict>(obj)) throw invalid_input("take: expected a dict (as mn.bvh_read returns)");
  const auto d = py::reinterpret_borrow<py::dict>(obj);
  take t;
  for (const auto& n : item(d, "names")) {
    if (!py::isinstance<py::str>(n)) throw invalid_input("take['names']: expected a list of str");
    t.names.push_back(n.cast<std::string>());
  }
  const auto J = static_cast<py::ssize_t>(t.names.size());
  const auto ints = [&](const char* key) {
    const std::string name = std::string("take['") + key + "']";
    const py::array a = marionette::bind::numeric_array(item(d, key), name.c_str(), 1, true);
    if (a.shape(0) != J)
      throw invalid_input(name + ": expected " + std::to_string(J) + " entries (one per name), got " +
                          std::to_string(a.shape(0)));
    const Eigen::VectorXi v = marionette::bind::int32_vector(a, name.c_str());
    return std::vector<int>(v.data(), v.data() + v.size());
  };
  t.parents = ints("parents");
  t.offsets = Eigen::Map<const take::Rows3d>(float_rows(item(d, "offsets"), "offsets", J, 3).data(), J, 3);
  if (d.contains("end_sites"))
    t.end_sites = Eigen::Map<const take::Rows3d>(float_rows(d["end_sites"], "end_sites", J, 3).data(), J, 3);
  else
    t.end_sites = take::Rows3d::Constant(J, 3, std::numeric_limits<double>::quiet_NaN());
  if (d.contains("axes")) {
    t.axes = Eigen::Map<const take::Rows4d>(float_rows(d["axes"], "axes", J, 4).data(), J, 4);
  } else {
    t.axes = take::Rows4d::Zero(J, 4);
    t.axes.col(0).setOnes();
  }
  const py::object channels = item(d, "channels");
  if (!py::isinstance<py::sequence>(channels) || py::isinstance<py::str>(channels) || py::len(channels) != size_t(J))
    throw invalid_input("take['channels']: expected " + std::to_string(J) + " lists of channel names");
  int column = 0;
  for (std::size_t j = 0; j < std::size_t(J); ++j) {
    const py::object list = channels[py::int_(j)];
    if (!py::isinstance<py::sequence>(list) || py::isinstance<py::str>(list))
      throw invalid_input("take['channels'][" + std::to_string(j) + "]: expected a list of channel names");
    std::vector<marionette::channel> c;
    std::size_t k = 0;
    for (const auto& name : list) {
      if (!py::isinstance<py::str>(name))
        throw invalid_input("take['channels'][" + std::to_string(j) + "]: expected channel names (str)");
      c.push_back(channel_of(name.cast<std::string>(), j, k++));
    }
    t.channel_start.push_back(column);
    column += int(c.size());
    t.channels.push_back(std::move(c));
  }
  if (d.contains("channel_start") && ints("channel_start") != t.channel_start)
    throw invalid_input("take['channel_start']: disagrees with the channel counts (expected the running sum of "
                        "len(channels[j]))");
  const auto motion = float_rows(item(d, "motion"), "motion", -1, -1);
  if (motion.shape(1) != column)
    throw invalid_input("take['motion']: has " + std::to_string(motion.shape(1)) + " columns, the channels list " +
                        std::to_string(column));
  t.motion = Eigen::Map<const take::Motion>(motion.data(), motion.shape(0), motion.shape(1));
  try {
    t.frame_time = item(d, "frame_time").cast<double>();
  } catch (const py::cast_error&) {
    throw invalid_input("take['frame_time']: expected a number");
  }
  marionette::check_take(t);
  return t;
}

std::string path_of(const py::object& obj) {
  return py::str(py::module_::import("os").attr("fspath")(obj)).cast<std::string>();
}

}  // namespace

void bind_mocap(py::module_& m) {
  m.def(
      "bvh_read",
      [](const py::object& path) {
        const std::string p = path_of(path);
        take t;
        {
          py::gil_scoped_release release;
          t = marionette::bvh_read(p);
        }
        return take_to_dict(std::move(t));
      },
      "path"_a,
      "Read a BVH file into a take dict (angles in degrees, the file's axes and units).\n"
      "Bad files raise ValueError naming 'file:line:' and what was expected.");

  m.def(
      "asf_read",
      [](const py::object& asf_path, const py::object& amc_path, double frame_time) {
        const std::string asf = path_of(asf_path), amc = amc_path.is_none() ? std::string() : path_of(amc_path);
        marionette::require(amc_path.is_none() || !amc.empty(), "asf_read: amc_path is empty");
        take t;
        {
          py::gil_scoped_release release;
          t = marionette::asf_read(asf, amc, frame_time);
        }
        return take_to_dict(std::move(t));
      },
      "asf_path"_a, "amc_path"_a = py::none(), "frame_time"_a = 1.0 / 120.0,
      R"(Read an Acclaim ASF skeleton and, optionally, its AMC motion (CMU's format) into a take dict.

One joint per bone plus 'root'; a bone's joint sits at its parent's tip, a leaf's End Site is
its own direction * length, axes holds each bone's ASF axis C (w, x, y, z), and a dof
"rx ry rz" (rx applied first) is stored as Zrotation Yrotation Xrotation, so the take's forward
kinematics T(t) C R C^-1 is the Acclaim one. Angles in degrees, lengths in file units, Y up.
AMC has no frame rate: frame_time defaults to 1/120 s (CMU's captures). With amc_path=None the
take holds the skeleton alone with zero frames (motion of shape (0, C)). Bad files raise
InvalidInput (a ValueError) naming "file:line".)");

  m.def(
      "bvh_write",
      [](const py::object& path, const py::object& take_obj, const py::object& rotation_order,
         const std::string& positions) {
        const std::string p = path_of(path);
        const take t = take_from_dict(take_obj);
        marionette::bvh_write_options o;
        if (positions != "ROOT" && positions != "ALL")
          throw invalid_input("positions: expected 'ROOT' or 'ALL', got '" + positions + "'");
        o.positions_all = positions == "ALL";
        if (py::isinstance<py::str>(rotation_order)) {
          o.rotation_orders = {rotation_order.cast<std::string>()};
        } else if (!rotation_order.is_none()) {
          if (!py::isinstance<py::sequence>(rotation_order))
            throw invalid_input("rotation_order: expected None, an order like 'ZXY', or one per joint");
          for (const auto& r : rotation_order) {
            if (r.is_none()) o.rotation_orders.emplace_back();
            else if (py::isinstance<py::str>(r)) o.rotation_orders.push_back(r.cast<std::string>());
            else throw invalid_input("rotation_order: the list holds orders like 'ZXY' or None");
          }
          if (o.rotation_orders.size() != t.names.size())
            throw invalid_input("rotation_order: " + std::to_string(o.rotation_orders.size()) + " orders for " +
                                std::to_string(t.names.size()) + " joints");
        }
        py::gil_scoped_release release;
        marionette::bvh_write(p, t, o);
      },
      "path"_a, "take"_a, "rotation_order"_a = py::none(), "positions"_a = "ROOT",
      "Write a take dict as BVH. rotation_order: None keeps each joint's channels, 'ZXY' (first channel\n"
      "first) sets every joint, a list gives one per joint (None entries keep theirs); rotations are\n"
      "re-expressed so the world motion is unchanged. positions: 'ROOT' (roots and joints whose take\n"
      "animates their position) or 'ALL'.");

  m.def(
      "take_local_rotations",
      [](const py::object& take_obj) {
        const take t = take_from_dict(take_obj);
        const auto F = static_cast<py::ssize_t>(t.motion.rows()), J = static_cast<py::ssize_t>(t.names.size());
        py::array_t<double> out({F, J, py::ssize_t(4)});
        {
          py::gil_scoped_release release;
          marionette::take_local_rotations(t, Eigen::Map<take::Rows4d>(out.mutable_data(), F * J, 4));
        }
        return out;
      },
      "take"_a,
      "(F, J, 4) unit quaternions (w, x, y, z) of each joint's local rotation C_j R_j C_j^-1 on every frame.");

  m.def(
      "take_world_positions",
      [](const py::object& take_obj) {
        const take t = take_from_dict(take_obj);
        const auto F = static_cast<py::ssize_t>(t.motion.rows()), J = static_cast<py::ssize_t>(t.names.size());
        py::array_t<double> out({F, J, py::ssize_t(3)});
        {
          py::gil_scoped_release release;
          marionette::take_world_positions(t, Eigen::Map<take::Rows3d>(out.mutable_data(), F * J, 3));
        }
        return out;
      },
      "take"_a, "(F, J, 3) world joint positions on every frame, in the take's axes and units.");
}
