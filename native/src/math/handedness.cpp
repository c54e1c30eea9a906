#include "marionette/math/handedness.h"

#include "marionette/math/rotation_batch.h"

namespace marionette {

template <typename T>
void flip_handedness_matrix(const Eigen::Ref<const RotationRows<T>>& A, Eigen::Ref<RotationRows<T>> out) {
  const auto flip = [](const auto& x) { return flip_handedness_matrix(x); };
  if (A.cols() == 16)
    return map_rotations<RotationInput::finite, Shape<4, 4>, Shape<4, 4>>("flip_handedness_matrix",
                                                                          "matrix", A, out, flip);
  map_rotations<RotationInput::finite, Shape<3, 3>, Shape<3, 3>>("flip_handedness_matrix", "matrix", A,
                                                                 out, flip);
}

template <typename T>
void flip_handedness_euler(const Eigen::Ref<const RotationRows<T>>& angles, Eigen::Ref<RotationRows<T>> out) {
  map_rotations<RotationInput::finite, Shape<3>, Shape<3>>(
      "flip_handedness_euler", "angles", angles, out, [](const auto& x) { return flip_handedness_euler(x); });
}

template <typename T>
void flip_handedness_vector(const Eigen::Ref<const RotationRows<T>>& v, Eigen::Ref<RotationRows<T>> out) {
  map_rotations<RotationInput::finite, Shape<3>, Shape<3>>(
      "flip_handedness_vector", "vector", v, out, [](const auto& x) { return flip_handedness_vector(x); });
}

template <typename T>
void flip_handedness_quat(const Eigen::Ref<const RotationRows<T>>& q, Eigen::Ref<RotationRows<T>> out) {
  map_rotations<RotationInput::finite, Shape<4>, Shape<4>>(
      "flip_handedness_quat", "quaternion", q, out, [](const auto& x) { return flip_handedness_quat(x); });
}

#define MARIONETTE_UNARY(name, T) \
  template void name<T>(const Eigen::Ref<const RotationRows<T>>&, Eigen::Ref<RotationRows<T>>);
#define MARIONETTE_INSTANTIATE(T)         \
  MARIONETTE_UNARY(flip_handedness_matrix, T) \
  MARIONETTE_UNARY(flip_handedness_euler, T)  \
  MARIONETTE_UNARY(flip_handedness_vector, T) \
  MARIONETTE_UNARY(flip_handedness_quat, T)
MARIONETTE_INSTANTIATE(float)
MARIONETTE_INSTANTIATE(double)
#undef MARIONETTE_INSTANTIATE
#undef MARIONETTE_UNARY

}  // namespace marionette
