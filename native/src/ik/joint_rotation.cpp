#include "marionette/ik/joint_rotation.h"

#include <algorithm>

#include "marionette/error.h"
#include "sincos.h"

namespace marionette::ik {

template <typename T>
void joint_quaternions(const Eigen::Ref<const Vector<T>>& angles,
                       Eigen::Ref<Eigen::Matrix<T, Eigen::Dynamic, 4, Eigen::RowMajor>> rotations) {
  require(angles.size() == 3 * rotations.rows(),
          "joint_quaternions: " + std::to_string(angles.size()) + " angles for " +
              std::to_string(rotations.rows()) + " joints (3 per joint)");
  // joint_quaternion with the half-angle sines and cosines a block at a time.
  constexpr Eigen::Index block = 32;
  T half[3 * block], s[3 * block], c[3 * block];
  for (Eigen::Index i0 = 0; i0 < rotations.rows(); i0 += block) {
    const Eigen::Index m = 3 * std::min(block, rotations.rows() - i0);
    for (Eigen::Index k = 0; k < m; ++k) half[k] = angles(3 * i0 + k) / 2;
    detail::sincos_all(half, s, c, m);
    for (Eigen::Index b = 0; 3 * b < m; ++b)
      rotations.row(i0 + b) = joint_quaternion_of_halves(c[3 * b], s[3 * b], c[3 * b + 1], s[3 * b + 1], c[3 * b + 2],
                                                         s[3 * b + 2]).transpose();
  }
}

template void joint_quaternions<float>(const Eigen::Ref<const Vector<float>>&,
                                       Eigen::Ref<Eigen::Matrix<float, Eigen::Dynamic, 4, Eigen::RowMajor>>);
template void joint_quaternions<double>(const Eigen::Ref<const Vector<double>>&,
                                        Eigen::Ref<Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>>);

}  // namespace marionette::ik
