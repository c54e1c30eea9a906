// Bindings for rotations: Euler angles, axis-angle, quaternions and rotation
// matrices, converted in batches (marionette/math/*.h hold the kernels).
//
// Every function takes one item or a stack of N items (a leading axis) and
// returns the same: float32 in -> float32 out, float64 (or lists) -> float64.
// Bad input raises marionette.native.InvalidInput (a ValueError).
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "arrays.h"
#include "marionette/math/axis_angle_matrix.h"
#include "marionette/math/euler_matrix.h"
#include "marionette/math/handedness.h"
#include "marionette/math/quat_axis_angle.h"
#include "marionette/math/quat_matrix.h"
#include "marionette/math/quaternion.h"
#include "marionette/math/rotation_checks.h"

namespace py = pybind11;
namespace bind = marionette::bind;
using namespace pybind11::literals;
using marionette::RotationRows;

namespace {

using Shape = std::vector<py::ssize_t>;

py::ssize_t item_size(const Shape& item) {
  py::ssize_t size = 1;
  for (auto d : item) size *= d;
  return size;
}

// The result: a new (n, *item) array (`item` alone when single), or the caller's
// `out` once it is checked to be exactly that: dtype, shape, C-contiguous,
// writeable, and sharing no memory with an input unless it is that input
// itself, of the result's shape (every kernel reads an item before writing it).
template <typename T>
struct Output {
  py::array_t<T> array;
  bind::RowsMap<T> rows;
  Output(py::ssize_t n, const Shape& item, bool single, const py::handle& out = py::none(),
         std::initializer_list<const py::array*> inputs = {})
      : array(make(n, item, single, out, inputs)), rows(array.mutable_data(), n, item_size(item)) {}

  static py::array_t<T> make(py::ssize_t n, const Shape& item, bool single, const py::handle& out,
                             std::initializer_list<const py::array*> inputs) {
    Shape want = item;
    if (!single) want.insert(want.begin(), n);
    std::vector<bind::Operand> operands;
    for (const py::array* input : inputs) operands.push_back({*input, "an input", true});
    return bind::out_array<T>(out, want, operands);
  }
};

// float32 when the first input is a float32 array and the second is too or is
// not an array (a Python number or list); float64 otherwise.
template <typename F>
py::object dispatch2(const py::handle& a, const char* name_a, const py::handle& b, const char* name_b, F&& f) {
  const bool a32 = bind::is_float32(a, name_a), b32 = bind::is_float32(b, name_b);
  if (a32 && (b32 || !py::isinstance<py::array>(b))) return f(float{});
  return f(double{});
}

// out = kernel(in) over a batch: in items of shape in_item, out items of out_item.
// Finiteness is checked by the kernels themselves, fused into their loop.
template <typename K>
py::object unary(const py::handle& in, const char* name, std::initializer_list<py::ssize_t> in_item,
                 const Shape& out_item, const py::handle& given, K&& kernel) {
  return bind::dispatch(in, name, [&](auto tag) -> py::object {
    using T = decltype(tag);
    auto b = bind::batch<T>(in, in_item, name, false);
    Output<T> out(b.size(), out_item, b.single, given, {&b.array});
    {
      py::gil_scoped_release release;
      kernel(tag, b.rows, out.rows);
    }
    return std::move(out.array);
  });
}

// out = kernel(a, b) over two batches, either of which may be one item for all.
template <typename K>
py::object binary(const py::handle& a, const char* name_a, std::initializer_list<py::ssize_t> a_item,
                  const py::handle& b, const char* name_b, std::initializer_list<py::ssize_t> b_item,
                  const Shape& out_item, const char* name, const py::handle& given, K&& kernel) {
  return dispatch2(a, name_a, b, name_b, [&](auto tag) -> py::object {
    using T = decltype(tag);
    auto ba = bind::batch<T>(a, a_item, name_a, false);
    // A Python number (an angle) is one item too.
    const bool listlike = py::isinstance<py::array>(b) || py::isinstance<py::sequence>(b);
    const py::object b_items = listlike ? py::reinterpret_borrow<py::object>(b)
                                        : py::array_t<T, py::array::forcecast>::ensure(b);
    if (!b_items) throw marionette::invalid_input(std::string(name_b) + ": expected a number or an array");
    auto bb = bind::batch<T>(b_items, b_item, name_b, false);
    const auto n = marionette::broadcast_rows(name, ba.size(), bb.size());
    Output<T> out(n, out_item, ba.single && bb.single, given, {&ba.array, &bb.array});
    {
      py::gil_scoped_release release;
      kernel(tag, ba.rows, bb.rows, out.rows);
    }
    return std::move(out.array);
  });
}

// (axis, angle) = kernel(in), for the two conversions to axis-angle.
template <typename K>
py::object to_axis_angle(const py::handle& in, const char* name, std::initializer_list<py::ssize_t> in_item,
                         K&& kernel) {
  return bind::dispatch(in, name, [&](auto tag) -> py::object {
    using T = decltype(tag);
    auto b = bind::batch<T>(in, in_item, name, false);
    Output<T> axis(b.size(), {3}, b.single), angle(b.size(), {}, b.single);
    {
      py::gil_scoped_release release;
      kernel(tag, b.rows, axis.rows, angle.rows);
    }
    return py::make_tuple(std::move(axis.array), std::move(angle.array));
  });
}

#define MARIONETTE_KERNEL(call) [&](auto tag, auto&&... rows) { using T = decltype(tag); call<T>(rows...); }

}  // namespace

