#include "marionette/math/bilinear_patch.h"

#include <string>

#include "marionette/error.h"
#include "marionette/math/bezier_patch.h"

namespace marionette {

template <typename T>
using Points = Eigen::Matrix<T, Eigen::Dynamic, 3, Eigen::RowMajor>;
template <typename T>
using Params = Eigen::Matrix<T, Eigen::Dynamic, 2, Eigen::RowMajor>;

template <typename T>
void bilinear_patch(const Eigen::Ref<const Points<T>>& corners, const Eigen::Ref<const Params<T>>& UV,
                    Eigen::Ref<Points<T>> P) {
  require(corners.rows() == 4, "bilinear_patch: needs 4 corners, got " + std::to_string(corners.rows()));
  bezier_patch<T>(corners, 1, 1, UV, P);
}

template <typename T>
void bilinear_patch(const Eigen::Ref<const Points<T>>& corners, const Eigen::Ref<const Params<T>>& UV,
                    Eigen::Ref<Points<T>> P, Eigen::Ref<Points<T>> Du, Eigen::Ref<Points<T>> Dv,
                    Eigen::Ref<Points<T>> Duv, Eigen::Ref<Points<T>> N) {
  require(corners.rows() == 4, "bilinear_patch: needs 4 corners, got " + std::to_string(corners.rows()));
  bezier_patch<T>(corners, 1, 1, UV, P, Du, Dv, Duv, N);
}

#define MARIONETTE_INSTANTIATE(T)                                                                    \
  template void bilinear_patch<T>(const Eigen::Ref<const Points<T>>&, const Eigen::Ref<const Params<T>>&, \
                                  Eigen::Ref<Points<T>>);                                            \
  template void bilinear_patch<T>(const Eigen::Ref<const Points<T>>&, const Eigen::Ref<const Params<T>>&, \
                                  Eigen::Ref<Points<T>>, Eigen::Ref<Points<T>>, Eigen::Ref<Points<T>>,  \
                                  Eigen::Ref<Points<T>>, Eigen::Ref<Points<T>>);
MARIONETTE_INSTANTIATE(float)
MARIONETTE_INSTANTIATE(double)
#undef MARIONETTE_INSTANTIATE

}  // namespace marionette
