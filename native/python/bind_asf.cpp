// Binding for the ASF/AMC reader (marionette/mocap/asf_read.h): asf_read returns the
// take as the dict every mocap function shares (see take.h and README's Motion capture).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <string>
#include <utility>

#include "marionette/error.h"
#include "marionette/mocap/asf_read.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace {

// A float64 array of `rows` by `cols` (1-D when cols == 0) copied from row-major data.
py::array_t<double> rows_array(const double* data, py::ssize_t rows, py::ssize_t cols) {
  py::array_t<double> a(cols ? std::vector<py::ssize_t>{rows, cols} : std::vector<py::ssize_t>{rows});
  std::copy(data, data + rows * (cols ? cols : 1), a.mutable_data());
  return a;
}

py::array_t<std::int32_t> int_array(const std::vector<int>& v) {
  py::array_t<std::int32_t> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::dict take_dict(marionette::take&& t) {
  const auto J = static_cast<py::ssize_t>(t.names.size());
  py::list names, channels;
  for (const auto& n : t.names) names.append(n);
  for (const auto& list : t.channels) {
    py::list c;
    for (auto ch : list) c.append(marionette::channel_name(ch));
    channels.append(c);
  }
  // The motion can be large: hand numpy the take's own buffer.
  auto* motion = new marionette::take::Motion(std::move(t.motion));
  py::capsule owner(motion, [](void* p) { delete static_cast<marionette::take::Motion*>(p); });
  py::array_t<double> motion_array({motion->rows(), motion->cols()}, motion->data(), owner);
  return py::dict("names"_a = names, "parents"_a = int_array(t.parents),
                  "offsets"_a = rows_array(t.offsets.data(), J, 3), "end_sites"_a = rows_array(t.end_sites.data(), J, 3),
                  "channels"_a = channels, "channel_start"_a = int_array(t.channel_start),
                  "axes"_a = rows_array(t.axes.data(), J, 4), "frame_time"_a = t.frame_time,
                  "motion"_a = motion_array);
}

std::string path_arg(const py::object& obj) {
  return py::str(py::module_::import("os").attr("fspath")(obj)).cast<std::string>();
}

}  // namespace

void bind_asf(py::module_& m) {
  m.def(
      "asf_read",
      [](const py::object& asf_path, const py::object& amc_path, double frame_time) {
        const std::string asf = path_arg(asf_path), amc = amc_path.is_none() ? std::string() : path_arg(amc_path);
        marionette::require(amc_path.is_none() || !amc.empty(), "asf_read: amc_path is empty");
        marionette::take t;
        {
          py::gil_scoped_release release;
          t = marionette::asf_read(asf, amc, frame_time);
        }
        return take_dict(std::move(t));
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
}
