#include "marionette/ik/straightened.h"

#include <algorithm>
#include <cmath>

#include "ik_detail.h"

namespace marionette::ik {

template <typename T>
Vector<T> straightened(const Chain<T>& chain, const Vec3<T>& target) {
  validate_chain(chain);
  detail::require_point(target, "straightened: target");
  const Eigen::Index n = chain.bones();
  Vector<T> angles = Vector<T>::Zero(chain.dofs());
  Mat3<T> F = Mat3<T>::Identity();  // the parent's tail rotation, then the bone's posed frame
  Vec3<T> tail = Vec3<T>::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vec3<T> head = tail + F * chain.rest_offset[i];
    F = F * chain.rest_rotation[i];
    const Vec3<T> d = F.transpose() * (target - head);
    const T norm = d.norm();
    if (norm > T(0)) {
      const Vec3<T> v = d / norm;
      const T x = std::atan2(v.z(), v.y()), z = -std::asin(std::clamp(v.x(), T(-1), T(1)));
      angles(3 * i) = x;
      angles(3 * i + 2) = z;
      const T cx = std::cos(x), sx = std::sin(x), cz = std::cos(z), sz = std::sin(z);
      // F Rx(x) Rz(z), one plane rotation at a time.
      const Vec3<T> y1 = cx * F.col(1) + sx * F.col(2);
      F.col(2) = cx * F.col(2) - sx * F.col(1);
      F.col(1) = cz * y1 - sz * F.col(0);
      F.col(0) = cz * F.col(0) + sz * y1;
    }
    tail = head + F.col(1) * chain.length(i);
  }
  for (Eigen::Index k = 0; k < angles.size(); ++k)
    if (chain.locked(k)) angles(k) = 0;
  return angles;
}

template Vector<float> straightened<float>(const Chain<float>&, const Vec3<float>&);
template Vector<double> straightened<double>(const Chain<double>&, const Vec3<double>&);

}  // namespace marionette::ik
