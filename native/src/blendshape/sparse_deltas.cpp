#include "marionette/blendshape/sparse_deltas.h"

#include <cmath>
#include <limits>
#include <string>

#include "marionette/error.h"

namespace marionette {

template <typename T>
SparseDeltas<T>::SparseDeltas(Eigen::Index vertex_count) : vertex_count_(vertex_count) {
  require(vertex_count >= 0 && vertex_count <= std::numeric_limits<int>::max(),
          "SparseDeltas: vertex count " + std::to_string(vertex_count) + " out of range");
}

template <typename T>
double SparseDeltas<T>::density() const {
  const double cells = double(vertex_count_) * count();
  return cells > 0 ? double(nonzeros()) / cells : 0.0;
}

template <typename T>
void SparseDeltas<T>::add(const Eigen::Ref<const Rows3<T>>& base, const Eigen::Ref<const Rows3<T>>& target,
                          T threshold, const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>& weights) {
  const std::string who = "SparseDeltas.add: ";
  require(base.rows() == vertex_count_ && target.rows() == vertex_count_,
          who + "expected " + std::to_string(vertex_count_) + " rows, got base " + std::to_string(base.rows()) +
              " and target " + std::to_string(target.rows()));
  require(weights.size() == 0 || weights.size() == vertex_count_,
          who + "expected " + std::to_string(vertex_count_) + " weights or none, got " +
              std::to_string(weights.size()));
  require(base.allFinite() && target.allFinite() && weights.allFinite(), who + "contains NaN or infinite values");
  append(base.data(), base.outerStride(), target.data(), target.outerStride(),
         weights.size() ? weights.data() : nullptr, threshold);
}

template <typename T>
void SparseDeltas<T>::add_deltas(const Eigen::Ref<const Rows3<T>>& deltas, T threshold) {
  require(deltas.rows() == vertex_count_, "SparseDeltas.add_deltas: expected " + std::to_string(vertex_count_) +
                                              " rows, got " + std::to_string(deltas.rows()));
  require(deltas.allFinite(), "SparseDeltas.add_deltas: contains NaN or infinite values");
  append(nullptr, 0, deltas.data(), deltas.outerStride(), nullptr, threshold);
}

template <typename T>
void SparseDeltas<T>::append(const T* base, Eigen::Index bs, const T* target, Eigen::Index ts, const T* weights,
                             T threshold) {
  require(std::isfinite(threshold) && threshold >= 0,
          "SparseDeltas: threshold must be finite and >= 0, got " + std::to_string(threshold));
  for (Eigen::Index v = 0; v < vertex_count_; ++v) {
    T d[3];
    const T g = weights ? weights[v] : T(1);
    T largest = 0;
    for (int c = 0; c < 3; ++c) {
      // The same float subtraction Blender's shape-key evaluation does.
      const T delta = base ? target[v * ts + c] - base[v * bs + c] : target[v * ts + c];
      d[c] = weights ? g * delta : delta;
      largest = std::max(largest, std::abs(d[c]));
    }
    if (largest > threshold) {
      indices_.push_back(static_cast<int>(v));
      deltas_.insert(deltas_.end(), d, d + 3);
    }
  }
  offsets_.push_back(nonzeros());
}

template <typename T>
Rows3<T> SparseDeltas<T>::dense(int i) const {
  require(i >= 0 && i < count(), "SparseDeltas.dense: target " + std::to_string(i) + " out of range");
  Rows3<T> D = Rows3<T>::Zero(vertex_count_, 3);
  for (Eigen::Index e = offsets_[i]; e < offsets_[i + 1]; ++e)
    for (int c = 0; c < 3; ++c) D(indices_[e], c) = deltas_[3 * e + c];
  return D;
}

template class SparseDeltas<float>;
template class SparseDeltas<double>;

}  // namespace marionette
