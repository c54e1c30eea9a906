// Bindings for curves: Bezier, Catmull-Rom, C2 Hermite, uniform cubic B-splines,
// cubic basis conversion and arc length tables (marionette/math/*.h).
//
// Points are (P, d) arrays, d >= 1; parameters are a number or an (N,) array,
// and evaluations return (d,) or (N, d) to match. Results have the dtype of the
// points (float32 or float64); bad input raises marionette.native.InvalidInput
// (a ValueError).
#include <cstring>
#include <string>
#include <vector>

#include "arrays.h"
#include "marionette/math/arc_length.h"
#include "marionette/math/bezier.h"
#include "marionette/math/bezier_derivative.h"
#include "marionette/math/bezier_matrix.h"
#include "marionette/math/bezier_spline.h"
#include "marionette/math/bspline.h"
#include "marionette/math/bspline_interpolate.h"
#include "marionette/math/catmull_rom.h"
#include "marionette/math/cubic_basis.h"
#include "marionette/math/de_casteljau.h"
#include "marionette/math/hermite_segments.h"
#include "marionette/math/hermite_spline.h"

namespace py = pybind11;
using namespace marionette;
using bind::Batch;
using py::arg;

namespace {

// A (P, d) array of points.
template <typename T>
Batch<T> points_arg(const py::handle& obj, const char* name) {
  auto b = bind::batch<T>(obj, {-1}, name);
  if (b.single) throw invalid_input(std::string(name) + ": expected a (P, d) array, got shape " + bind::shape_string(b.array));
  return b;
}

template <typename T>
Eigen::Map<const CurveVector<T>> vec(const Batch<T>& b) {
  return Eigen::Map<const CurveVector<T>>(b.array.data(), b.size());
}

// Knots: None (uniform) or an (n,) array.
template <typename T>
CurveVector<T> knots_arg(const py::handle& obj) {
  if (obj.is_none()) return CurveVector<T>();
  const auto b = bind::params<T>(obj, "knots");
  if (b.single) throw invalid_input("knots: expected a 1D array");
  return vec(b);
}

// An optional (d,) vector (end tangent); empty when None.
template <typename T>
CurveVector<T> vector_arg(const py::handle& obj, const char* name) {
  if (obj.is_none()) return CurveVector<T>();
  const auto b = bind::batch<T>(obj, {-1}, name);
  if (!b.single) throw invalid_input(std::string(name) + ": expected shape (d,)");
  return Eigen::Map<const CurveVector<T>>(b.array.data(), b.rows.cols());
}

// (S, n+1, d) segments viewed as #S(n+1) by d rows; sets the degree.
template <typename T>
Eigen::Map<const CurveRows<T>> segments_view(const Batch<T>& b, int& degree) {
  if (b.single) throw invalid_input("segments: expected an (S, n+1, d) array");
  degree = static_cast<int>(b.array.shape(1)) - 1;
  return Eigen::Map<const CurveRows<T>>(b.array.data(), b.size() * b.array.shape(1), b.array.shape(2));
}

// Copy a result into a new array of `shape` (its size must match).
template <typename T>
py::array_t<T> to_array(const CurveRows<T>& m, std::vector<py::ssize_t> shape) {
  py::array_t<T> out(shape);
  if (m.size()) std::memcpy(out.mutable_data(), m.data(), sizeof(T) * m.size());
  return out;
}

// Evaluate kernel(values) into an (N, d) or (d,) output matching the parameters.
template <typename T, typename F>
py::array_t<T> evaluate(const Batch<T>& u, Eigen::Index d, F&& kernel) {
  auto out = bind::output<T>(u.size(), {static_cast<py::ssize_t>(d)}, u.single);
  bind::RowsMap<T> values(out.mutable_data(), u.size(), d);
  {
    py::gil_scoped_release release;
    kernel(values);
  }
  return out;
}

SplineEnds spline_ends(const std::string& ends, const py::handle& start, const py::handle& end) {
  if (ends == "natural") {
    if (!start.is_none() || !end.is_none())
      throw invalid_input("start_tangent/end_tangent are only used with ends='clamped'");
    return SplineEnds::natural;
  }
  if (ends == "clamped") {
    if (start.is_none() || end.is_none()) throw invalid_input("ends='clamped' needs start_tangent and end_tangent");
    return SplineEnds::clamped;
  }
  throw invalid_input("ends: expected 'natural' or 'clamped', got '" + ends + "'");
}

CatmullRomEnds catmull_rom_ends(const std::string& ends) {
  if (ends == "linear") return CatmullRomEnds::linear;
  if (ends == "phantom") return CatmullRomEnds::phantom;
  if (ends == "natural") return CatmullRomEnds::natural;
  throw invalid_input("ends: expected 'linear', 'phantom' or 'natural', got '" + ends + "'");
}

CubicBasis cubic_basis(const std::string& name) {
  if (name == "monomial") return CubicBasis::monomial;
  if (name == "bezier") return CubicBasis::bezier;
  if (name == "hermite") return CubicBasis::hermite;
  if (name == "bspline") return CubicBasis::bspline;
  throw invalid_input("basis: expected 'monomial', 'bezier', 'hermite' or 'bspline', got '" + name + "'");
}

// Evaluate #S*4 by d cubic Bezier segments (a spline on `knots`) at t.
template <typename T>
py::array_t<T> eval_cubic_segments(const CurveRows<T>& segments, const CurveVector<T>& knots, const py::handle& t,
                                   int derivative) {
  const auto tb = bind::params<T>(t, "t");
  return evaluate<T>(tb, segments.cols(), [&](bind::RowsMap<T>& v) {
    bezier_spline<T>(segments, 3, knots, vec(tb), derivative, v);
  });
}

template <typename T>
CurveRows<T> catmull_rom_segments(const py::handle& points, const py::handle& knots, const std::string& ends) {
  CurveRows<T> seg;
  catmull_rom<T>(points_arg<T>(points, "points").rows, knots_arg<T>(knots), catmull_rom_ends(ends), seg);
  return seg;
}

template <typename T>
CurveRows<T> hermite_cubic_segments(const py::handle& points, const py::handle& tangents, const py::handle& knots) {
  const auto P = points_arg<T>(points, "points");
  const auto V = points_arg<T>(tangents, "tangents");
  CurveRows<T> seg;
  hermite_segments<T>(P.rows, V.rows, knots_arg<T>(knots), seg);
  return seg;
}

py::array_t<double> matrix_array(const CurveRows<double>& m) { return to_array<double>(m, {m.rows(), m.cols()}); }

// Default tolerance: 1e-10 of the control polygon's length (a bound on the curve's).
double default_tolerance(const CurveRows<double>& rows, int degree) {
  double polygon = 0.0;
  const Eigen::Index per = degree + 1;
  for (Eigen::Index r = 0; r + 1 < rows.rows(); ++r)
    if ((r + 1) % per) polygon += (rows.row(r + 1) - rows.row(r)).norm();
  return polygon > 0.0 ? 1e-10 * polygon : 1.0;
}

ArcLengthTable make_table(const CurveRows<double>& rows, int degree, const CurveVector<double>& knots,
                          const py::object& tol) {
  const double t = tol.is_none() ? default_tolerance(rows, degree) : py::cast<double>(tol);
  py::gil_scoped_release release;
  return ArcLengthTable(rows, degree, knots, t);
}

// Apply f (double -> double) to a number or an (N,) array; the result matches the input's dtype.
template <typename F>
py::object map_params(const py::handle& x, const char* name, F&& f) {
  return bind::dispatch(x, name, [&](auto tag) -> py::object {
    using T = decltype(tag);
    const auto b = bind::params<T>(x, name);
    if (b.single) return py::float_(f(static_cast<double>(b.rows(0, 0))));
    py::array_t<T> out(b.size());
    T* o = out.mutable_data();
    const T* in = b.array.data();
    {
      py::gil_scoped_release release;
      for (py::ssize_t i = 0; i < b.size(); ++i) o[i] = static_cast<T>(f(static_cast<double>(in[i])));
    }
    return out;
  });
}

}  // namespace

