// Bindings for parametric surface patches: bilinear and tensor-product Bezier
// (marionette/math/bezier_patch.h; the bilinear patch is its degree (1, 1) case).
//
// uv is (2,) or (N, 2); results are (3,) or (N, 3) to match, in the dtype of
// the control points (float32 or float64; lists are float64). Bad input raises
// marionette.native.InvalidInput (a ValueError).
#include <pybind11/stl.h>

#include <string>

#include "arrays.h"
#include "marionette/math/bezier_patch.h"

namespace py = pybind11;
using namespace marionette;
using py::arg;

namespace {

// Positions at uv, or with derivatives the tuple (position, du, dv, duv, normal).
template <typename T>
py::object evaluate(const Eigen::Ref<const PatchPoints<T>>& control, int m, int n, const py::handle& uv,
                    bool derivatives) {
  const auto b = bind::batch<T>(uv, {2}, "uv");
  const py::ssize_t count = b.size();
  const Eigen::Map<const PatchParams<T>> UV(b.array.data(), count, 2);
  auto out = [&] { return bind::output<T>(count, {3}, b.single); };
  auto view = [count](py::array_t<T>& a) { return Eigen::Map<PatchPoints<T>>(a.mutable_data(), count, 3); };
  auto p = out();
  if (!derivatives) {
    {
      py::gil_scoped_release release;
      bezier_patch<T>(control, m, n, UV, view(p));
    }
    return std::move(p);
  }
  auto du = out(), dv = out(), duv = out(), normal = out();
  {
    py::gil_scoped_release release;
    bezier_patch<T>(control, m, n, UV, view(p), view(du), view(dv), view(duv), view(normal));
  }
  return py::make_tuple(p, du, dv, duv, normal);
}

py::object bilinear_py(const py::object& corners, const py::object& uv, bool derivatives) {
  return bind::dispatch(corners, "corners", [&](auto tag) -> py::object {
    using T = decltype(tag);
    const auto c = bind::batch<T>(corners, {-1, 3}, "corners");
    // (4, 3) is one item of 4 rows; (2, 2, 3) a stack of 2 items of 2 rows.
    const bool shaped = c.single ? c.array.shape(0) == 4 : c.size() == 2 && c.array.shape(1) == 2;
    if (!shaped)
      throw invalid_input("corners: expected shape (4, 3) or (2, 2, 3), got " + bind::shape_string(c.array));
    // The degree (1, 1) Bezier patch, as bilinear_patch.h evaluates it.
    return evaluate<T>(Eigen::Map<const PatchPoints<T>>(c.array.data(), 4, 3), 1, 1, uv, derivatives);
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
    return evaluate<T>(Eigen::Map<const PatchPoints<T>>(c.array.data(), (m + 1) * (n + 1), 3), m, n, uv,
                       derivatives);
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
