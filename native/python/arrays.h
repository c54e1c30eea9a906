#pragma once
// numpy <-> Eigen plumbing shared by every binding file.
//
// The binding contract, the same for every function of marionette.native:
// - Inputs are float32 or float64 numpy arrays (Python sequences are taken as
//   float64). A C-contiguous array of the kernel's dtype is viewed in place, never
//   copied; anything else of a float dtype (Fortran order, strided views, the
//   other float dtype) is copied once. Other dtypes and wrong shapes raise
//   marionette::invalid_input -> ValueError.
// - Point data is one row type, marionette::Rows3<T> (#N by 3, float or double).
// - A caller's `out` goes through out_array(): exactly the result's dtype and
//   shape, C-contiguous, writeable, and sharing no memory with an input unless it
//   is an input the kernel may overwrite (in place) of the result's own shape. It
//   is never converted: a wrong `out` raises instead of being silently replaced.
// - Large arrays are checked for NaN by the kernels themselves, in parallel with
//   the GIL released (marionette::parallel_first_failure), naming the first bad
//   row; batch(..., check_finite = true) is for small inputs (matrices, controls).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <initializer_list>
#include <string>
#include <vector>

#include "marionette/error.h"
#include "marionette/rows.h"

namespace marionette::bind {
namespace py = pybind11;

template <typename T>
using Rows = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <typename T>
using ConstRowsMap = Eigen::Map<const Rows<T>>;
template <typename T>
using RowsMap = Eigen::Map<Rows<T>>;

inline std::string shape_string(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

inline std::string shape_string(std::initializer_list<py::ssize_t> item) {
  std::string s = "(";
  bool first = true;
  for (auto d : item) { s += (first ? "" : ", ") + (d < 0 ? std::string("k") : std::to_string(d)); first = false; }
  return s + (item.size() == 1 ? ",)" : ")");
}

// True when `obj` holds float32 data (a numpy float32 array); everything else
// that is acceptable runs in float64. Raises for numpy arrays of other dtypes.
inline bool is_float32(const py::handle& obj, const char* name) {
  if (!py::isinstance<py::array>(obj)) return false;
  auto a = py::reinterpret_borrow<py::array>(obj);
  if (a.dtype().is(py::dtype::of<float>())) return true;
  if (a.dtype().is(py::dtype::of<double>())) return false;
  throw invalid_input(std::string(name) + ": expected a float32 or float64 array, got dtype " +
                      std::string(py::str(a.dtype())));
}

// Call f(T{}) with T = float or double chosen from the dtype of `obj`.
template <typename F>
auto dispatch(const py::handle& obj, const char* name, F&& f) {
  if (is_float32(obj, name)) return f(float{});
  return f(double{});
}

// A batch of items of a fixed shape: `rows` views it as #N by (item size).
template <typename T>
struct Batch {
  py::array_t<T, py::array::c_style> array;  // owns or borrows the data
  ConstRowsMap<T> rows;
  bool single;  // the input was one item with no leading batch dimension
  py::ssize_t size() const { return rows.rows(); }
};

// View `obj` as a batch of items of shape `item` (a -1 entry takes any length
// >= 1). Accepts one item (shape == item) or a stack (shape == (N, *item)).
template <typename T>
Batch<T> batch(const py::handle& obj, std::initializer_list<py::ssize_t> item, const char* name,
               bool check_finite = true) {
  if (!py::isinstance<py::array>(obj) && !py::isinstance<py::sequence>(obj))
    throw invalid_input(std::string(name) + ": expected an array");
  auto arr = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!arr) throw invalid_input(std::string(name) + ": could not read as a float array");
  const auto want = static_cast<py::ssize_t>(item.size());
  const bool single = arr.ndim() == want;
  if (!single && arr.ndim() != want + 1)
    throw invalid_input(std::string(name) + ": expected shape " + shape_string(item) + " or (N, " +
                        shape_string(item).substr(1) + ", got " + shape_string(arr));
  py::ssize_t width = 1, k = single ? 0 : 1;
  for (auto d : item) {
    const py::ssize_t got = arr.shape(k++);
    if ((d >= 0 && got != d) || (d < 0 && got < 1))
      throw invalid_input(std::string(name) + ": expected items of shape " + shape_string(item) +
                          ", got array of shape " + shape_string(arr));
    width *= got;
  }
  const py::ssize_t n = single ? 1 : arr.shape(0);
  ConstRowsMap<T> rows(arr.data(), n, width);
  if (check_finite && !rows.allFinite())
    throw invalid_input(std::string(name) + ": contains NaN or infinite values");
  return Batch<T>{std::move(arr), rows, single};
}

// A number or an (N,) array of parameters (a number comes back with single set).
template <typename T>
Batch<T> params(const py::handle& obj, const char* name) {
  py::object o = py::reinterpret_borrow<py::object>(obj);
  if (!py::isinstance<py::array>(o) && !py::isinstance<py::sequence>(o)) {
    auto a = py::array_t<T, py::array::forcecast>::ensure(o);
    if (!a) throw invalid_input(std::string(name) + ": expected a number or a 1D array");
    o = a;
  }
  return batch<T>(o, {}, name);
}

// A new C-contiguous array of shape (n, *item), or `item` alone when single.
template <typename T>
py::array_t<T> output(py::ssize_t n, std::vector<py::ssize_t> item, bool single) {
  if (!single) item.insert(item.begin(), n);
  return py::array_t<T>(item);
}

// A row-major view of an output array created by output() or out_array().
template <typename T>
RowsMap<T> rows_of(py::array_t<T>& out, py::ssize_t n) {
  return RowsMap<T>(out.mutable_data(), n, n ? out.size() / n : 0);
}

// #N by 3 views of a batch of (3,) items and of an (N, 3) output.
template <typename T>
Eigen::Map<const Rows3<T>> rows3(const Batch<T>& b) {
  return {b.array.data(), b.size(), 3};
}
template <typename T>
Eigen::Map<Rows3<T>> rows3(py::array_t<T>& out, py::ssize_t n) {
  return {out.mutable_data(), n, 3};
}

// (N, 3) points: a batch of (3,) items that must have the leading axis.
template <typename T>
Batch<T> points(const py::handle& obj, const char* name, bool check_finite = false) {
  auto b = batch<T>(obj, {3}, name, check_finite);
  if (b.single) throw invalid_input(std::string(name) + ": expected shape (N, 3), got (3,)");
  return b;
}

inline std::string shape_string(const std::vector<py::ssize_t>& shape) {
  std::string s = "(";
  for (size_t d = 0; d < shape.size(); ++d) s += (d ? ", " : "") + std::to_string(shape[d]);
  return s + (shape.size() == 1 ? ",)" : ")");
}

// An input that a caller's `out` is checked against: `in_place` when the kernel
// may write over it (it reads each item before writing that item).
struct Operand {
  const py::array& array;
  const char* name;
  bool in_place = false;
};

inline bool overlaps(const py::array& a, const py::array& b) {
  const auto* a0 = static_cast<const char*>(a.data());
  const auto* b0 = static_cast<const char*>(b.data());
  return a.nbytes() && b.nbytes() && a0 < b0 + b.nbytes() && b0 < a0 + a.nbytes();
}

// The result array: a new C-contiguous one of `shape` when `out` is None, else
// the caller's `out` once checked (see the contract above). Operands are
// C-contiguous (batch() made them so), so their bytes are one interval.
template <typename T>
py::array_t<T> out_array(const py::handle& out, const std::vector<py::ssize_t>& shape,
                         const std::vector<Operand>& inputs = {}, const char* name = "out") {
  if (out.is_none()) return py::array_t<T>(shape);
  const std::string n(name);
  if (!py::isinstance<py::array>(out)) throw invalid_input(n + ": expected a numpy array or None");
  auto given = py::reinterpret_borrow<py::array>(out);
  if (!given.dtype().is(py::dtype::of<T>()))
    throw invalid_input(n + ": expected dtype " + (sizeof(T) == 4 ? "float32" : "float64") + ", got " +
                        std::string(py::str(given.dtype())) + " (out is written in place, never converted)");
  const std::vector<py::ssize_t> got(given.shape(), given.shape() + given.ndim());
  if (got != shape) throw invalid_input(n + ": expected shape " + shape_string(shape) + ", got " + shape_string(got));
  if (!(given.flags() & py::array::c_style)) throw invalid_input(n + ": must be C-contiguous");
  if (!given.writeable()) throw invalid_input(n + ": must be writeable");
  for (const Operand& in : inputs) {
    if (!overlaps(given, in.array)) continue;
    const std::vector<py::ssize_t> in_shape(in.array.shape(), in.array.shape() + in.array.ndim());
    const bool same = given.data() == in.array.data() && in_shape == shape;
    if (!(same && in.in_place))
      throw invalid_input(n + ": shares memory with " + in.name +
                          (in.in_place ? " without being that array itself" : " (it must be a separate array)"));
  }
  return py::reinterpret_borrow<py::array_t<T>>(given);
}

// A numeric numpy array (or sequence) of exactly `ndim` dimensions; integer
// dtypes only when `integer`.
inline py::array numeric_array(const py::handle& obj, const char* name, int ndim, bool integer) {
  if (!py::isinstance<py::array>(obj) && !py::isinstance<py::sequence>(obj))
    throw invalid_input(std::string(name) + ": expected an array");
  const py::array a = py::array::ensure(obj);
  if (!a) throw invalid_input(std::string(name) + ": could not read as an array");
  const char kind = a.dtype().kind();
  const bool ok = kind == 'i' || kind == 'u' || (!integer && kind == 'f') || a.size() == 0;
  if (!ok)
    throw invalid_input(std::string(name) + ": expected " + (integer ? "an integer" : "a numeric") +
                        " array, got dtype " + std::string(py::str(a.dtype())));
  if (a.ndim() != ndim)
    throw invalid_input(std::string(name) + ": expected a " + std::to_string(ndim) + "-d array, got shape " +
                        shape_string(a));
  return a;
}

inline Eigen::VectorXi int32_vector(const py::array& a, const char* name) {
  const auto wide = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  Eigen::VectorXi out(wide.size());
  const std::int64_t* p = wide.data();
  for (py::ssize_t i = 0; i < wide.size(); ++i) {
    if (p[i] < std::numeric_limits<int>::min() || p[i] > std::numeric_limits<int>::max())
      throw invalid_input(std::string(name) + "[" + std::to_string(i) + "] = " + std::to_string(p[i]) +
                          " does not fit in 32 bits");
    out[i] = static_cast<int>(p[i]);
  }
  return out;
}

// The shape of a result with one (item) per row of `like`, as like's own shape.
template <typename T>
std::vector<py::ssize_t> shape_of(const Batch<T>& like) {
  return std::vector<py::ssize_t>(like.array.shape(), like.array.shape() + like.array.ndim());
}

}  // namespace marionette::bind
