#include "marionette/math/cubic_basis.h"

#include <Eigen/LU>

#include "curve_detail.h"
#include "marionette/math/bezier_matrix.h"

namespace marionette {

template <typename T>
Eigen::Matrix<T, 4, 4> cubic_basis_matrix(CubicBasis basis) {
  Eigen::Matrix4d m;
  switch (basis) {
    case CubicBasis::monomial:
      m.setIdentity();
      break;
    case CubicBasis::bezier: {
      CurveRows<double> b;
      bezier_matrix<double>(3, b);
      m = b;
      break;
    }
    case CubicBasis::hermite:
      m << 1, 0, -3, 2,  //
          0, 0, 3, -2,   //
          0, 1, -2, 1,   //
          0, 0, -1, 1;
      break;
    case CubicBasis::bspline:
      m << 1, -3, 3, -1,  //
          4, 0, -6, 3,    //
          1, 3, 3, -3,    //
          0, 0, 0, 1;
      m /= 6.0;
      break;
    default:
      throw invalid_input("cubic_basis_matrix: unknown basis");
  }
  return m.cast<T>();
}

template <typename T>
void convert_cubic_basis(const Eigen::Ref<const CurveRows<T>>& coeffs, CubicBasis from, CubicBasis to,
                         CurveRows<T>& out) {
  require(coeffs.rows() >= 4 && coeffs.rows() % 4 == 0 && coeffs.cols() >= 1,
          "convert_cubic_basis: coefficients must be #4S by d (4 rows per segment)");
  require(coeffs.allFinite(), "convert_cubic_basis: coefficients contain NaN or infinite values");
  // Equal monomial coefficients: M_to^T G_to = M_from^T G_from. Built in double.
  const Eigen::Matrix4d change = cubic_basis_matrix<double>(to).transpose().inverse() *
                                 cubic_basis_matrix<double>(from).transpose();
  const Eigen::Matrix<T, 4, 4> c = change.cast<T>();
  out.resize(coeffs.rows(), coeffs.cols());
  for (Eigen::Index s = 0; s < coeffs.rows(); s += 4) out.middleRows(s, 4).noalias() = c * coeffs.middleRows(s, 4);
}

template Eigen::Matrix<float, 4, 4> cubic_basis_matrix<float>(CubicBasis);
template Eigen::Matrix<double, 4, 4> cubic_basis_matrix<double>(CubicBasis);
template void convert_cubic_basis<float>(const Eigen::Ref<const CurveRows<float>>&, CubicBasis, CubicBasis,
                                         CurveRows<float>&);
template void convert_cubic_basis<double>(const Eigen::Ref<const CurveRows<double>>&, CubicBasis, CubicBasis,
                                          CurveRows<double>&);

}  // namespace marionette
