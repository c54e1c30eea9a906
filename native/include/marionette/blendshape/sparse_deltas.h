#pragma once
// Sparse blendshape deltas: most targets move a small region of the mesh, so
// each target i keeps only the rows it moves,
//
//   D_i = { (v, g_v (t_i[v] - b[v])) : max_c |g_v (t_i[v] - b[v])_c| > threshold },
//
// with b the base (rest) rows, t_i the target rows and g an optional per-vertex
// weight (a shape key's vertex group) baked in. Threshold 0 drops only rows that
// do not move at all, so mixing is exact. Rows are stored in ascending vertex
// order per target (CSR: offsets, indices, deltas), which lets the mixing kernel
// (blendshape_mix.h) cut every target into cache-sized vertex ranges.
#include <Eigen/Core>
#include <vector>

#include "marionette/rows.h"

namespace marionette {

template <typename T>
class SparseDeltas {
 public:
  SparseDeltas() = default;
  // An empty set of targets over `vertex_count` vertices (>= 0).
  explicit SparseDeltas(Eigen::Index vertex_count);

  // Append one target.
  //   base       #V by 3 rows the delta is taken from (the key's relative key)
  //   target     #V by 3 rows of the target
  //   threshold  rows whose largest |component| of the (weighted) delta is <= threshold are dropped (>= 0)
  //   weights    #V per-vertex factors baked into the delta, or empty for all ones
  // Throws marionette::invalid_input on mismatched sizes, NaN/infinite values or a bad threshold.
  void add(const Eigen::Ref<const Rows3<T>>& base, const Eigen::Ref<const Rows3<T>>& target, T threshold,
           const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>& weights = Eigen::Matrix<T, Eigen::Dynamic, 1>());

  // Append one target given directly as #V by 3 deltas (same threshold rule).
  void add_deltas(const Eigen::Ref<const Rows3<T>>& deltas, T threshold);

  Eigen::Index vertex_count() const { return vertex_count_; }
  int count() const { return static_cast<int>(offsets_.size()) - 1; }
  Eigen::Index nonzeros() const { return static_cast<Eigen::Index>(indices_.size()); }
  // Stored rows / (#V #targets): 1 is dense.
  double density() const;

  // CSR arrays: target i owns entries offsets()[i] .. offsets()[i+1] - 1 of
  // indices() (vertex numbers, ascending) and of the 3-per-entry deltas().
  const std::vector<Eigen::Index>& offsets() const { return offsets_; }
  const std::vector<int>& indices() const { return indices_; }
  const std::vector<T>& deltas() const { return deltas_; }

  // Target i as dense #V by 3 deltas.
  Rows3<T> dense(int i) const;

 private:
  void append(const T* base, Eigen::Index base_stride, const T* target, Eigen::Index target_stride,
              const T* weights, T threshold);
  Eigen::Index vertex_count_ = 0;
  std::vector<Eigen::Index> offsets_{0};
  std::vector<int> indices_;
  std::vector<T> deltas_;
};

}  // namespace marionette
