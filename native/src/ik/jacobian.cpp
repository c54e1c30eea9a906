#include "marionette/ik/jacobian.h"

#include <Eigen/Geometry>

#include "marionette/math/rotation_checks.h"

namespace marionette::ik {

template <typename T>
void jacobian(const Chain<T>& chain, const Eigen::Ref<const Vector<T>>& angles, bool orientation,
              Eigen::Ref<Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>> J) {
  require_batch_shape("jacobian: J", J.rows(), J.cols(), orientation ? 6 : 3, chain.dofs());
  Pose<T> pose;
  forward_kinematics(chain, angles, pose);
  jacobian(pose, orientation, J);
}

template void jacobian<float>(const Chain<float>&, const Eigen::Ref<const Vector<float>>&, bool,
                              Eigen::Ref<Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>>);
template void jacobian<double>(const Chain<double>&, const Eigen::Ref<const Vector<double>>&, bool,
                               Eigen::Ref<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>>);

}  // namespace marionette::ik
