#include "marionette/math/euler_matrix.h"

#include "marionette/math/rotation_batch.h"

namespace marionette {

template <typename T>
void euler_to_matrix(const Eigen::Ref<const RotationRows<T>>& angles, EulerOrder order,
                     Eigen::Ref<RotationRows<T>> R) {
  map_rotations<RotationInput::finite, Shape<3>, Shape<3, 3>>(
      "euler_to_matrix", "angles", angles, R,
      [order](const auto& e) { return euler_to_matrix(e, order); });
}

template <typename T>
void matrix_to_euler(const Eigen::Ref<const RotationRows<T>>& R, EulerOrder order,
                     EulerSolution solution, Eigen::Ref<RotationRows<T>> angles) {
  using Matrix = Shape<3, 3>;
  constexpr auto rotation = RotationInput::rotation;
  switch (solution) {
    case EulerSolution::first:
      return map_rotations<rotation, Matrix, Shape<3>>(
          "matrix_to_euler", "matrix", R, angles,
          [order](const auto& Rn) { return matrix_to_euler(Rn, order); });
    case EulerSolution::second:
      return map_rotations<rotation, Matrix, Shape<3>>(
          "matrix_to_euler", "matrix", R, angles,
          [order](const auto& Rn) { return other_euler_solution(matrix_to_euler(Rn, order), order); });
    case EulerSolution::both:
      return map_rotations<rotation, Matrix, Shape<6>>(
          "matrix_to_euler", "matrix", R, angles, [order](const auto& Rn) {
            Eigen::Matrix<T, 6, 1> both;
            both.template head<3>() = matrix_to_euler(Rn, order);
            both.template tail<3>() = other_euler_solution(both.template head<3>(), order);
            return both;
          });
  }
}

template <typename T>
void matrix_to_euler_compatible(const Eigen::Ref<const RotationRows<T>>& R, EulerOrder order,
                                const Eigen::Ref<const RotationRows<T>>& previous, bool sequential,
                                Eigen::Ref<RotationRows<T>> angles) {
  const char* name = "matrix_to_euler_compatible";
  const auto compatible = [order](const auto& Rn, const auto& p) {
    return matrix_to_euler_compatible(Rn, order, p);
  };
  if (!sequential)
    return zip_rotations<RotationInput::rotation, Shape<3, 3>, RotationInput::finite, Shape<3>,
                         Shape<3>>(name, "matrix", R, "previous", previous, angles, compatible);
  // Each item follows the one before it, so this one runs serially.
  require_batch_shape("matrix_to_euler_compatible: R", R.rows(), R.cols(), -1, 9);
  require_batch_shape("matrix_to_euler_compatible: output", angles.rows(), angles.cols(), R.rows(), 3);
  require_batch_shape("matrix_to_euler_compatible: sequential previous", previous.rows(),
                      previous.cols(), 1, 3);
  Vec3<T> p = item<3>(previous, 0);
  if (!valid_input<RotationInput::finite>(p)) reject_input<RotationInput::finite>("previous", 0, p);
  for (std::ptrdiff_t n = 0; n < R.rows(); ++n) {
    const auto Rn = item<3, 3>(R, n);
    if (!valid_input<RotationInput::rotation>(Rn)) reject_input<RotationInput::rotation>("matrix", n, Rn);
    p = compatible(Rn, p);
    item<3>(angles, n) = p;
  }
}

#define MARIONETTE_INSTANTIATE(T)                                                                  \
  template void euler_to_matrix<T>(const Eigen::Ref<const RotationRows<T>>&, EulerOrder,           \
                                   Eigen::Ref<RotationRows<T>>);                                   \
  template void matrix_to_euler<T>(const Eigen::Ref<const RotationRows<T>>&, EulerOrder,           \
                                   EulerSolution, Eigen::Ref<RotationRows<T>>);                    \
  template void matrix_to_euler_compatible<T>(const Eigen::Ref<const RotationRows<T>>&, EulerOrder, \
                                              const Eigen::Ref<const RotationRows<T>>&, bool,       \
                                              Eigen::Ref<RotationRows<T>>);
MARIONETTE_INSTANTIATE(float)
MARIONETTE_INSTANTIATE(double)
#undef MARIONETTE_INSTANTIATE

}  // namespace marionette
