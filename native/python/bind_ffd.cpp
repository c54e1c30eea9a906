// Bindings for ffd: marionette.native.ffd, the lattice (free-form) deformation kernel.
#include <Python.h>

#include <string>

#include "arrays.h"
#include "marionette/deform/ffd.h"

namespace py = pybind11;
using marionette::FfdOutside;
using marionette::Rows3;
using marionette::invalid_input;

namespace {

FfdOutside parse_outside(const std::string& name) {
  if (name == "UNAFFECTED") return FfdOutside::unaffected;
  if (name == "CLAMPED") return FfdOutside::clamped;
  if (name == "EXTRAPOLATED") return FfdOutside::extrapolated;
  throw invalid_input("outside: expected 'UNAFFECTED', 'CLAMPED' or 'EXTRAPOLATED', got '" + name + "'");
}

Eigen::Array3i parse_points(const py::handle& obj) {
  const char* what = "points: expected 3 integers (points_u, points_v, points_w)";
  if (!py::isinstance<py::sequence>(obj) && !py::isinstance<py::array>(obj)) throw invalid_input(what);
  const auto seq = py::reinterpret_borrow<py::sequence>(obj);
  if (py::len(seq) != 3) throw invalid_input(what);
  Eigen::Array3i points;
  for (int a = 0; a < 3; ++a) {
    const py::object item = seq[a];
    if (PyBool_Check(item.ptr()) || !PyIndex_Check(item.ptr())) throw invalid_input(what);
    const long long v = py::cast<long long>(py::reinterpret_steal<py::object>(PyNumber_Index(item.ptr())));
    if (v < 2 || v > 64) throw invalid_input("ffd: points per axis must be in 2..64, got " + std::to_string(v));
    points[a] = static_cast<int>(v);
  }
  return points;
}

Eigen::Vector3d corner(const py::handle& obj, const char* name) {
  const auto b = marionette::bind::batch<double>(obj, {3}, name);
  if (!b.single) throw invalid_input(std::string(name) + ": expected shape (3,)");
  return Eigen::Vector3d(b.rows(0, 0), b.rows(0, 1), b.rows(0, 2));
}

template <typename T>
py::object ffd(const py::handle& rest, const py::handle& matrix, const py::handle& points,
               const py::handle& control, const py::handle& grid_min, const py::handle& grid_max,
               const std::string& outside, double falloff, const py::handle& out) {
  namespace bind = marionette::bind;
  // NaN in rest is found by the kernel, in parallel with the GIL released.
  const auto V = bind::batch<T>(rest, {3}, "rest", false);
  const auto M = bind::batch<double>(matrix, {4, 4}, "matrix");
  if (!M.single) throw invalid_input("matrix: expected shape (4, 4)");
  const auto P = bind::batch<double>(control, {3}, "control");
  const Eigen::Array3i pts = parse_points(points);
  const Eigen::Vector3d lo = corner(grid_min, "grid_min"), hi = corner(grid_max, "grid_max");
  const FfdOutside mode = parse_outside(outside);
  py::array_t<T> result = bind::out_array<T>(out, bind::shape_of(V), {{V.array, "rest", true}});

  const Eigen::Index n = V.size();
  const auto Vm = bind::rows3(V);
  const Eigen::Map<const Rows3<double>> Pm(P.array.data(), P.size(), 3);
  const Eigen::Matrix4d Mm = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(M.array.data());
  auto Om = bind::rows3(result, n);
  {
    py::gil_scoped_release release;
    marionette::ffd<T>(Vm, Mm, pts, Pm, lo, hi, mode, falloff, Om);
  }
  return std::move(result);
}

}  // namespace

void bind_ffd(py::module_& m) {
  m.def("ffd_isa", [] { return std::string(marionette::ffd_isa()); },
        R"doc(The instruction-set path ffd() runs on this CPU now: 'avx512', 'avx2' or 'portable'.
The widest the CPU has, capped by the environment variable MARIONETTE_KERNEL_ISA
('avx2' or 'portable'), which is read on every call.)doc");
  m.def(
      "ffd",
      [](py::handle rest, py::handle matrix, py::handle points, py::handle control, py::handle grid_min,
         py::handle grid_max, const std::string& outside, double falloff, py::handle out) {
        return marionette::bind::dispatch(rest, "rest", [&](auto tag) {
          using T = decltype(tag);
          return ffd<T>(rest, matrix, points, control, grid_min, grid_max, outside, falloff, out);
        });
      },
      py::arg("rest"), py::arg("matrix"), py::arg("points"), py::arg("control"), py::arg("grid_min"),
      py::arg("grid_max"), py::arg("outside") = "UNAFFECTED", py::arg("falloff") = 0.0,
      py::arg("out") = py::none(),
      R"doc(Free-form deformation by a Bezier lattice (Sederberg-Parry), positional like
Blender's Lattice modifier.

rest      (V, 3) float32 or float64 rest positions in mesh object space (viewed
          without copying when C-contiguous); a single (3,) position also works
matrix    (4, 4) affine mesh -> lattice-local map,
          lattice.matrix_world.inverted() @ mesh.matrix_world
points    (points_u, points_v, points_w), each 2..64; the degrees are points - 1
control   (P, 3) deformed control points (co_deform), lattice-local, u fastest:
          index i + j*points_u + k*points_u*points_v, P = product of points
grid_min  (3,) rest position of control point (0, 0, 0) (point.co of lattice.points[0])
grid_max  (3,) rest position of the last control point; the rest grid is regular between
outside   'UNAFFECTED' (vertices outside the box stay at rest), 'CLAMPED' (they take the
          displacement of the closest box point; Blender's KEY_LINEAR behaviour) or
          'EXTRAPOLATED' (the polynomial continued outside)
falloff   >= 0, lattice-local distance from the box over which CLAMPED/EXTRAPOLATED
          fade out smoothly (1 - smoothstep(dist / falloff)); 0 = no fade
out       optional C-contiguous array of rest's dtype and shape to write into
          (may be rest itself); returned

Returns the (V, 3) deformed positions in mesh object space, rest's dtype. The kernel
runs multithreaded with the GIL released. Raises InvalidInput on bad input.)doc");
}
