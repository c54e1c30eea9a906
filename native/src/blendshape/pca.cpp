#include "marionette/blendshape/pca.h"

#include <Eigen/SVD>
#include <string>

#include "marionette/error.h"

namespace marionette {

double PcaBasis::variance_explained() const {
  const double total = eigenvalues.sum();
  return total > 0 ? eigenvalues.head(size()).sum() / total : 1.0;
}

double PcaBasis::residual_squared() const {
  const Eigen::Index r = singular_values.size();
  return singular_values.tail(r - size()).squaredNorm();
}

template <typename T>
PcaBasis pca(const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>& X, int k) {
  const Eigen::Index n = X.rows(), D = X.cols();
  require(n >= 2 && D >= 1, "pca: need at least 2 samples of at least 1 value, got " + std::to_string(n) + " by " +
                                std::to_string(D));
  require(k >= 1 && k <= std::min(n, D), "pca: k must be in 1.." + std::to_string(std::min(n, D)) + ", got " +
                                             std::to_string(k));
  require(X.allFinite(), "pca: samples contain NaN or infinite values");
  PcaBasis basis;
  const Eigen::MatrixXd Xd = X.template cast<double>();
  basis.mean = Xd.colwise().mean().transpose();
  const Eigen::MatrixXd centred = Xd.rowwise() - basis.mean.transpose();
  Eigen::BDCSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeThinV);
  basis.singular_values = svd.singularValues();  // descending
  basis.eigenvalues = basis.singular_values.array().square() / double(n - 1);
  basis.components = svd.matrixV().leftCols(k).transpose();
  for (Eigen::Index j = 0; j < k; ++j) {
    Eigen::Index at;
    basis.components.row(j).cwiseAbs().maxCoeff(&at);
    if (basis.components(j, at) < 0) basis.components.row(j) *= -1;
  }
  return basis;
}

template PcaBasis pca<float>(const Eigen::Ref<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>&, int);
template PcaBasis pca<double>(const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>&, int);

void pca_project(const PcaBasis& basis, const Eigen::Ref<const PcaBasis::RowMatrix>& X,
                 Eigen::Ref<PcaBasis::RowMatrix> C) {
  require(X.cols() == basis.mean.size() && C.rows() == X.rows() && C.cols() == basis.size(),
          "pca_project: expected samples of " + std::to_string(basis.mean.size()) + " values and " +
              std::to_string(X.rows()) + " by " + std::to_string(basis.size()) + " coefficients");
  require(X.allFinite(), "pca_project: samples contain NaN or infinite values");
  C.noalias() = (X.rowwise() - basis.mean.transpose()) * basis.components.transpose();
}

void pca_reconstruct(const PcaBasis& basis, const Eigen::Ref<const PcaBasis::RowMatrix>& C,
                     Eigen::Ref<PcaBasis::RowMatrix> X) {
  require(C.cols() == basis.size() && X.rows() == C.rows() && X.cols() == basis.mean.size(),
          "pca_reconstruct: expected " + std::to_string(basis.size()) + " coefficients per sample and " +
              std::to_string(C.rows()) + " by " + std::to_string(basis.mean.size()) + " samples");
  require(C.allFinite(), "pca_reconstruct: coefficients contain NaN or infinite values");
  X.noalias() = C * basis.components;
  X.rowwise() += basis.mean.transpose();
}

}  // namespace marionette
