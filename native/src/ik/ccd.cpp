#include "marionette/ik/ccd.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

#include "ik_detail.h"
#include "marionette/ik/joint_rotation.h"

namespace marionette::ik {

namespace {

// v turned by `angle` about the unit axis a (Rodrigues).
template <typename T>
Vec3<T> rotated(const Vec3<T>& v, const Vec3<T>& a, T angle) {
  const T c = std::cos(angle), s = std::sin(angle);
  return v * c + a.cross(v) * s + a * (a.dot(v) * (T(1) - c));
}

template <typename T>
bool takes_ball_step(const Chain<T>& chain, Eigen::Index bone) {
  for (Eigen::Index k = 3 * bone; k < 3 * bone + 3; ++k)
    if (chain.locked(k) || chain.limited(k) || chain.stiffness(k) > T(0)) return false;
  return true;
}

template <typename T>
struct Sweep {
  const Chain<T>& chain;
  const CcdOptions<T>& options;
  const Vec3<T>& target;
  const Pose<T>& pose;  // posed at the start of the sweep
  Vector<T>& angles;
  Vec3<T> end;
  T tiny;  // lengths below this count as zero

  // The ball step of bone i; true when it moved.
  bool ball(Eigen::Index i) {
    const Vec3<T> p = pose.joints.col(i), u = end - p, v = target - p;
    const Vec3<T> w = u.cross(v);
    const T s = w.norm();
    if (u.norm() <= tiny || v.norm() <= tiny || s <= T(0)) return false;
    const T angle = std::min(std::atan2(s, u.dot(v)), options.max_angle);
    if (angle < options.min_angle) return false;
    // The chain-space rotation D about w, as a rotation of the bone's own frame:
    // R' = R F^T D F with F the posed frame.
    const Vec3<T> axis = w / s;
    const Vec3<T> local = pose.frames[i].transpose() * axis;
    const auto a = angles.template segment<3>(3 * i);
    const Mat3<T> R = joint_rotation(a) * Eigen::AngleAxis<T>(angle, local).toRotationMatrix();
    const Vec3<T> next = joint_angles(R, Vec3<T>(a));
    angles.template segment<3>(3 * i) = next;
    end = p + rotated(u, axis, angle);
    return true;
  }

  // The angle within DOF k's limits nearest to `goal` on the circle. The distance to the
  // target grows with the angular distance from the unconstrained optimum, so this is the
  // constrained optimum: a hinge limited to [-2.8, 0.5] goes to -2.8 for a goal of 3.0,
  // not to 0.5 (clamping goal would stop at 0.5, a local minimum).
  T nearest_allowed(Eigen::Index k, T goal) const {
    if (chain.locked(k) || !chain.limited(k)) return goal;
    const T turn = 2 * pi_v<T>, lo = chain.min(k), hi = chain.max(k);
    const T base = std::round(((lo + hi) / 2 - goal) / turn);
    T best = std::clamp(goal, lo, hi), best_distance = std::abs(std::remainder(best - goal, turn));
    for (T m : {base - 1, base, base + 1}) {
      const T candidate = std::clamp(goal + m * turn, lo, hi);
      const T distance = std::abs(std::remainder(candidate - goal, turn));
      if (distance < best_distance) best = candidate, best_distance = distance;
    }
    return best;
  }

  // The hinge step of DOF k; true when it moved.
  bool hinge(Eigen::Index k) {
    const Vec3<T> p = pose.joints.col(k / 3), a = pose.axes.col(k), u = end - p, v = target - p;
    const Vec3<T> up = u - a * a.dot(u), vp = v - a * a.dot(v);
    if (up.norm() <= tiny || vp.norm() <= tiny) return false;  // the end or the target on the axis
    const T goal = nearest_allowed(k, angles(k) + std::atan2(a.dot(up.cross(vp)), up.dot(vp)));
    const T angle = std::clamp((goal - angles(k)) * (T(1) - chain.stiffness(k)), -options.max_angle,
                               options.max_angle);
    const T next = detail::clamp_dof(chain, k, angles(k) + angle);
    const T turn = next - angles(k);
    if (std::abs(turn) < options.min_angle || turn == T(0)) return false;
    angles(k) = next;
    end = p + rotated(u, a, turn);
    return true;
  }
};

}  // namespace

template <typename T>
SolveResult<T> ccd(const Chain<T>& chain, const Vec3<T>& target, const Eigen::Ref<const Vector<T>>& angles0,
                   const CcdOptions<T>& options) {
  validate_chain(chain);
  detail::require_point(target, "ccd: target");
  require(options.max_iterations >= 0, "ccd: max_iterations must be >= 0");
  require(options.tolerance >= T(0), "ccd: tolerance must be >= 0");
  require(options.max_angle > T(0), "ccd: max_angle must be > 0");
  require(options.min_angle >= T(0), "ccd: min_angle must be >= 0");
  Vector<T> angles = detail::start_angles(chain, angles0);
  const T tiny = std::numeric_limits<T>::epsilon() * reach(chain);
  static const int dof_order[3] = {1, 2, 0};  // y, z, x: see ccd.h

  Pose<T> pose;
  int iterations = 0;
  for (; iterations < options.max_iterations; ++iterations) {
    detail::pose_chain<T>(chain, angles, pose);
    Sweep<T> sweep{chain, options, target, pose, angles, pose.end(), tiny};
    if ((sweep.end - target).norm() <= options.tolerance) break;
    bool moved = false;
    for (Eigen::Index i = chain.bones() - 1; i >= 0; --i) {
      if (options.ball_joints && takes_ball_step(chain, i)) {
        moved |= sweep.ball(i);
      } else {
        for (int a : dof_order)
          if (!chain.locked(3 * i + a)) moved |= sweep.hinge(3 * i + a);
      }
      if ((sweep.end - target).norm() <= options.tolerance) break;
    }
    if (!moved) break;
  }
  return detail::finish(chain, angles, target, options.tolerance, iterations, pose);
}

template SolveResult<float> ccd<float>(const Chain<float>&, const Vec3<float>&,
                                       const Eigen::Ref<const Vector<float>>&, const CcdOptions<float>&);
template SolveResult<double> ccd<double>(const Chain<double>&, const Vec3<double>&,
                                         const Eigen::Ref<const Vector<double>>&, const CcdOptions<double>&);

}  // namespace marionette::ik
