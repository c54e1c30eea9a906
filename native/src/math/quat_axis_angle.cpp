#include "marionette/math/quat_axis_angle.h"

#include "marionette/math/rotation_batch.h"

namespace marionette {

template <typename T>
void quat_to_axis_angle(const Eigen::Ref<const RotationRows<T>>& q, Eigen::Ref<RotationRows<T>> axis,
                        Eigen::Ref<RotationRows<T>> angle) {
  map_rotations<RotationInput::unit_quat, Shape<4>, Shape<3>, Shape<1>>(
      "quat_to_axis_angle", "quaternion", q, axis, angle, [](const auto& qn, auto axis_n, auto angle_n) {
        const AxisAngle<T> r = quat_to_axis_angle(qn);
        axis_n = r.axis;
        angle_n(0) = r.angle;
      });
}

template <typename T>
void axis_angle_to_quat(const Eigen::Ref<const RotationRows<T>>& axis,
                        const Eigen::Ref<const RotationRows<T>>& angle, Eigen::Ref<RotationRows<T>> q) {
  zip_rotations<RotationInput::axis, Shape<3>, RotationInput::finite, Shape<1>, Shape<4>>(
      "axis_angle_to_quat", "axis", axis, "angle", angle, q,
      [](const auto& k, const auto& theta) { return axis_angle_to_quat(k.normalized(), theta(0)); });
}

#define MARIONETTE_INSTANTIATE(T)                                                                   \
  template void quat_to_axis_angle<T>(const Eigen::Ref<const RotationRows<T>>&,                      \
                                      Eigen::Ref<RotationRows<T>>, Eigen::Ref<RotationRows<T>>);     \
  template void axis_angle_to_quat<T>(const Eigen::Ref<const RotationRows<T>>&,                      \
                                      const Eigen::Ref<const RotationRows<T>>&,                      \
                                      Eigen::Ref<RotationRows<T>>);
MARIONETTE_INSTANTIATE(float)
MARIONETTE_INSTANTIATE(double)
#undef MARIONETTE_INSTANTIATE

}  // namespace marionette
