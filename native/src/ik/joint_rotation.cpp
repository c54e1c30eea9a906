#include "marionette/ik/joint_rotation.h"

#include "marionette/error.h"

namespace marionette::ik {

template <typename T>
void joint_quaternions(const Eigen::Ref<const Vector<T>>& angles,
                       Eigen::Ref<Eigen::Matrix<T, Eigen::Dynamic, 4, Eigen::RowMajor>> rotations) {
  require(angles.size() == 3 * rotations.rows(),
          "joint_quaternions: " + std::to_string(angles.size()) + " angles for " +
              std::to_string(rotations.rows()) + " joints (3 per joint)");
  for (Eigen::Index i = 0; i < rotations.rows(); ++i)
    rotations.row(i) = joint_quaternion(angles.template segment<3>(3 * i)).transpose();
}

template void joint_quaternions<float>(const Eigen::Ref<const Vector<float>>&,
                                       Eigen::Ref<Eigen::Matrix<float, Eigen::Dynamic, 4, Eigen::RowMajor>>);
template void joint_quaternions<double>(const Eigen::Ref<const Vector<double>>&,
                                        Eigen::Ref<Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>>);

}  // namespace marionette::ik
