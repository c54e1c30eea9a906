#include "marionette/math/quaternion.h"

#include "marionette/math/rotation_batch.h"

namespace marionette {

template <typename T>
void quat_multiply(const Eigen::Ref<const RotationRows<T>>& a, const Eigen::Ref<const RotationRows<T>>& b,
                   Eigen::Ref<RotationRows<T>> out) {
  zip_rotations<RotationInput::finite, Shape<4>, RotationInput::finite, Shape<4>, Shape<4>>(
      "quat_multiply", "a", a, "b", b, out,
      [](const auto& x, const auto& y) { return quat_multiply(x, y); });
}

template <typename T>
void quat_conjugate(const Eigen::Ref<const RotationRows<T>>& q, Eigen::Ref<RotationRows<T>> out) {
  map_rotations<RotationInput::finite, Shape<4>, Shape<4>>(
      "quat_conjugate", "quaternion", q, out, [](const auto& x) { return quat_conjugate(x); });
}

template <typename T>
void quat_inverse(const Eigen::Ref<const RotationRows<T>>& q, Eigen::Ref<RotationRows<T>> out) {
  map_rotations<RotationInput::nonzero, Shape<4>, Shape<4>>(
      "quat_inverse", "quaternion", q, out, [](const auto& x) { return quat_inverse(x); });
}

template <typename T>
void quat_normalize(const Eigen::Ref<const RotationRows<T>>& q, Eigen::Ref<RotationRows<T>> out) {
  map_rotations<RotationInput::nonzero, Shape<4>, Shape<4>>(
      "quat_normalize", "quaternion", q, out, [](const auto& x) { return quat_normalize(x); });
}

template <typename T>
void quat_rotate(const Eigen::Ref<const RotationRows<T>>& q, const Eigen::Ref<const RotationRows<T>>& v,
                 Eigen::Ref<RotationRows<T>> out) {
  zip_rotations<RotationInput::unit_quat, Shape<4>, RotationInput::finite, Shape<3>, Shape<3>>(
      "quat_rotate", "quaternion", q, "vector", v, out,
      [](const auto& x, const auto& y) { return quat_rotate(x, y); });
}

#define MARIONETTE_UNARY(name, T) \
  template void name<T>(const Eigen::Ref<const RotationRows<T>>&, Eigen::Ref<RotationRows<T>>);
#define MARIONETTE_BINARY(name, T)                                                       \
  template void name<T>(const Eigen::Ref<const RotationRows<T>>&,                        \
                        const Eigen::Ref<const RotationRows<T>>&, Eigen::Ref<RotationRows<T>>);
#define MARIONETTE_INSTANTIATE(T)                                                      \
  MARIONETTE_BINARY(quat_multiply, T)                                                  \
  MARIONETTE_UNARY(quat_conjugate, T)                                                  \
  MARIONETTE_UNARY(quat_inverse, T)                                                    \
  MARIONETTE_UNARY(quat_normalize, T)                                                  \
  MARIONETTE_BINARY(quat_rotate, T)
MARIONETTE_INSTANTIATE(float)
MARIONETTE_INSTANTIATE(double)
#undef MARIONETTE_INSTANTIATE
#undef MARIONETTE_BINARY
#undef MARIONETTE_UNARY

}  // namespace marionette
