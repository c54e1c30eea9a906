// PCA against the eigendecomposition of the sample covariance (Eigen's
// SelfAdjointEigenSolver), orthonormality, reconstruction error equal to the
// reported residual, exact reconstruction at full rank, data drawn from a known
// subspace, float input; bad input.
#include "marionette/blendshape/pca.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <limits>
#include <random>

#include "marionette/error.h"

namespace {

using marionette::invalid_input;
using marionette::pca;
using marionette::pca_project;
using marionette::pca_reconstruct;
using marionette::PcaBasis;
using Matrix = PcaBasis::RowMatrix;

Matrix random_samples(std::mt19937& gen, Eigen::Index n, Eigen::Index D) {
  std::normal_distribution<double> g;
  Matrix X(n, D);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < D; ++j) X(i, j) = g(gen) * (1 + j) + 3;  // distinct variances, offset mean
  return X;
}

Matrix reconstructed(const PcaBasis& basis, const Matrix& X) {
  Matrix C(X.rows(), basis.size()), R(X.rows(), X.cols());
  pca_project(basis, X, C);
  pca_reconstruct(basis, C, R);
  return R;
}

TEST(Pca, EigenvaluesAndAxesMatchTheCovariance) {
  std::mt19937 gen(31);
  for (int trial = 0; trial < 10; ++trial) {
    const Matrix X = random_samples(gen, 50 + trial, 6);
    const PcaBasis basis = pca<double>(X, 6);
    const Eigen::MatrixXd centred = X.rowwise() - X.colwise().mean();
    const Eigen::MatrixXd cov = centred.transpose() * centred / double(X.rows() - 1);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);  // ascending
    for (int j = 0; j < 6; ++j) {
      EXPECT_NEAR(basis.eigenvalues[j], eig.eigenvalues()[5 - j], 1e-10 * eig.eigenvalues()[5]) << j;
      EXPECT_NEAR(std::abs(basis.components.row(j).dot(eig.eigenvectors().col(5 - j))), 1.0, 1e-8) << j;
    }
    EXPECT_LE((basis.mean - X.colwise().mean().transpose()).norm(), 1e-12 * X.norm());
  }
}

TEST(Pca, ComponentsAreOrthonormalSortedAndSigned) {
  std::mt19937 gen(32);
  const Matrix X = random_samples(gen, 20, 300);
  const PcaBasis basis = pca<double>(X, 12);
  ASSERT_EQ(basis.size(), 12);
  EXPECT_LE((basis.components * basis.components.transpose() - Eigen::MatrixXd::Identity(12, 12)).norm(), 1e-12);
  for (Eigen::Index j = 1; j < basis.eigenvalues.size(); ++j) EXPECT_LE(basis.eigenvalues[j], basis.eigenvalues[j - 1]);
  for (Eigen::Index j = 0; j < 12; ++j) {
    Eigen::Index at;
    basis.components.row(j).cwiseAbs().maxCoeff(&at);
    EXPECT_GT(basis.components(j, at), 0);
  }
}

TEST(Pca, ReconstructionErrorIsTheReportedResidual) {
  std::mt19937 gen(33);
  const Matrix X = random_samples(gen, 30, 90);
  for (int k : {1, 3, 10, 29, 30}) {
    const PcaBasis basis = pca<double>(X, k);
    const double err = (reconstructed(basis, X) - X).squaredNorm();
    EXPECT_NEAR(err, basis.residual_squared(), 1e-9 * X.squaredNorm()) << k;
    const double total = basis.eigenvalues.sum();
    EXPECT_NEAR(basis.variance_explained(), basis.eigenvalues.head(k).sum() / total, 1e-14) << k;
    // Covariance eigenvalues times N - 1 are the squared singular values of the centred data.
    EXPECT_NEAR(basis.residual_squared(), basis.eigenvalues.tail(basis.eigenvalues.size() - k).sum() * 29,
                1e-9 * X.squaredNorm());
  }
  // N samples span at most N - 1 directions around their mean: N - 1 components are exact.
  const PcaBasis full = pca<double>(X, 29);
  EXPECT_LE((reconstructed(full, X) - X).cwiseAbs().maxCoeff(), 1e-10 * X.cwiseAbs().maxCoeff());
  EXPECT_NEAR(full.variance_explained(), 1.0, 1e-12);
}

TEST(Pca, RecoversAKnownSubspace) {
  std::mt19937 gen(34);
  std::normal_distribution<double> g;
  const Eigen::Index D = 200, n = 40;
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(Eigen::MatrixXd::Random(D, 3));
  const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(D, 3);  // orthonormal columns
  Matrix X(n, D);
  for (Eigen::Index i = 0; i < n; ++i)
    X.row(i) = (Q * Eigen::Vector3d(5 * g(gen), 2 * g(gen), 0.5 * g(gen))).transpose() + Eigen::RowVectorXd::Constant(D, 1.0);
  const PcaBasis basis = pca<double>(X, 3);
  // The basis spans range(Q): projecting it onto Q keeps it whole.
  EXPECT_LE(((basis.components * Q) * (basis.components * Q).transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-10);
  EXPECT_NEAR(basis.variance_explained(), 1.0, 1e-12);
  EXPECT_LE(basis.eigenvalues.tail(basis.eigenvalues.size() - 3).maxCoeff(), 1e-20 * basis.eigenvalues[0]);
}

TEST(Pca, FloatInputMatchesDouble) {
  std::mt19937 gen(35);
  const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Xf =
      random_samples(gen, 15, 40).cast<float>();
  const PcaBasis a = pca<float>(Xf, 4);
  const PcaBasis b = pca<double>(Xf.cast<double>(), 4);
  EXPECT_LE((a.components - b.components).norm(), 1e-12);
  EXPECT_LE((a.eigenvalues - b.eigenvalues).norm(), 1e-12 * b.eigenvalues[0]);
}

TEST(Pca, BadInputThrows) {
  std::mt19937 gen(36);
  const Matrix X = random_samples(gen, 5, 4);
  EXPECT_THROW(pca<double>(X.topRows(1), 1), invalid_input);
  EXPECT_THROW(pca<double>(X, 0), invalid_input);
  EXPECT_THROW(pca<double>(X, 5), invalid_input);
  Matrix bad = X;
  bad(2, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(pca<double>(bad, 2), invalid_input);
  const PcaBasis basis = pca<double>(X, 2);
  Matrix C(5, 3), R(5, 4);
  EXPECT_THROW(pca_project(basis, X, C), invalid_input);
  EXPECT_THROW(pca_reconstruct(basis, C, R), invalid_input);
  Matrix wide(5, 5);
  Matrix C2(5, 2);
  EXPECT_THROW(pca_project(basis, wide, C2), invalid_input);
}

}  // namespace
