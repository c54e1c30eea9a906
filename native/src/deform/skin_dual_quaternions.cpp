#include "marionette/deform/skin_dual_quaternions.h"

#include <Eigen/SVD>
#include <cmath>
#include <string>

#include "marionette/error.h"
#include "marionette/math/quat_matrix.h"
#include "marionette/math/quaternion.h"
#include "marionette/math/rotation_types.h"
#include "skin_kernel.h"

namespace marionette {

// GCC 12 wrongly reports JacobiSVD's singular values as maybe uninitialised.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
void skin_dual_quaternions(const Eigen::Ref<const SkinTransforms>& M, Eigen::Ref<DualQuatRows> Q,
                           Eigen::Ref<StretchRows> S) {
  require(Q.rows() == M.rows() && S.rows() == M.rows(),
          "skin_dual_quaternions: M, Q and S have " + std::to_string(M.rows()) + ", " + std::to_string(Q.rows()) +
              " and " + std::to_string(S.rows()) + " rows");
  skin_detail::require_affine(M, "skin_dual_quaternions: M");
  const double rigid_tolerance = rotation_tolerance<double>();
  for (Eigen::Index b = 0; b < M.rows(); ++b) {
    const Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> m(M.row(b).data());
    const Eigen::Matrix3d A = m.topLeftCorner<3, 3>();
    // Square 3x3: no QR preconditioning needed.
    const Eigen::JacobiSVD<Eigen::Matrix3d, Eigen::NoQRPreconditioner> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
    // Keep R a rotation: a reflection goes into S, on its smallest axis.
    const Eigen::Matrix3d& U = svd.matrixU();
    const Eigen::Matrix3d& V = svd.matrixV();
    const Eigen::Vector3d sign(1, 1, (U * V.transpose()).determinant() < 0 ? -1 : 1);
    const Eigen::Vector3d sigma = svd.singularValues().cwiseProduct(sign);
    const Eigen::Matrix3d R = U * sign.asDiagonal() * V.transpose();
    const bool rigid = A.determinant() > 0 && (sigma.array() - 1).abs().maxCoeff() <= rigid_tolerance;
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> stretch = Eigen::Matrix3d::Identity();
    if (!rigid) stretch = V * sigma.asDiagonal() * V.transpose();
    const Quat<double> q0 = matrix_to_quat(R);
    const Quat<double> qe = 0.5 * quat_multiply(Quat<double>(0, m(0, 3), m(1, 3), m(2, 3)), q0);
    Q.row(b) << q0.transpose(), qe.transpose();
    S.row(b) = Eigen::Map<const Eigen::Matrix<double, 1, 9>>(stretch.data());
  }
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

}  // namespace marionette
