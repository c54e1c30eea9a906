#pragma once
// Private to the kernels: the NaN check of large inputs, run in parallel inside
// the kernel call (with the GIL released by the bindings) instead of as a
// serial scan before it.
#include <Eigen/Core>
#include <cstddef>
#include <string>

#include "marionette/error.h"
#include "marionette/parallel.h"

namespace marionette::detail {

// The first row of X holding a NaN or an infinity, or -1: the first by index,
// whatever the threads' timing (parallel_first_failure); parallel from
// kDeformParallelMin rows on.
template <typename Derived>
std::ptrdiff_t first_nonfinite_row(const Eigen::DenseBase<Derived>& X) {
  return parallel_first_failure(
      X.rows(), kDeformParallelMin, [&](std::ptrdiff_t i) { return X.row(i).allFinite(); }, 4096);
}

// Throw "<who>: <name> row <i> contains NaN or infinite values" for the first bad row.
template <typename Derived>
void require_finite_rows(const Eigen::DenseBase<Derived>& X, const std::string& who, const char* name) {
  const std::ptrdiff_t bad = first_nonfinite_row(X);
  if (bad >= 0)
    throw invalid_input(who + ": " + name + " row " + std::to_string(bad) + " contains NaN or infinite values");
}

}  // namespace marionette::detail
