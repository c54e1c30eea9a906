#include "marionette/deform/skin_matrices.h"

#include <string>

#include "marionette/error.h"
#include "skin_kernel.h"

namespace marionette {

void skin_matrices(const Eigen::Ref<const SkinTransforms>& H, const Eigen::Ref<const SkinTransforms>& B_inv,
                   Eigen::Ref<SkinTransforms> M) {
  require(H.rows() == B_inv.rows() && M.rows() == H.rows(),
          "skin_matrices: H, B_inv and M have " + std::to_string(H.rows()) + ", " + std::to_string(B_inv.rows()) +
              " and " + std::to_string(M.rows()) + " rows");
  skin_detail::require_affine(H, "skin_matrices: H");
  skin_detail::require_affine(B_inv, "skin_matrices: B_inv");
  using Mat4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;
  for (Eigen::Index b = 0; b < H.rows(); ++b) {
    const Mat4 product = Eigen::Map<const Mat4>(H.row(b).data()) * Eigen::Map<const Mat4>(B_inv.row(b).data());
    Eigen::Map<Mat4>(M.row(b).data()) = product;  // after the product: M may alias H or B_inv
  }
}

}  // namespace marionette
