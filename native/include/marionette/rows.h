#pragma once
// The one row type of the kernels' point data: #N by 3 rows (positions,
// normals, deltas, offsets), row-major so that a C-contiguous (N, 3) numpy
// array of float32 or float64 maps onto it without a copy.
#include <Eigen/Core>

namespace marionette {

template <typename T>
using Rows3 = Eigen::Matrix<T, Eigen::Dynamic, 3, Eigen::RowMajor>;

}  // namespace marionette
