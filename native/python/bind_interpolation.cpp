// Bindings for quaternion interpolation: slerp and the C1 quaternion spline
// (marionette/math/slerp.h, quaternion_spline.h).
//
// Quaternions are (w, x, y, z) rows, as in mathutils. Results have the dtype of
// the first argument (float32 or float64; lists are float64); the other inputs
// are converted to it. Bad input raises marionette.native.InvalidInput (a
// ValueError): wrong shapes, NaN or infinite values, and quaternions whose norm
// differs from 1 by more than 1e-4 (those within it are normalised).
#include <pybind11/stl.h>

#include <string>
#include <variant>

#include "arrays.h"
#include "marionette/math/quaternion_spline.h"
#include "marionette/math/slerp.h"

namespace py = pybind11;
using namespace marionette;
using py::arg;

namespace {

template <typename T>
using QuaternionRows = Eigen::Matrix<T, Eigen::Dynamic, 4, Eigen::RowMajor>;
template <typename T>
using Column = Eigen::Matrix<T, Eigen::Dynamic, 1>;

template <typename T>
Eigen::Map<const QuaternionRows<T>> quaternions(const bind::Batch<T>& b) {
  return {b.array.data(), b.size(), 4};
}

template <typename T>
Eigen::Map<const Column<T>> column(const bind::Batch<T>& b) {
  return {b.array.data(), b.size()};
}

py::object slerp_py(const py::object& a, const py::object& b, const py::object& u) {
  return bind::dispatch(a, "a", [&](auto tag) -> py::object {
    using T = decltype(tag);
    const auto A = bind::batch<T>(a, {4}, "a"), B = bind::batch<T>(b, {4}, "b");
    const auto U = bind::params<T>(u, "u");
    const py::ssize_t n = std::max({A.size(), B.size(), U.size()});
    auto out = bind::output<T>(n, {4}, A.single && B.single && U.single);
    Eigen::Map<QuaternionRows<T>> Q(out.mutable_data(), n, 4);
    {
      py::gil_scoped_release release;
      slerp<T>(quaternions(A), quaternions(B), column(U), Q);
    }
    return std::move(out);
  });
}

// The spline in the dtype of its keys.
class PySpline {
 public:
  PySpline(const py::object& keys, const py::object& times)
      : spline_(bind::dispatch(keys, "keys", [&](auto tag) -> Variant {
          using T = decltype(tag);
          const auto K = bind::batch<T>(keys, {4}, "keys");
          if (times.is_none()) return QuaternionSpline<T>(quaternions(K), Column<T>());
          const auto t = bind::batch<T>(times, {-1}, "times");
          if (!t.single)
            throw invalid_input("times: expected a 1D array, got shape " + bind::shape_string(t.array));
          return QuaternionSpline<T>(quaternions(K),
                                     Eigen::Map<const Column<T>>(t.array.data(), t.array.size()));
        })) {}

  py::object evaluate(const py::object& t) const { return run(t, 4, false); }
  py::object angular_velocity(const py::object& t) const { return run(t, 3, true); }

  py::object keys() const {
    return std::visit([](const auto& s) { return copy(s.keys(), {4}); }, spline_);
  }
  py::object times() const {
    return std::visit([](const auto& s) { return copy(s.times(), {}); }, spline_);
  }

 private:
  using Variant = std::variant<QuaternionSpline<float>, QuaternionSpline<double>>;

  // A new (rows, *item) array holding the row-major matrix M.
  template <typename M>
  static py::object copy(const M& matrix, std::vector<py::ssize_t> item) {
    using T = typename M::Scalar;
    auto out = bind::output<T>(matrix.rows(), std::move(item), false);
    bind::rows_of(out, matrix.rows()) = matrix;
    return std::move(out);
  }

  py::object run(const py::handle& t, py::ssize_t width, bool velocity) const {
    return std::visit(
        [&](const auto& s) -> py::object {
          using T = typename std::decay_t<decltype(s)>::Times::Scalar;
          const auto times = bind::params<T>(t, "t");
          const py::ssize_t n = times.size();
          auto out = bind::output<T>(n, {width}, times.single);
          {
            py::gil_scoped_release release;
            if (velocity)
              s.angular_velocity(
                  column(times),
                  Eigen::Map<Eigen::Matrix<T, Eigen::Dynamic, 3, Eigen::RowMajor>>(out.mutable_data(), n, 3));
            else
              s.evaluate(column(times), Eigen::Map<QuaternionRows<T>>(out.mutable_data(), n, 4));
          }
          return std::move(out);
        },
        spline_);
  }

  Variant spline_;
};

}  // namespace

void bind_interpolation(py::module_& m) {
  m.def("slerp", &slerp_py, arg("a"), arg("b"), arg("u"),
        R"doc(Spherical linear interpolation of unit quaternions (w, x, y, z).

slerp(a, b, u) = a sin((1-u) W) / sin W + b sin(u W) / sin W,  cos W = |a . b|

a, b: (4,) or (N, 4) unit quaternions; u: a number or (N,) parameters. Any of
the three may be a single item used for every row; the result is (4,) when all
are single, else (N, 4), in a's dtype. The shorter arc is taken (b is negated
when a . b < 0, so the result may differ in sign from mathutils', which negates
a instead: the same rotation). Stable at tiny angles; u outside [0, 1]
extrapolates at the same angular speed. Quaternions must have norm 1 within
1e-4 (they are then normalised); NaN raises ValueError.)doc");

  py::class_<PySpline>(m, "QuaternionSpline", R"doc(A C1 cubic spline through key rotations.

QuaternionSpline(keys, times=None)
  keys:  (K, 4) unit quaternions (w, x, y, z), K >= 2, norm 1 within 1e-4
  times: (K,) strictly increasing key times; None means 0, 1, ..., K-1

Each segment is a cubic Bezier quaternion curve (Kim, Kim & Shin 1995
cumulative form) whose control points come from Catmull-Rom tangents on the
sphere, so the curve passes through every key and its angular velocity is
continuous across keys for any key spacing. Two keys give exactly slerp. Keys
are first made sign-continuous (each on its predecessor's side), see `keys`.
Before the first and after the last key the end keys are held. Evaluations
return the dtype of `keys`.)doc")
      .def(py::init<const py::object&, const py::object&>(), arg("keys"), arg("times") = py::none())
      .def("__call__", &PySpline::evaluate, arg("t"),
           "Rotations at t (a number or (N,)): (4,) or (N, 4) unit quaternions (w, x, y, z).")
      .def("evaluate", &PySpline::evaluate, arg("t"),
           "Rotations at t (a number or (N,)): (4,) or (N, 4) unit quaternions (w, x, y, z).")
      .def("angular_velocity", &PySpline::angular_velocity, arg("t"),
           "World-frame angular velocity 2 q'(t) q(t)^-1 at t: (3,) or (N, 3), radians per unit "
           "of time (zero outside the key range).")
      .def_property_readonly("keys", &PySpline::keys,
                             "(K, 4) the keys as interpolated: normalised and sign-continuous.")
      .def_property_readonly("times", &PySpline::times, "(K,) key times.");
}
