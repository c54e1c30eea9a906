#include "marionette/ik/forward_kinematics.h"

#include <algorithm>
#include <cmath>

#include "ik_detail.h"
#include "marionette/ik/joint_rotation.h"
#include "marionette/math/rotation_checks.h"
#include "sincos.h"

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
  // Sines and cosines a block of bones at a time (on the stack: no allocation).
  constexpr Eigen::Index block = 32;
  T s[3 * block], c[3 * block];
  Mat3<T> F = Mat3<T>::Identity();  // the parent's tail rotation, then this bone's frame
  Vec3<T> tail = Vec3<T>::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index b = i % block;
    if (b == 0) sincos_all(angles.data() + 3 * i, s, c, 3 * std::min(block, n - i));
    const Vec3<T>& offset = chain.rest_offset[i];
    pose.joints.col(i) = offset.isZero(0) ? tail : Vec3<T>(tail + F * offset);  // connected bones: 0
    F = F * chain.rest_rotation[i];  // the frame the joint turns in
    // R = Rx Rz Ry applied to F's columns one plane rotation at a time; x turns about
    // F's X, z about (F Rx)'s Z, y about the posed Y.
    const T cx = c[3 * b], sx = s[3 * b], cy = c[3 * b + 1], sy = s[3 * b + 1], cz = c[3 * b + 2], sz = s[3 * b + 2];
    pose.axes.col(3 * i) = F.col(0);
    const Vec3<T> y1 = cx * F.col(1) + sx * F.col(2), z1 = cx * F.col(2) - sx * F.col(1);
    pose.axes.col(3 * i + 2) = z1;
    const Vec3<T> x2 = cz * F.col(0) + sz * y1;
    F.col(1) = cz * y1 - sz * F.col(0);
    F.col(0) = cy * x2 - sy * z1;
    F.col(2) = sy * x2 + cy * z1;
    pose.axes.col(3 * i + 1) = F.col(1);
    pose.frames[i] = F;
    tail = pose.joints.col(i) + F.col(1) * chain.length(i);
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
                      int iterations, Pose<T>& pose, bool posed) {
  if (!posed) pose_chain<T>(chain, angles, pose);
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
                        Eigen::Ref<Rows3<T>> positions) {
  require_batch_shape("forward_kinematics: positions", positions.rows(), positions.cols(), chain.bones() + 1, 3);
  Pose<T> pose;
  forward_kinematics(chain, angles, pose);
  positions = pose.joints.transpose();
}

#define MARIONETTE_INSTANTIATE(T)                                                                     \
  template void forward_kinematics<T>(const Chain<T>&, const Eigen::Ref<const Vector<T>>&, Pose<T>&);  \
  template void forward_kinematics<T>(const Chain<T>&, const Eigen::Ref<const Vector<T>>&,             \
                                      Eigen::Ref<Rows3<T>>);                                          \
  template void detail::pose_chain<T>(const Chain<T>&, const Eigen::Ref<const Vector<T>>&, Pose<T>&);  \
  template void detail::require_angles<T>(const Chain<T>&, const Eigen::Ref<const Vector<T>>&, const char*); \
  template Vector<T> detail::start_angles<T>(const Chain<T>&, const Eigen::Ref<const Vector<T>>&);     \
  template SolveResult<T> detail::finish<T>(const Chain<T>&, const Vector<T>&, const Vec3<T>&, T, int, \
                                            Pose<T>&, bool);
MARIONETTE_INSTANTIATE(float)
MARIONETTE_INSTANTIATE(double)
#undef MARIONETTE_INSTANTIATE

}  // namespace marionette::ik
