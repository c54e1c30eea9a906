#pragma once
// Principal component analysis of shapes (the course notes' PCA / EigenFace):
// centre the #N samples (rows of X, each a flattened shape), take the thin SVD
// X - mean = U S V^T (Eigen's BDCSVD, in double), and keep the first k right
// singular vectors as the basis. Eigenvalues of the sample covariance are
// s_j^2 / (N - 1), sorted descending; variance explained by k components is
// sum_{j<k} s_j^2 / sum_j s_j^2. Reconstructing the samples from k components
// leaves exactly sum_{j>=k} s_j^2 of squared (Frobenius) error. Each
// component's sign is fixed so that its largest-magnitude entry is positive.
#include <Eigen/Core>

namespace marionette {

struct PcaBasis {
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Eigen::VectorXd mean;         // #D
  RowMatrix components;         // k by #D, orthonormal rows
  Eigen::VectorXd eigenvalues;  // min(#N, #D) covariance eigenvalues, descending
  Eigen::VectorXd singular_values;  // the matching singular values of the centred samples

  Eigen::Index size() const { return components.rows(); }
  // Fraction of the total variance the first k components explain (1 when there is none).
  double variance_explained() const;
  // Squared Frobenius error of reconstructing the samples from the k components.
  double residual_squared() const;
};

// Inputs:
//   X  #N by #D samples (row-major), N >= 2, finite
//   k  number of components, 1 <= k <= min(N, D)
// Throws marionette::invalid_input otherwise.
template <typename T>
PcaBasis pca(const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>& X, int k);

// Coefficients C (#N by k) of samples X (#N by #D): C = (X - mean) V_k.
void pca_project(const PcaBasis& basis, const Eigen::Ref<const PcaBasis::RowMatrix>& X,
                 Eigen::Ref<PcaBasis::RowMatrix> C);

// Samples X (#N by #D) from coefficients C (#N by k): X = mean + C V_k^T.
void pca_reconstruct(const PcaBasis& basis, const Eigen::Ref<const PcaBasis::RowMatrix>& C,
                     Eigen::Ref<PcaBasis::RowMatrix> X);

}  // namespace marionette
