// Bindings for motion editing: marionette.native.hermite_fit and
// hermite_evaluate (keyframe reduction's shared-knot cubic fit), float64,
// GIL released around the kernels.
#include <string>

#include "arrays.h"
#include "marionette/motion/dtw_align.h"
#include "marionette/motion/fcurve_evaluate.h"
#include "marionette/motion/hermite_evaluate.h"
#include "marionette/motion/hermite_fit.h"

namespace py = pybind11;
namespace bind = marionette::bind;
using marionette::invalid_input;
using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

namespace {

// A 1-d float64 vector.
Eigen::VectorXd vector_of(const py::handle& obj, const char* name) {
  const auto b = bind::batch<double>(obj, {}, name, false);
  if (b.single) throw invalid_input(std::string(name) + ": expected a 1-d array");
  return Eigen::Map<const Eigen::VectorXd>(b.array.data(), b.size());
}

// A 2-d float64 array (#rows by #channels), viewed in place when it is C-contiguous float64.
bind::Batch<double> matrix_of(const py::handle& obj, const char* name) {
  auto b = bind::batch<double>(obj, {-1}, name, false);
  if (b.single) throw invalid_input(std::string(name) + ": expected a 2-d array (#rows, #channels)");
  return b;
}

py::array_t<double> to_array(const Matrix& M) {
  py::array_t<double> a({M.rows(), M.cols()});
  std::copy(M.data(), M.data() + M.size(), a.mutable_data());
  return a;
}

// An (N, 2) float64 array of (time, value) rows.
Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor> pairs_of(const py::handle& obj, const char* name) {
  const auto b = bind::batch<double>(obj, {2}, name, false);
  if (b.single) throw invalid_input(std::string(name) + ": expected shape (N, 2)");
  return b.rows;
}

}  // namespace

void bind_motion(py::module_& m) {
  m.def(
      "hermite_fit",
      [](const py::object& times, const py::object& samples, const py::object& knots, double smoothing) {
        const Eigen::VectorXd t = vector_of(times, "times"), k = vector_of(knots, "knots");
        const auto Y = matrix_of(samples, "samples");
        Matrix values, slopes;
        {
          py::gil_scoped_release release;
          marionette::hermite_fit(t, Y.rows, k, smoothing, values, slopes);
        }
        return py::make_tuple(to_array(values), to_array(slopes));
      },
      py::arg("times"), py::arg("samples"), py::arg("knots"), py::arg("smoothing") = 1e-6,
      R"doc(Least-squares C1 cubic Hermite curves through dense samples, knots shared by all channels.

times (S,) sample times within [knots[0], knots[-1]]; samples (S, C); knots (K,) strictly
increasing, K >= 2; smoothing >= 0 weighs the second-derivative jumps at interior knots (and
not-a-knot ends), which leaves a single cubic exact. Returns (values, slopes), each (K, C)
float64: the curves' values and slopes (per unit of time) at the knots. A segment [k_i, k_i+1]
is Blender's Bezier key pair with handles (k_i + h/3, v_i + s_i h/3), (k_i+1 - h/3, v_i+1 - s_i+1 h/3).)doc");
  m.def(
      "hermite_evaluate",
      [](const py::object& knots, const py::object& values, const py::object& slopes, const py::object& times) {
        const Eigen::VectorXd k = vector_of(knots, "knots"), t = vector_of(times, "times");
        const auto V = matrix_of(values, "values"), D = matrix_of(slopes, "slopes");
        Matrix Y;
        {
          py::gil_scoped_release release;
          marionette::hermite_evaluate(k, V.rows, D.rows, t, Y);
        }
        return to_array(Y);
      },
      py::arg("knots"), py::arg("values"), py::arg("slopes"), py::arg("times"),
      R"doc(Evaluate hermite_fit's curves at times (S,): returns (S, C) float64; the end values hold outside the knots.)doc");
  m.def(
      "fcurve_evaluate",
      [](const py::object& starts, const py::object& co, const py::object& handle_left,
         const py::object& handle_right, const py::object& interpolation, const py::object& extrapolation,
         const py::object& times) {
        const Eigen::VectorXi st = bind::int32_vector(bind::numeric_array(starts, "starts", 1, true), "starts");
        const Eigen::VectorXi ip =
            bind::int32_vector(bind::numeric_array(interpolation, "interpolation", 1, true), "interpolation");
        const Eigen::VectorXi ex =
            bind::int32_vector(bind::numeric_array(extrapolation, "extrapolation", 1, true), "extrapolation");
        const auto K = pairs_of(co, "co"), L = pairs_of(handle_left, "handle_left"),
                   R = pairs_of(handle_right, "handle_right");
        const Eigen::VectorXd t = vector_of(times, "times");
        Matrix Y, D;
        {
          py::gil_scoped_release release;
          marionette::fcurve_evaluate(st, K, L, R, ip, ex, t, Y, D);
        }
        return py::make_tuple(to_array(Y), to_array(D));
      },
      py::arg("starts"), py::arg("co"), py::arg("handle_left"), py::arg("handle_right"), py::arg("interpolation"),
      py::arg("extrapolation"), py::arg("times"),
      R"doc(Evaluate many F-curves' keys at shared times, as Blender's fcurve.evaluate does.

Channel c's keys are rows starts[c]:starts[c+1] of co, handle_left, handle_right ((K, 2) each:
time, value) and interpolation ((K,) 0 CONSTANT, 1 LINEAR, 2 BEZIER); extrapolation (C,) 0
CONSTANT, 1 LINEAR. Returns (values, slopes), each (S, C) float64, slopes as dy/dt.)doc");
  m.def(
      "dtw_align",
      [](const py::object& a, const py::object& b) {
        const auto A = matrix_of(a, "A"), B = matrix_of(b, "B");
        Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> path;
        Eigen::VectorXd tau;
        double cost = 0;
        {
          py::gil_scoped_release release;
          marionette::dtw_align(A.rows, B.rows, path, tau, cost);
        }
        py::array_t<std::int32_t> p({path.rows(), Eigen::Index(2)});
        std::copy(path.data(), path.data() + path.size(), p.mutable_data());
        py::array_t<double> t(tau.size());
        std::copy(tau.data(), tau.data() + tau.size(), t.mutable_data());
        return py::make_tuple(p, t, cost);
      },
      py::arg("A"), py::arg("B"),
      R"doc(Dynamic time warping of two motions on the Euclidean pose distance.

A (F1, D), B (F2, D) float64 poses (e.g. joint positions, flattened). Returns (path, tau, cost):
path (P, 2) int32 frame pairs (i, j), monotone from (0, 0) to (F1-1, F2-1) in steps (1,0), (0,1),
(1,1), of least total distance cost; tau (F1,) float64 the frame of B matched to each frame of A
(mean of its pairs' j), non-decreasing: a warp curve for blending A with B(tau).)doc");
}
