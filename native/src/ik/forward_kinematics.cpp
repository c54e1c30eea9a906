#include "marionette/ik/forward_kinematics.h"

#include <cmath>

#include "ik_detail.h"
#include "marionette/ik/joint_rotation.h"
#include "marionette/math/rotation_checks.h"

namespace marionette::ik {

namespace detail {

template <typename T>
void pose_chain(const Chain<T>& chain, const Eigen::Ref<const Vector<T>>& angles, Pose<T>& pose) {
  const Eigen::Index n = chain.bones();
  if (pose.joints.cols() != n + 1) {
    pose.joints.resize(3, n + 1);
    pose.axes.resize(3, 3 * n);
    pose.frames.resize(n);
  }
  Mat3<T> tail_rotation = Mat3<T>::Identity();
  Vec3<T> tail = Vec3<T>::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto a = angles.template segment<3>(3 * i);
    const Mat3<T> before = tail_rotation * chain.rest_rotation[i];  // the frame the joint turns in
    pose.joints.col(i) = tail + tail_rotation * chain.rest_offset[i];
    pose.frames[i] = before * joint_rotation(a);
    // R = Rx Rz Ry: x turns about the frame's X, z about Rx's Z, y about the posed Y.
    pose.axes.col(3 * i) = before.col(0);
    pose.axes.col(3 * i + 1) = pose.frames[i].col(1);
    pose.axes.col(3 * i + 2) = before * Vec3<T>(0, -std::sin(a(0)), std::cos(a(0)));
    tail_rotation = pose.frames[i];
    tail = pose.joints.col(i) + tail_rotation.col(1) * chain.length(i);
  }
  pose.joints.col(n) = tail;
}

template <typename T>
void require_angles(const Chain<T>& chain, const Eigen::Ref<const Vector<T>>& angles, const char* what) {
  if (angles.size() != chain.dofs())
    throw invalid_input(std::string(what) + ": expected " + std::to_string(chain.dofs()) +
                        " angles (3 per bone), got " + std::to_string(angles.size()));
  if (!angles.allFinite()) throw invalid_input(std::string(what) + " contains NaN or infinite values");
}

template <typename T>
Vector<T> start_angles(const Chain<T>& chain, const Eigen::Ref<const Vector<T>>& angles0) {
  if (angles0.size() == 0) return Vector<T>::Zero(chain.dofs());
  require_angles(chain, angles0, "ik: angles0");
  Vector<T> angles = angles0;
  for (Eigen::Index k = 0; k < angles.size(); ++k) angles(k) = clamp_dof(chain, k, angles(k));
  return angles;
}

template <typename T>
SolveResult<T> finish(const Chain<T>& chain, const Vector<T>& angles, const Vec3<T>& target, T tolerance,
                      int iterations, Pose<T>& pose) {
  pose_chain<T>(chain, angles, pose);
  SolveResult<T> result;
  result.angles = angles;
  result.rotations.resize(chain.bones(), 4);
  joint_quaternions<T>(angles, result.rotations);
  result.error = (pose.end() - target).norm();
  result.iterations = iterations;
  result.converged = result.error <= tolerance;
  return result;
}

}  // namespace detail

template <typename T>
void forward_kinematics(const Chain<T>& chain, const Eigen::Ref<const Vector<T>>& angles, Pose<T>& pose) {
  validate_chain(chain);
  detail::require_angles(chain, angles, "forward_kinematics: angles");
  detail::pose_chain(chain, angles, pose);
}

template <typename T>
void forward_kinematics(const Chain<T>& chain, const Eigen::Ref<const Vector<T>>& angles,
                        Eigen::Ref<Points<T>> positions) {
  require_batch_shape("forward_kinematics: positions", positions.rows(), positions.cols(), chain.bones() + 1, 3);
  Pose<T> pose;
  forward_kinematics(chain, angles, pose);
  positions = pose.joints.transpose();
}

#define MARIONETTE_INSTANTIATE(T)                                                                     \
  template void forward_kinematics<T>(const Chain<T>&, const Eigen::Ref<const Vector<T>>&, Pose<T>&);  \
  template void forward_kinematics<T>(const Chain<T>&, const Eigen::Ref<const Vector<T>>&,             \
                                      Eigen::Ref<Points<T>>);                                          \
  template void detail::pose_chain<T>(const Chain<T>&, const Eigen::Ref<const Vector<T>>&, Pose<T>&);  \
  template void detail::require_angles<T>(const Chain<T>&, const Eigen::Ref<const Vector<T>>&, const char*); \
  template Vector<T> detail::start_angles<T>(const Chain<T>&, const Eigen::Ref<const Vector<T>>&);     \
  template SolveResult<T> detail::finish<T>(const Chain<T>&, const Vector<T>&, const Vec3<T>&, T, int, \
                                            Pose<T>&);
MARIONETTE_INSTANTIATE(float)
MARIONETTE_INSTANTIATE(double)
#undef MARIONETTE_INSTANTIATE

}  // namespace marionette::ik
