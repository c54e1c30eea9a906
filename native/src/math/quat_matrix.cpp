#include "marionette/math/quat_matrix.h"

#include "marionette/math/rotation_batch.h"

namespace marionette {

template <typename T>
void quat_to_matrix(const Eigen::Ref<const RotationRows<T>>& q, Eigen::Ref<RotationRows<T>> R) {
  map_rotations<RotationInput::unit_quat, Shape<4>, Shape<3, 3>>(
      "quat_to_matrix", "quaternion", q, R, [](const auto& x) { return quat_to_matrix(x); });
}

template <typename T>
void matrix_to_quat(const Eigen::Ref<const RotationRows<T>>& R, Eigen::Ref<RotationRows<T>> q) {
  map_rotations<RotationInput::rotation, Shape<3, 3>, Shape<4>>(
      "matrix_to_quat", "matrix", R, q, [](const auto& x) { return matrix_to_quat(x); });
}

#define MARIONETTE_INSTANTIATE(T)                                                                 \
  template void quat_to_matrix<T>(const Eigen::Ref<const RotationRows<T>>&, Eigen::Ref<RotationRows<T>>); \
  template void matrix_to_quat<T>(const Eigen::Ref<const RotationRows<T>>&, Eigen::Ref<RotationRows<T>>);
MARIONETTE_INSTANTIATE(float)
MARIONETTE_INSTANTIATE(double)
#undef MARIONETTE_INSTANTIATE

}  // namespace marionette
