#include "marionette/ik/limb_ik.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

#include "ik_detail.h"
#include "marionette/ik/joint_rotation.h"

namespace marionette::ik {

namespace {

// Rb(theta) e_y for the bend axis b (0: X, 2: Z).
template <typename T>
Vec3<T> bent_y(int axis, T theta) {
  const T c = std::cos(theta), s = std::sin(theta);
  return axis == 0 ? Vec3<T>(0, c, s) : Vec3<T>(-s, c, 0);
}

// +1 or -1 for the side of the straight line an angle (relative to straight) bends to; 0 for straight or folded.
template <typename T>
int side(T relative) {
  const T x = std::remainder(relative, 2 * pi_v<T>);
  const T margin = std::sqrt(std::numeric_limits<T>::epsilon());
  if (std::abs(x) <= margin || std::abs(x) >= pi_v<T> - margin) return 0;
  return x > 0 ? 1 : -1;
}

// v without its component along the unit u, normalised; false when too short to have a direction.
template <typename T>
bool perpendicular(const Vec3<T>& v, const Vec3<T>& u, T tiny, Vec3<T>& out) {
  const Vec3<T> p = v - u * u.dot(v);
  const T n = p.norm();
  if (!(n > tiny * std::max(T(1), v.norm()))) return false;
  out = p / n;
  return true;
}

// Any unit vector normal to the unit u: the coordinate axis least aligned with u, made perpendicular.
template <typename T>
Vec3<T> any_perpendicular(const Vec3<T>& u) {
  Eigen::Index i;
  u.cwiseAbs().minCoeff(&i);
  const Vec3<T> e = Vec3<T>::Unit(i);
  return (e - u * u.dot(e)).normalized();
}

// The orthonormal frame (x, y, x cross y) with x and y unit and perpendicular.
template <typename T>
Mat3<T> frame(const Vec3<T>& x, const Vec3<T>& y) {
  Mat3<T> F;
  F << x, y, x.cross(y);
  return F;
}

}  // namespace

template <typename T>
SolveResult<T> limb_ik(const Chain<T>& chain, const Vec3<T>& target, const std::optional<Vec3<T>>& pole,
                       const Eigen::Ref<const Vector<T>>& angles0, const LimbOptions<T>& options) {
  validate_chain(chain);
  if (chain.bones() != 2)
    throw invalid_input("limb_ik: needs a chain of exactly 2 bones, got " + std::to_string(chain.bones()));
  detail::require_point(target, "limb_ik: target");
  if (pole) detail::require_point(*pole, "limb_ik: pole");
  require(options.bend_axis == 0 || options.bend_axis == 2, "limb_ik: bend_axis must be 0 (X) or 2 (Z)");
  require(std::isfinite(options.pole_angle), "limb_ik: pole_angle must be finite");
  require(options.tolerance >= T(0), "limb_ik: tolerance must be >= 0");
  const Vector<T> start = detail::start_angles(chain, angles0);
  const T L = reach(chain), tiny = 64 * std::numeric_limits<T>::epsilon();
  const int b = options.bend_axis;

  // The limb in bone 0's frame: the middle joint a, the hinge axis h, the lower bone c(theta).
  const Vec3<T> a = Vec3<T>(0, chain.length(0), 0) + chain.rest_offset[1];
  require(a.norm() > tiny * L, "limb_ik: the middle joint coincides with the root");
  const Mat3<T>& Q = chain.rest_rotation[1];
  const T l = chain.length(1);
  const Vec3<T> g = Q.transpose() * a, h = Q.col(b);
  // a . c(theta) = l rho cos(theta - phi)
  const T gy = g(1), gt = b == 0 ? g(2) : -g(0);
  const T rho = std::hypot(gy, gt), phi = std::atan2(gt, gy);

  // Law of cosines for the bend.
  const Vec3<T> root = chain.rest_offset[0];
  const T D = (target - root).norm();
  const T theta0 = start(3 + b);
  int sigma = side(theta0 - phi);
  if (!sigma) sigma = side(-phi);
  if (!sigma) sigma = 1;
  T theta = theta0;
  if (rho > tiny * L) {
    const T kappa = (D * D - a.squaredNorm() - l * l) / (2 * l * rho);
    theta = phi + sigma * std::acos(std::clamp(kappa, T(-1), T(1)));
    theta += 2 * pi_v<T> * std::round((theta0 - theta) / (2 * pi_v<T>));  // continuous with the start
  }
  const Vec3<T> c = Q * bent_y(b, theta) * l, d = a + c;

  // The bend plane's normal in bone 0's frame, n_l = a x c / |a x c| (= sigma h for a planar
  // limb), and the unit root-to-end direction u_l (a's own when the end is at the root).
  const Vec3<T> a_hat = a.normalized();
  const bool end_at_root = !(d.norm() > tiny * L);
  const Vec3<T> u_l = end_at_root ? a_hat : Vec3<T>(d.normalized());
  Vec3<T> n_l = a.cross(c);
  if (n_l.norm() > tiny * a.norm() * l) n_l.normalize();
  else if (!perpendicular<T>(sigma * h, u_l, tiny, n_l)) n_l = any_perpendicular(u_l);

  // The chain-space directions: u toward the target, w toward the pole, n = w x u.
  const Mat3<T>& W0 = chain.rest_rotation[0];
  const Mat3<T> F_start = W0 * joint_rotation(start.template head<3>());
  const Vec3<T> u = D > tiny * L ? Vec3<T>((target - root) / D) : Vec3<T>(F_start * u_l);
  Vec3<T> w;
  if (!(pole && perpendicular<T>(*pole - root, u, tiny, w)) &&
      !perpendicular<T>(F_start * u_l.cross(n_l), u, tiny, w))
    w = any_perpendicular(u);
  w = Eigen::AngleAxis<T>(options.pole_angle, u) * w;
  const Vec3<T> n = w.cross(u);

  // Bone 0's posed frame F0 maps (u_l, n_l) onto (u, n); u_l x n_l, the middle joint's
  // side of the root-to-end line, goes to u x n = w, the pole's side.
  const Mat3<T> F0 = frame<T>(u, n) * frame<T>(u_l, n_l).transpose();
  Vector<T> angles = Vector<T>::Zero(6);
  angles.template head<3>() = joint_angles(Mat3<T>(W0.transpose() * F0), start.template head<3>());
  angles(3 + b) = theta;
  for (Eigen::Index k = 0; k < 6; ++k)
    angles(k) = chain.locked(k) ? start(k) : detail::clamp_dof(chain, k, angles(k));
  Pose<T> pose;
  return detail::finish(chain, angles, target, options.tolerance, 1, pose);
}

template SolveResult<float> limb_ik<float>(const Chain<float>&, const Vec3<float>&, const std::optional<Vec3<float>>&,
                                           const Eigen::Ref<const Vector<float>>&, const LimbOptions<float>&);
template SolveResult<double> limb_ik<double>(const Chain<double>&, const Vec3<double>&,
                                             const std::optional<Vec3<double>>&,
                                             const Eigen::Ref<const Vector<double>>&, const LimbOptions<double>&);

}  // namespace marionette::ik