void bind_rotations(py::module_& m) {
  using namespace marionette;
  m.attr("euler_orders") = py::make_tuple("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX");

  // ---- Euler angles ----
  m.def("euler_to_matrix", [](const py::object& angles, const std::string& order, const py::object& out) {
    const EulerOrder o = euler_order(order);
    return unary(angles, "angles", {3}, {3, 3}, out, [o](auto tag, const auto& e, auto& R) {
      euler_to_matrix<decltype(tag)>(e, o, R);
    });
  }, "angles"_a, "order"_a = "XYZ", "out"_a = py::none(), R"doc(
Rotation matrices of Euler angles, as mathutils.Euler(angles, order).to_matrix().

angles: (3,) or (N, 3) radians, always (about X, about Y, about Z) whatever the order.
order:  'XYZ', 'XZY', 'YXZ', 'YZX', 'ZXY' or 'ZYX': the first letter turns first,
        about the fixed axes, so 'XYZ' is R = Rz @ Ry @ Rx.
Returns (3, 3) or (N, 3, 3), the dtype of angles (float32 or float64).
Raises ValueError for an unknown order, a wrong shape or NaN/inf angles.
out: optional C-contiguous array of the result's dtype and shape to write into (and return).)doc");

  m.def("matrix_to_euler", [](const py::object& matrix, const std::string& order, int solution, const py::object& out) {
    const EulerOrder o = euler_order(order);
    require(solution == 0 || solution == 1, "solution must be 0 or 1, got " + std::to_string(solution));
    const EulerSolution s = solution == 0 ? EulerSolution::first : EulerSolution::second;
    return unary(matrix, "matrix", {3, 3}, {3}, out, [o, s](auto tag, const auto& R, auto& e) {
      matrix_to_euler<decltype(tag)>(R, o, s, e);
    });
  }, "matrix"_a, "order"_a = "XYZ", "solution"_a = 0, "out"_a = py::none(), R"doc(
Euler angles of rotation matrices (the inverse of euler_to_matrix).

matrix:   (3, 3) or (N, 3, 3) rotation matrices (max |R^T R - I| and |det R - 1| at most
          1e-4 for float32, 1e-5 for float64).
order:    as in euler_to_matrix.
solution: 0: the middle angle (about the order's second axis) in [-pi/2, pi/2];
          1: the other solution (a + pi, pi - b, c + pi) of the same matrix.
          All angles in (-pi, pi]. At gimbal lock (|cos middle| < 16 eps) the last
          axis' angle is 0 and the first takes the rotation, as in mathutils.
          mathutils' Matrix.to_euler(order) returns whichever of the two has the
          smaller sum |angles|: matrix_to_euler_compatible(matrix, (0, 0, 0)).
Returns (3,) or (N, 3) (about X, Y, Z), the dtype of matrix.
out: optional C-contiguous array of the result's dtype and shape to write into (and return).)doc");

  m.def("matrix_to_euler_both", [](const py::object& matrix, const std::string& order, const py::object& out) {
    const EulerOrder o = euler_order(order);
    return unary(matrix, "matrix", {3, 3}, {2, 3}, out, [o](auto tag, const auto& R, auto& e) {
      matrix_to_euler<decltype(tag)>(R, o, EulerSolution::both, e);
    });
  }, "matrix"_a, "order"_a = "XYZ", "out"_a = py::none(), R"doc(
Both Euler solutions of rotation matrices: (2, 3) or (N, 2, 3), [..., 0, :] being
matrix_to_euler(..., solution=0) and [..., 1, :] solution=1.
out: optional C-contiguous array of the result's dtype and shape to write into (and return).)doc");

  m.def("matrix_to_euler_compatible", [](const py::object& matrix, const py::object& previous,
                                         const std::string& order, bool sequential) {
    const EulerOrder o = euler_order(order);
    return bind::dispatch(matrix, "matrix", [&](auto tag) -> py::object {
      using T = decltype(tag);
      auto R = bind::batch<T>(matrix, {3, 3}, "matrix", false);
      auto p = bind::batch<T>(previous, {3}, "previous", false);
      Output<T> out(R.size(), {3}, R.single);
      {
        py::gil_scoped_release release;
        matrix_to_euler_compatible<T>(R.rows, o, p.rows, sequential, out.rows);
      }
      return std::move(out.array);
    });
  }, "matrix"_a, "previous"_a, "order"_a = "XYZ", "sequential"_a = false, R"doc(
Euler angles of rotation matrices closest to previous ones, for animation curves
without jumps (mathutils' Matrix.to_euler(order, compat)).

matrix:     (3, 3) or (N, 3, 3) rotation matrices.
previous:   (3,) angles for every matrix, or (N, 3) one per matrix (radians, any range).
sequential: if True, matrix n is made compatible with the result for matrix n-1 (and
            matrix 0 with previous, which must then be (3,)): bakes a whole track.
Of the two solutions, each angle moved by a multiple of 2 pi to within pi of
previous, returns the one with the smaller sum |angles - previous|; at gimbal lock
the last axis keeps previous's angle. Returns (3,) or (N, 3), the dtype of matrix.)doc");

  // ---- axis-angle ----
  m.def("axis_angle_to_matrix", [](const py::object& axis, const py::object& angle, const py::object& out) {
    return binary(axis, "axis", {3}, angle, "angle", {}, {3, 3}, "axis_angle_to_matrix",
                  out, MARIONETTE_KERNEL(axis_angle_to_matrix));
  }, "axis"_a, "angle"_a, "out"_a = py::none(), R"doc(
Rotation matrices of axis-angle pairs (Rodrigues), as mathutils.Matrix.Rotation(angle, 3, axis).

axis:  (3,) or (N, 3), any nonzero length (normalised).
angle: scalar or (N,) radians. One axis or one angle applies to every item of the other.
Returns (3, 3) or (N, 3, 3), float32 only when axis is float32 (and angle is too or
is not an array). Raises ValueError for a zero-length axis, NaN or wrong shapes.
out: optional C-contiguous array of the result's dtype and shape to write into (and return).)doc");

  m.def("matrix_to_axis_angle", [](const py::object& matrix) {
    return to_axis_angle(matrix, "matrix", {3, 3}, MARIONETTE_KERNEL(matrix_to_axis_angle));
  }, "matrix"_a, R"doc(
Axis-angle of rotation matrices: returns (axis, angle), axis (3,) or (N, 3) unit,
angle () or (N,) in [0, pi]. Accurate near 0 and near pi (the axis then comes from the
symmetric part of R). The identity gives axis (0, 1, 0).
matrix: (3, 3) or (N, 3, 3) rotation matrices (tolerances as matrix_to_euler).)doc");

  // ---- quaternions (w, x, y, z) ----
  m.def("quat_to_matrix", [](const py::object& q, const py::object& out) {
    return unary(q, "q", {4}, {3, 3}, out, MARIONETTE_KERNEL(quat_to_matrix));
  }, "q"_a, "out"_a = py::none(), R"doc(
Rotation matrices of unit quaternions, as mathutils.Quaternion(q).to_matrix().

q: (4,) or (N, 4) (w, x, y, z), unit length: | |q| - 1 | at most 1e-4 (float32) or
   1e-5 (float64), else ValueError (call quat_normalize first).
Returns (3, 3) or (N, 3, 3), the dtype of q.
out: optional C-contiguous array of the result's dtype and shape to write into (and return).)doc");

  m.def("matrix_to_quat", [](const py::object& matrix, const py::object& out) {
    return unary(matrix, "matrix", {3, 3}, {4}, out, MARIONETTE_KERNEL(matrix_to_quat));
  }, "matrix"_a, "out"_a = py::none(), R"doc(
Unit quaternions (w, x, y, z) of rotation matrices, w >= 0 (q and -q are the same
rotation; mathutils' Matrix.to_quaternion() may return either).
matrix: (3, 3) or (N, 3, 3) rotation matrices. Returns (4,) or (N, 4).
out: optional C-contiguous array of the result's dtype and shape to write into (and return).)doc");

  m.def("quat_to_axis_angle", [](const py::object& q) {
    return to_axis_angle(q, "q", {4}, MARIONETTE_KERNEL(quat_to_axis_angle));
  }, "q"_a, R"doc(
Axis-angle of unit quaternions, as mathutils' Quaternion.to_axis_angle(): returns
(axis, angle), axis (3,) or (N, 3), angle () or (N,) in [0, 2 pi] (2 atan2(|v|, w), so
that axis_angle_to_quat gives q back, not -q). q = +-1 gives axis (0, 1, 0).
q: (4,) or (N, 4) unit quaternions.)doc");

  m.def("axis_angle_to_quat", [](const py::object& axis, const py::object& angle, const py::object& out) {
    return binary(axis, "axis", {3}, angle, "angle", {}, {4}, "axis_angle_to_quat",
                  out, MARIONETTE_KERNEL(axis_angle_to_quat));
  }, "axis"_a, "angle"_a, "out"_a = py::none(), R"doc(
Unit quaternions (cos(angle/2), sin(angle/2) axis), as mathutils.Quaternion(axis, angle).
axis: (3,) or (N, 3), any nonzero length (normalised); angle: scalar or (N,).
Returns (4,) or (N, 4).
out: optional C-contiguous array of the result's dtype and shape to write into (and return).)doc");

  m.def("quat_multiply", [](const py::object& a, const py::object& b, const py::object& out) {
    return binary(a, "a", {4}, b, "b", {4}, {4}, "quat_multiply", out, MARIONETTE_KERNEL(quat_multiply));
  }, "a"_a, "b"_a, "out"_a = py::none(), R"doc(
Hamilton products a b (the rotation b, then a), as mathutils' a @ b.
a, b: (4,) or (N, 4) quaternions (w, x, y, z) of any length; one quaternion applies
to every item of the other. Returns (4,) or (N, 4).
out: optional C-contiguous array of the result's dtype and shape to write into (and return).)doc");

  m.def("quat_conjugate", [](const py::object& q, const py::object& out) {
    return unary(q, "q", {4}, {4}, out, MARIONETTE_KERNEL(quat_conjugate));
  }, "q"_a, "out"_a = py::none(), R"doc(
(w, -x, -y, -z) of (4,) or (N, 4) quaternions: the inverse rotation of a unit q.
out: optional C-contiguous array of the result's dtype and shape to write into (and return).)doc");

  m.def("quat_inverse", [](const py::object& q, const py::object& out) {
    return unary(q, "q", {4}, {4}, out, MARIONETTE_KERNEL(quat_inverse));
  }, "q"_a, "out"_a = py::none(), R"doc(
conj(q) / |q|^2 of (4,) or (N, 4) nonzero quaternions.
out: optional C-contiguous array of the result's dtype and shape to write into (and return).)doc");

  m.def("quat_normalize", [](const py::object& q, const py::object& out) {
    return unary(q, "q", {4}, {4}, out, MARIONETTE_KERNEL(quat_normalize));
  }, "q"_a, "out"_a = py::none(), R"doc(
q / |q| of (4,) or (N, 4) nonzero quaternions.
out: optional C-contiguous array of the result's dtype and shape to write into (and return).)doc");

  m.def("quat_rotate", [](const py::object& q, const py::object& v, const py::object& out) {
    return binary(q, "q", {4}, v, "v", {3}, {3}, "quat_rotate", out, MARIONETTE_KERNEL(quat_rotate));
  }, "q"_a, "v"_a, "out"_a = py::none(), R"doc(
Vectors rotated by unit quaternions, q (0, v) q*, as mathutils' Quaternion @ Vector.
q: (4,) or (N, 4) unit quaternions (tolerance as quat_to_matrix); v: (3,) or (N, 3).
One quaternion or one vector applies to every item of the other. Returns (3,) or (N, 3).
out: optional C-contiguous array of the result's dtype and shape to write into (and return).)doc");

  // ---- handedness ----
  m.def("flip_handedness_matrix", [](const py::object& matrix, const py::object& out) {
    const py::array a = py::array::ensure(matrix);
    const bool four = a && a.ndim() >= 2 && a.shape(a.ndim() - 1) == 4;
    return unary(matrix, "matrix", four ? std::initializer_list<py::ssize_t>{4, 4}
                                        : std::initializer_list<py::ssize_t>{3, 3},
                 four ? Shape{4, 4} : Shape{3, 3}, out, MARIONETTE_KERNEL(flip_handedness_matrix));
  }, "matrix"_a, "out"_a = py::none(), R"doc(
Right-handed <-> left-handed: M A M with M = diag(1, 1, -1) (the Z axis mirrored),
or diag(1, 1, -1, 1) for 4x4 transforms (rotation and translation at once).
matrix: (3, 3), (N, 3, 3), (4, 4) or (N, 4, 4). Its own inverse.
out: optional C-contiguous array of the result's dtype and shape to write into (and return).)doc");

  m.def("flip_handedness_euler", [](const py::object& angles, const py::object& out) {
    return unary(angles, "angles", {3}, {3}, out, MARIONETTE_KERNEL(flip_handedness_euler));
  }, "angles"_a, "out"_a = py::none(), R"doc(
Euler angles in the Z-mirrored frame: (-x, -y, z), valid in every order (the order is
kept). angles: (3,) or (N, 3).
out: optional C-contiguous array of the result's dtype and shape to write into (and return).)doc");

  m.def("flip_handedness_vector", [](const py::object& v, const py::object& out) {
    return unary(v, "v", {3}, {3}, out, MARIONETTE_KERNEL(flip_handedness_vector));
  }, "v"_a, "out"_a = py::none(), R"doc(
Translations or positions in the Z-mirrored frame: (x, y, -z). v: (3,) or (N, 3).
out: optional C-contiguous array of the result's dtype and shape to write into (and return).)doc");

  m.def("flip_handedness_quat", [](const py::object& q, const py::object& out) {
    return unary(q, "q", {4}, {4}, out, MARIONETTE_KERNEL(flip_handedness_quat));
  }, "q"_a, "out"_a = py::none(), R"doc(
Quaternions in the Z-mirrored frame: (w, -x, -y, z), the quaternion of M R M.
q: (4,) or (N, 4).
out: optional C-contiguous array of the result's dtype and shape to write into (and return).)doc");
}
