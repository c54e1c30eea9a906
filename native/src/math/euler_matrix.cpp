#include "marionette/math/euler_matrix.h"

#include "marionette/math/rotation_batch.h"
#include "marionette/math/rotation_trig.h"

namespace marionette {

// GCC cannot see that each chunk's gather fills the scratch entries its finish reads.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace {

// Per-chunk buffers of the vectorised trigonometry: three angles per item.
struct TrigScratch {
  double a[3 * rotation_chunk], b[3 * rotation_chunk], c[3 * rotation_chunk];
};

// store(n, e) for the first Euler solution e of every R[n]: the atan2 arguments
// are gathered per chunk and solved vectorised.
template <typename T, typename Store>
void first_euler_solutions(const char* name, const Eigen::Ref<const RotationRows<T>>& R, EulerOrder order,
                           Store&& store) {
  for_each_valid_chunk<RotationInput::rotation, Shape<3, 3>, TrigScratch>(
      name, "matrix", R,
      [order](TrigScratch& w, std::ptrdiff_t t, const auto& Rn) {
        const auto args = euler_atan2_arguments(Rn, order);
        for (int r = 0; r < 3; ++r) {
          w.a[3 * t + r] = double(args(r, 0));
          w.b[3 * t + r] = double(args(r, 1));
        }
      },
      [&](TrigScratch& w, std::ptrdiff_t n0, std::ptrdiff_t m) {
        atan2_block(w.a, w.b, w.c, 3 * m);
        for (std::ptrdiff_t t = 0; t < m; ++t)
          store(n0 + t, euler_from_atan2(T(w.c[3 * t]), T(w.c[3 * t + 1]), T(w.c[3 * t + 2]), order));
      });
}

}  // namespace

template <typename T>
void euler_to_matrix(const Eigen::Ref<const RotationRows<T>>& angles, EulerOrder order,
                     Eigen::Ref<RotationRows<T>> R) {
  require_output_shape("euler_to_matrix", R.rows(), R.cols(), angles.rows(), 9);
  for_each_valid_chunk<RotationInput::finite, Shape<3>, TrigScratch>(
      "euler_to_matrix", "angles", angles,
      [](TrigScratch& w, std::ptrdiff_t t, const auto& e) {
        for (int m = 0; m < 3; ++m) w.a[3 * t + m] = double(e(m));
      },
      [&](TrigScratch& w, std::ptrdiff_t n0, std::ptrdiff_t m) {
        sincos_block(w.a, w.b, w.c, 3 * m);
        for (std::ptrdiff_t t = 0; t < m; ++t)
          item<3, 3>(R, n0 + t) = euler_matrix_from_sincos<T>(Eigen::Map<const Vec3<double>>(w.c + 3 * t).cast<T>(),
                                                              Eigen::Map<const Vec3<double>>(w.b + 3 * t).cast<T>(), order);
      });
}

template <typename T>
void matrix_to_euler(const Eigen::Ref<const RotationRows<T>>& R, EulerOrder order,
                     EulerSolution solution, Eigen::Ref<RotationRows<T>> angles) {
  const char* name = "matrix_to_euler";
  require_output_shape(name, angles.rows(), angles.cols(), R.rows(), solution == EulerSolution::both ? 6 : 3);
  switch (solution) {
    case EulerSolution::first:
      return first_euler_solutions<T>(name, R, order, [&](std::ptrdiff_t n, const Vec3<T>& e) {
        item<3>(angles, n) = e;
      });
    case EulerSolution::second:
      return first_euler_solutions<T>(name, R, order, [&](std::ptrdiff_t n, const Vec3<T>& e) {
        item<3>(angles, n) = other_euler_solution(e, order);
      });
    case EulerSolution::both:
      return first_euler_solutions<T>(name, R, order, [&](std::ptrdiff_t n, const Vec3<T>& e) {
        auto both = item<6>(angles, n);
        both.template head<3>() = e;
        both.template tail<3>() = other_euler_solution(e, order);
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
