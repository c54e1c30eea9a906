// Bindings for parametric surface patches: bilinear and tensor-product Bezier
// (marionette/math/bilinear_patch.h, bezier_patch.h).
//
// uv is (2,) or (N, 2); results are (3,) or (N, 3) to match, in the dtype of
// the control points (float32 or float64; lists are float64). Bad input raises
// marionette.native.InvalidInput (a ValueError).
#include <pybind11/stl.h>

#include <string>

#include "arrays.h"
#include "marionette/math/bezier_patch.h"
#include "marionette/math/bilinear_patch.h"

namespace py = pybind11;
using namespace marionette;
using py::arg;

namespace {

// Evaluate positions (or, with derivatives, the tuple (position, du, dv, duv,
// normal)) at uv through positions(UV, P) / frames(UV, P, Du, Dv, Duv, N).
template <typename T, typename Positions, typename Frames>
py::object evaluate(const py::handle& uv, bool derivatives, Positions&& positions, Frames&& frames) {
  const auto b = bind::batch<T>(uv, {2}, "uv");
  const py::ssize_t n = b.size();
  const Eigen::Map<const PatchParams<T>> UV(b.array.data(), n, 2);
  auto out = [&] { return bind::output<T>(n, {3}, b.single); };
  auto view = [n](py::array_t<T>& a) { return Eigen::Map<PatchPoints<T>>(a.mutable_data(), n, 3); };
  auto p = out();
  if (!derivatives) {
    py::gil_scoped_release release;
    positions(UV, view(p));
  } else {
    auto du = out(), dv = out(), duv = out(), normal = out();
    {
      py::gil_scoped_release release;
      frames(UV, view(p), view(du), view(dv), view(duv), view(normal));
    }
    return py::make_tuple(p, du, dv, duv, normal);
  }
  return std::move(p);
}

py::object bilinear_py(const py::object& corners, const py::object& uv, bool derivatives) {
  return bind::dispatch(corners, "corners", [&](auto tag) -> py::object {
    using T = decltype(tag);
    const auto c = bind::batch<T>(corners, {-1, 3}, "corners");
    // (4, 3) is one item of 4 rows; (2, 2, 3) a stack of 2 items of 2 rows.
    const bool shaped = c.single ? c.array.shape(0) == 4 : c.size() == 2 && c.array.shape(1) == 2;
    if (!shaped)
      throw invalid_input("corners: expected shape (4, 3) or (2, 2, 3), got " + bind::shape_string(c.array));
    const Eigen::Map<const PatchPoints<T>> C(c.array.data(), 4, 3);
    return evaluate<T>(
        uv, derivatives, [&](const auto& UV, auto P) { bilinear_patch<T>(C, UV, P); },
        [&](const auto& UV, auto P, auto Du, auto Dv, auto Duv, auto N) {
          bilinear_patch<T>(C, UV, P, Du, Dv, Duv, N);
        });
  });
}

py::object bezier_py(const py::object& control, const py::object& uv, bool derivatives) {
  return bind::dispatch(control, "control", [&](auto tag) -> py::object {
    using T = decltype(tag);
    const auto c = bind::batch<T>(control, {-1, -1, 3}, "control");
    if (!c.single)
      throw invalid_input("control: expected one (m+1, n+1, 3) grid, got shape " +
                          bind::shape_string(c.array));
    const int m = int(c.array.shape(0)) - 1, n = int(c.array.shape(1)) - 1;
    const Eigen::Map<const PatchPoints<T>> C(c.array.data(), (m + 1) * (n + 1), 3);
    return evaluate<T>(
        uv, derivatives, [&](const auto& UV, auto P) { bezier_patch<T>(C, m, n, UV, P); },
        [&](const auto& UV, auto P, auto Du, auto Dv, auto Duv, auto N) {
          bezier_patch<T>(C, m, n, UV, P, Du, Dv, Duv, N);
        });
  });
}

const char* frames_doc = R"doc(
With derivatives=True the result is the tuple (position, du, dv, duv, normal),
each shaped like position: df/du, df/dv, the twist d2f/dudv and the unit normal
du x dv / |du x dv|. Where du x dv vanishes because a tangent does (a collapsed
edge, as at a pole or a triangle's apex) the normal is its limit from inside the
patch; where no normal is defined (e.g. all control points equal) it is (0, 0, 0),
never NaN. uv outside [0, 1]^2 extends the polynomial (it is not rejected).)doc";

}  // namespace

void bind_surfaces(py::module_& m) {
  m.def("bilinear_patch", &bilinear_py, arg("corners"), arg("uv"), arg("derivatives") = false,
        (std::string(R"doc(Bilinear patch through four corners.

f(u, v) = p00 (1-u)(1-v) + p01 (1-u) v + p10 u (1-v) + p11 u v

corners: (2, 2, 3) grid p[i][j] (i along u), or (4, 3) rows p00, p01, p10, p11
(that grid flattened, NOT perimeter order); uv: (2,) or (N, 2).
Returns positions (3,) or (N, 3) in the dtype of corners.)doc") +
         frames_doc)
            .c_str());
  m.def("bezier_patch", &bezier_py, arg("control"), arg("uv"), arg("derivatives") = false,
        (std::string(R"doc(Tensor-product Bezier patch of any degree (bicubic for a 4 x 4 grid).

f(u, v) = sum_ij b_ij B_i^m(u) B_j^n(v)

control: (m+1, n+1, 3) control points b[i][j], i along u, 1 <= m, n <= 40;
uv: (2,) or (N, 2). Returns positions (3,) or (N, 3) in the dtype of control.)doc") +
         frames_doc)
            .c_str());
}
