#pragma once
// numpy <-> Eigen plumbing shared by every binding file.
//
// Inputs are float32 or float64 numpy arrays (Python sequences are taken as
// float64). A C-contiguous array of the kernel's dtype is viewed in place, never
// copied; anything else of a float dtype is copied once. Other dtypes, wrong
// shapes and non-finite values raise marionette::invalid_input -> ValueError.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <cmath>
#include <initializer_list>
#include <string>
#include <vector>

#include "marionette/error.h"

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

// A row-major view of an output array created by output().
template <typename T>
RowsMap<T> rows_of(py::array_t<T>& out, py::ssize_t n) {
  return RowsMap<T>(out.mutable_data(), n, n ? out.size() / n : 0);
}

}  // namespace marionette::bind
