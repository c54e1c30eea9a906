#include "marionette/math/axis_angle_matrix.h"

#include "marionette/math/rotation_batch.h"

namespace marionette {

template <typename T>
void axis_angle_to_matrix(const Eigen::Ref<const RotationRows<T>>& axis,
                          const Eigen::Ref<const RotationRows<T>>& angle, Eigen::Ref<RotationRows<T>> R) {
  zip_rotations<RotationInput::axis, Shape<3>, RotationInput::finite, Shape<1>, Shape<3, 3>>(
      "axis_angle_to_matrix", "axis", axis, "angle", angle, R,
      [](const auto& k, const auto& theta) { return axis_angle_to_matrix(k.normalized(), theta(0)); });
}

template <typename T>
void matrix_to_axis_angle(const Eigen::Ref<const RotationRows<T>>& R, Eigen::Ref<RotationRows<T>> axis,
                          Eigen::Ref<RotationRows<T>> angle) {
  map_rotations<RotationInput::rotation, Shape<3, 3>, Shape<3>, Shape<1>>(
      "matrix_to_axis_angle", "matrix", R, axis, angle, [](const auto& Rn, auto axis_n, auto angle_n) {
        const AxisAngle<T> r = matrix_to_axis_angle(Rn);
        axis_n = r.axis;
        angle_n(0) = r.angle;
      });
}

#define MARIONETTE_INSTANTIATE(T)                                                                   \
  template void axis_angle_to_matrix<T>(const Eigen::Ref<const RotationRows<T>>&,                    \
                                        const Eigen::Ref<const RotationRows<T>>&,                    \
                                        Eigen::Ref<RotationRows<T>>);                                \
  template void matrix_to_axis_angle<T>(const Eigen::Ref<const RotationRows<T>>&,                    \
                                        Eigen::Ref<RotationRows<T>>, Eigen::Ref<RotationRows<T>>);
MARIONETTE_INSTANTIATE(float)
MARIONETTE_INSTANTIATE(double)
#undef MARIONETTE_INSTANTIATE

}  // namespace marionette