void bind_curves(py::module_& m) {
  m.def("bezier", [](const py::handle& points, const py::handle& u, int derivative) {
    return bind::dispatch(points, "points", [&](auto tag) -> py::object {
      using T = decltype(tag);
      const auto P = points_arg<T>(points, "points");
      const auto ub = bind::params<T>(u, "u");
      CurveRows<T> curve = P.rows;
      if (derivative != 0) bezier_derivative<T>(P.rows, derivative, curve);
      return evaluate<T>(ub, P.rows.cols(), [&](bind::RowsMap<T>& v) { bezier<T>(curve, vec(ub), v); });
    });
  }, arg("points"), arg("u"), arg("derivative") = 0,
  R"(Bezier curve (or its k-th derivative) by Bernstein sums, stable at high degree.

points: (P, d) control points, degree P-1 <= 40; u: number or (N,) parameters
(the curve spans [0, 1]); derivative: k >= 0 (d^k f/du^k). Returns (d,) or (N, d).)");

  m.def("de_casteljau", [](const py::handle& points, const py::handle& u) {
    return bind::dispatch(points, "points", [&](auto tag) -> py::object {
      using T = decltype(tag);
      const auto P = points_arg<T>(points, "points");
      const auto ub = bind::params<T>(u, "u");
      return evaluate<T>(ub, P.rows.cols(), [&](bind::RowsMap<T>& v) { de_casteljau<T>(P.rows, vec(ub), v); });
    });
  }, arg("points"), arg("u"),
  "Bezier curve by de Casteljau's repeated interpolation. points: (P, d); u: number or (N,).\n"
  "Returns (d,) or (N, d).");

  m.def("bezier_split", [](const py::handle& points, double u) {
    return bind::dispatch(points, "points", [&](auto tag) -> py::object {
      using T = decltype(tag);
      const auto P = points_arg<T>(points, "points");
      CurveRows<T> left, right;
      de_casteljau_split<T>(P.rows, static_cast<T>(u), left, right);
      return py::make_tuple(to_array<T>(left, {left.rows(), left.cols()}), to_array<T>(right, {right.rows(), right.cols()}));
    });
  }, arg("points"), arg("u"),
  "Subdivide a Bezier curve at u (de Casteljau). points: (P, d). Returns (left, right), each (P, d),\n"
  "tracing the curve on [0, u] and [u, 1].");

  m.def("bezier_derivative", [](const py::handle& points, int order) {
    return bind::dispatch(points, "points", [&](auto tag) -> py::object {
      using T = decltype(tag);
      CurveRows<T> d;
      bezier_derivative<T>(points_arg<T>(points, "points").rows, order, d);
      return to_array<T>(d, {d.rows(), d.cols()});
    });
  }, arg("points"), arg("order") = 1,
  "Control points of the order-k derivative curve: (P, d) -> (P-k, d) (one zero row if k >= P).\n"
  "For k = 1 they are n (b_(i+1) - b_i).");

  m.def("bezier_matrix", [](int degree) {
    CurveRows<double> M;
    bezier_matrix<double>(degree, M);
    return matrix_array(M);
  }, arg("degree"),
  "The (n+1, n+1) Bezier -> monomial matrix M: f(u) = [b_0..b_n] M [1, u, ..., u^n]^T, so the\n"
  "monomial coefficients are M.T @ points. float64.");

  m.def("cubic_basis_matrix", [](const std::string& basis) {
    const Eigen::Matrix4d M = cubic_basis_matrix<double>(cubic_basis(basis));
    return matrix_array(CurveRows<double>(M));
  }, arg("basis"),
  "4x4 basis matrix M of 'monomial', 'bezier', 'hermite' ([p0, p1, p0', p1']) or 'bspline':\n"
  "f(u) = G.T @ M @ [1, u, u^2, u^3] for a (4, d) geometry G. float64.");

  m.def("convert_cubic", [](const py::handle& coeffs, const std::string& source, const std::string& target) {
    return bind::dispatch(coeffs, "coeffs", [&](auto tag) -> py::object {
      using T = decltype(tag);
      const auto b = bind::batch<T>(coeffs, {4, -1}, "coeffs");
      const Eigen::Index d = b.array.shape(b.single ? 1 : 2);
      const Eigen::Map<const CurveRows<T>> rows(b.array.data(), 4 * b.size(), d);
      CurveRows<T> out;
      convert_cubic_basis<T>(rows, cubic_basis(source), cubic_basis(target), out);
      if (b.single) return to_array<T>(out, {4, d});
      return to_array<T>(out, {b.size(), 4, d});
    });
  }, arg("coeffs"), arg("source"), arg("target"),
  "Convert cubic segments between 'monomial', 'bezier', 'hermite' and 'bspline' geometry.\n"
  "coeffs: (4, d) or (S, 4, d); returns the same shape.");

  m.def("bezier_spline_eval", [](const py::handle& segments, const py::handle& t, const py::handle& knots,
                                 int derivative) {
    return bind::dispatch(segments, "segments", [&](auto tag) -> py::object {
      using T = decltype(tag);
      const auto b = bind::batch<T>(segments, {-1, -1}, "segments");
      int degree = 0;
      const auto rows = segments_view(b, degree);
      const auto tb = bind::params<T>(t, "t");
      const CurveVector<T> kn = knots_arg<T>(knots);
      return evaluate<T>(tb, rows.cols(), [&](bind::RowsMap<T>& v) {
        bezier_spline<T>(rows, degree, kn, vec(tb), derivative, v);
      });
    });
  }, arg("segments"), arg("t"), arg("knots") = py::none(), arg("derivative") = 0,
  "Evaluate a piecewise Bezier curve. segments: (S, n+1, d); knots: (S+1,) increasing or None\n"
  "(0..S); t: number or (N,) in [knots[0], knots[-1]]; derivative: k (d^k f/dt^k).\n"
  "Returns (d,) or (N, d).");

  m.def("catmull_rom", [](const py::handle& points, const py::handle& knots, const std::string& ends) {
    return bind::dispatch(points, "points", [&](auto tag) -> py::object {
      using T = decltype(tag);
      const CurveRows<T> seg = catmull_rom_segments<T>(points, knots, ends);
      return to_array<T>(seg, {seg.rows() / 4, 4, seg.cols()});
    });
  }, arg("points"), arg("knots") = py::none(), arg("ends") = "linear",
  R"(Catmull-Rom spline through points as cubic Bezier segments.

points: (P, d), P >= 2; knots: (P,) increasing or None (0..P-1);
ends: 'linear' (end tangent = first/last chord slope), 'phantom' (phantom points
2p0 - p1 at mirrored knots: the same curve as 'linear') or 'natural' (f'' = 0).
Segment i: b1 = p_i + s_i h_i / 3, b2 = p_(i+1) - s_(i+1) h_i / 3 with
s_i = (p_(i+1) - p_(i-1)) / (t_(i+1) - t_(i-1)), h_i = t_(i+1) - t_i.
Returns (P-1, 4, d).)");

  m.def("catmull_rom_eval", [](const py::handle& points, const py::handle& t, const py::handle& knots,
                               const std::string& ends, int derivative) {
    return bind::dispatch(points, "points", [&](auto tag) -> py::object {
      using T = decltype(tag);
      return eval_cubic_segments<T>(catmull_rom_segments<T>(points, knots, ends), knots_arg<T>(knots), t, derivative);
    });
  }, arg("points"), arg("t"), arg("knots") = py::none(), arg("ends") = "linear", arg("derivative") = 0,
  "Evaluate the Catmull-Rom spline (see catmull_rom) at t: number or (N,) in [t_0, t_m].\n"
  "Returns (d,) or (N, d).");

  m.def("hermite_spline", [](const py::handle& points, const py::handle& knots, const std::string& ends,
                             const py::handle& start_tangent, const py::handle& end_tangent) {
    return bind::dispatch(points, "points", [&](auto tag) -> py::object {
      using T = decltype(tag);
      const SplineEnds e = spline_ends(ends, start_tangent, end_tangent);
      CurveRows<T> v;
      hermite_spline<T>(points_arg<T>(points, "points").rows, knots_arg<T>(knots), e,
                        vector_arg<T>(start_tangent, "start_tangent"), vector_arg<T>(end_tangent, "end_tangent"), v);
      return to_array<T>(v, {v.rows(), v.cols()});
    });
  }, arg("points"), arg("knots") = py::none(), arg("ends") = "natural", arg("start_tangent") = py::none(),
  arg("end_tangent") = py::none(),
  R"(Tangents (df/dt at the knots) of the C2 cubic Hermite spline through points.

points: (P, d), P >= 2; knots: (P,) increasing or None (0..P-1, where the system is
p'_(i-1) + 4 p'_i + p'_(i+1) = 3 (p_(i+1) - p_(i-1))); ends: 'natural' (f'' = 0) or
'clamped' with start_tangent, end_tangent: (d,). Returns (P, d).)");

  m.def("hermite_segments", [](const py::handle& points, const py::handle& tangents, const py::handle& knots) {
    return bind::dispatch(points, "points", [&](auto tag) -> py::object {
      using T = decltype(tag);
      const CurveRows<T> seg = hermite_cubic_segments<T>(points, tangents, knots);
      return to_array<T>(seg, {seg.rows() / 4, 4, seg.cols()});
    });
  }, arg("points"), arg("tangents"), arg("knots") = py::none(),
  "Piecewise cubic Hermite data -> Bezier segments. points, tangents (df/dt): (P, d);\n"
  "knots: (P,) or None. Returns (P-1, 4, d).");

  m.def("hermite_eval", [](const py::handle& points, const py::handle& tangents, const py::handle& t,
                           const py::handle& knots, int derivative) {
    return bind::dispatch(points, "points", [&](auto tag) -> py::object {
      using T = decltype(tag);
      return eval_cubic_segments<T>(hermite_cubic_segments<T>(points, tangents, knots), knots_arg<T>(knots), t,
                                    derivative);
    });
  }, arg("points"), arg("tangents"), arg("t"), arg("knots") = py::none(), arg("derivative") = 0,
  "Evaluate the piecewise cubic Hermite curve through points with tangents (df/dt), both (P, d),\n"
  "at t: number or (N,) in [t_0, t_m]. Returns (d,) or (N, d).");

  m.def("bspline_eval", [](const py::handle& control, const py::handle& u, int derivative) {
    return bind::dispatch(control, "control", [&](auto tag) -> py::object {
      using T = decltype(tag);
      const auto C = points_arg<T>(control, "control");
      const auto ub = bind::params<T>(u, "u");
      return evaluate<T>(ub, C.rows.cols(), [&](bind::RowsMap<T>& v) { bspline<T>(C.rows, vec(ub), derivative, v); });
    });
  }, arg("control"), arg("u"), arg("derivative") = 0,
  R"(Uniform cubic B-spline. control: (C, d), C >= 4; u: number or (N,) in [0, C-3]
(segment j on [j, j+1] uses control[j:j+4]; knot vector -3, ..., C). Returns (d,) or (N, d).)");

  m.def("bspline_segments", [](const py::handle& control) {
    return bind::dispatch(control, "control", [&](auto tag) -> py::object {
      using T = decltype(tag);
      CurveRows<T> seg;
      bspline_segments<T>(points_arg<T>(control, "control").rows, seg);
      return to_array<T>(seg, {seg.rows() / 4, 4, seg.cols()});
    });
  }, arg("control"), "The uniform cubic B-spline as Bezier segments: (C, d) -> (C-3, 4, d).");

  m.def("bspline_interpolate", [](const py::handle& points, const std::string& ends, const py::handle& start_tangent,
                                  const py::handle& end_tangent) {
    return bind::dispatch(points, "points", [&](auto tag) -> py::object {
      using T = decltype(tag);
      const SplineEnds e = spline_ends(ends, start_tangent, end_tangent);
      CurveRows<T> c;
      bspline_interpolate<T>(points_arg<T>(points, "points").rows, e, vector_arg<T>(start_tangent, "start_tangent"),
                             vector_arg<T>(end_tangent, "end_tangent"), c);
      return to_array<T>(c, {c.rows(), c.cols()});
    });
  }, arg("points"), arg("ends") = "natural", arg("start_tangent") = py::none(), arg("end_tangent") = py::none(),
  R"(Control points of the uniform cubic B-spline through points at u = 0..P-1.

points: (P, d), P >= 2; ends: 'natural' (f'' = 0 at the ends, so control[1] = p_0 and
control[-2] = p_(P-1)) or 'clamped' with start_tangent, end_tangent (d,) = df/du.
Returns (P+2, d), for bspline_eval.)");

  py::class_<ArcLengthTable>(m, "ArcLengthTable", R"(Arc length s = g(u) of a Bezier curve or piecewise Bezier spline.

Built by adaptive Gauss-Legendre quadrature of |f'(u)| to the absolute tolerance
tol (default 1e-10 of the control polygon length); error_bound is the estimated
max error of s_at(u) and of g(u_at(s)) - s. Computed in float64.)")
      .def(py::init([](const py::handle& points, const py::object& tol) {
             const auto P = points_arg<double>(points, "points");
             const CurveRows<double> rows = P.rows;
             return make_table(rows, static_cast<int>(rows.rows()) - 1, CurveVector<double>(), tol);
           }),
           arg("points"), arg("tol") = py::none(), "From one Bezier curve's (P, d) control points (u in [0, 1]).")
      .def_static("from_segments", [](const py::handle& segments, const py::handle& knots, const py::object& tol) {
             const auto b = bind::batch<double>(segments, {-1, -1}, "segments");
             int degree = 0;
             const CurveRows<double> rows = segments_view(b, degree);
             return make_table(rows, degree, knots_arg<double>(knots), tol);
           },
           arg("segments"), arg("knots") = py::none(), arg("tol") = py::none(),
           "From (S, n+1, d) Bezier segments (e.g. catmull_rom's) on knots (S+1,) or None (0..S).")
      .def_property_readonly("length", &ArcLengthTable::length, "Total arc length.")
      .def_property_readonly("error_bound", &ArcLengthTable::error_bound, "Estimated max error of s_at / u_at.")
      .def_property_readonly("u_table", [](const ArcLengthTable& t) {
             return py::array_t<double>(t.u_table().size(), t.u_table().data());
           }, "(K+1,) breakpoints u_k of the table.")
      .def_property_readonly("s_table", [](const ArcLengthTable& t) {
             return py::array_t<double>(t.s_table().size(), t.s_table().data());
           }, "(K+1,) arc lengths s_k = g(u_k).")
      .def("s_at", [](const ArcLengthTable& t, const py::handle& u) {
             return map_params(u, "u", [&](double x) { return t.s_at(x); });
           }, arg("u"), "s = g(u) for a number or (N,) u in the parameter range.")
      .def("u_at", [](const ArcLengthTable& t, const py::handle& s) {
             // Arrays go through the batch method (checked first, then threaded for large N).
             return bind::dispatch(s, "s", [&](auto tag) -> py::object {
               using T = decltype(tag);
               const auto b = bind::params<T>(s, "s");
               if (b.single) return py::float_(t.u_at(static_cast<double>(b.rows(0, 0))));
               py::array_t<T> out(b.size());
               const Eigen::Index n = b.size();
               if constexpr (std::is_same_v<T, double>) {
                 py::gil_scoped_release release;
                 t.u_at(Eigen::Map<const CurveVector<double>>(b.array.data(), n),
                        Eigen::Map<CurveVector<double>>(out.mutable_data(), n));
               } else {
                 py::gil_scoped_release release;
                 CurveVector<double> u(n);
                 t.u_at(Eigen::Map<const CurveVector<T>>(b.array.data(), n).template cast<double>(), u);
                 Eigen::Map<CurveVector<T>>(out.mutable_data(), n) = u.cast<T>();
               }
               return std::move(out);
             });
           }, arg("s"), "Reparametrize: u = g^-1(s) for a number or (N,) s in [0, length].")
      .def("speed", [](const ArcLengthTable& t, const py::handle& u) {
             return map_params(u, "u", [&](double x) { return t.speed(x); });
           }, arg("u"), "|df/du| for a number or (N,) u.");
}
