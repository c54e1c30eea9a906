#pragma once
// Jacobian IK (Buss 2004, "Introduction to inverse kinematics with Jacobian
// transpose, pseudoinverse and damped least squares methods"; Buss & Kim 2005,
// "Selectively damped least squares for inverse kinematics").
//
// Each iteration poses the chain, takes the error dx = target - end (clamped to
// max_target_step; with a target rotation also the rotation vector to it, weighted)
// and solves J dtheta = dx with J the Jacobian (jacobian.h) of the unlocked DOFs
// (locked columns are dropped). Limits use the clamping loop (Baerlocher & Boulic
// 2004): every DOF the step would carry past a limit is moved onto it, its share
// J_k dtheta_k is taken off dx, its column removed, and the rest solved again, so
// the free DOFs make up for the saturated ones within the same iteration.
// Stiffness weights the columns: J W with W = diag(1 - stiffness), dtheta = W y.
//   left_pinv:  y = (J^T J)^+ J^T dx, the minimum-norm least-squares solution, from a
//               CompleteOrthogonalDecomposition of J itself (never forming J^T J).
//   right_pinv: y = J^T (J J^T)^+ dx, the pseudo-inverse of the 3x3 (6x6) J J^T by its
//               eigendecomposition, eigenvalues below (rcond sigma_max)^2 dropped.
//               Both equal J^+ dx; rank deficiency (a straight chain) is handled.
//   dls:        y = J^T (J J^T + lambda^2 I)^-1 dx. With adaptive_damping, lambda^2 =
//               damping^2 (1 - (sigma_min / singular_region)^2) while the smallest
//               singular value sigma_min of J is below singular_region and 0 above
//               (Nakamura & Hanafusa; Maciejewski), plus (error_damping |dx|)^2 with the
//               clamped error (after Sugihara 2011: Levenberg-Marquardt, robust for targets out
//               of reach); without adaptive_damping lambda = damping throughout.
//   sdls:       Buss & Kim's selectively damped least squares: each singular
//               component's step is clamped by its own bound gamma_i = min(1, N_i / M_i)
//               sdls_max_angle, the sum by sdls_max_angle.
// Null space (rest_pull > 0): y += (I - J^+ J) z with z = rest_pull (theta0 - theta)
// on the active DOFs, which is the course notes' (J^+ J - I)(theta - theta0): the
// pose drifts toward theta0 (rest_angles, the rest pose by default) without moving
// the end effector to first order. J^+ here is always the exact (truncated)
// pseudo-inverse, so that I - J^+ J is a true projector. Iterations then go on past
// the tolerance until the whole step is below rest_tolerance.
// Every step is scaled so that no DOF moves more than max_step_angle. A step that
// increases the error is taken back and retried with half the target step.
#include <Eigen/Core>

#include <memory>
#include <optional>

#include "marionette/ik/chain.h"
#include "marionette/ik/solve_result.h"

namespace marionette::ik {

enum class JacobianMethod { left_pinv, right_pinv, dls, sdls };

// Lengths are fractions of the chain's reach (chain.h), so the defaults suit any scale.
template <typename T>
struct JacobianOptions {
  JacobianMethod method = JacobianMethod::dls;
  int max_iterations = 100;
  T tolerance = T(1e-4);              // end effector distance to stop at (chain-space units)
  T damping = T(0.05);                // dls: lambda, as a fraction of the reach
  bool adaptive_damping = true;       // dls: lambda from the smallest singular value and the error (see above)
  T error_damping = T(0.5);           // dls, adaptive: lambda^2 also grows by (error_damping |dx|)^2
  T singular_region = T(0.05);        // dls: sigma_min below which damping sets in, fraction of the reach
  T rcond = T(1e-6);                  // pinv: relative singular value cut-off
  T sdls_max_angle = T(0.785398163397448);  // sdls: gamma_max (Buss & Kim: pi/4)
  T max_step_angle = T(0.5);          // largest change of one DOF in one iteration, radians
  T max_target_step = T(0.25);        // largest |dx| of one iteration, fraction of the reach
  T rest_pull = 0;                    // null-space gain in [0, 1]; 0: off
  Vector<T> rest_angles;              // #3N theta0 for rest_pull; empty: zeros (the rest pose)
  T rest_tolerance = T(1e-6);         // with rest_pull: iterate until every DOF's step is below this
  T orientation_weight = 1;           // target rotation: radians weigh as weight * reach lengths
  T orientation_tolerance = T(1e-4);  // radians
};

// Solve for the end effector to reach `target` (and optionally for the last bone's
// frame to reach `target_rotation`).
//   target           3 chain-space position
//   angles0          #3N starting angles (empty: the rest pose); locked DOFs keep their
//                    values, the others are first clamped to their limits
//   target_rotation  chain-space rotation of the last bone's posed frame, if given
template <typename T>
SolveResult<T> jacobian_ik(const Chain<T>& chain, const Vec3<T>& target, const Eigen::Ref<const Vector<T>>& angles0,
                           const JacobianOptions<T>& options = {},
                           const std::optional<Mat3<T>>& target_rotation = std::nullopt);

// jacobian_ik prepared for many solves of one chain with one set of options (a live
// rig, solved on every update): the chain and options are validated and the buffers
// sized once, so that solve() checks only its own arguments and allocates only its
// result. Throws invalid_input as jacobian_ik does.
template <typename T>
class JacobianSolver {
 public:
  explicit JacobianSolver(Chain<T> chain, JacobianOptions<T> options = {});
  JacobianSolver(JacobianSolver&&) noexcept;
  JacobianSolver& operator=(JacobianSolver&&) noexcept;
  ~JacobianSolver();

  const Chain<T>& chain() const;
  const JacobianOptions<T>& options() const;

  // jacobian_ik(chain(), target, angles0, options(), target_rotation).
  SolveResult<T> solve(const Vec3<T>& target, const Eigen::Ref<const Vector<T>>& angles0,
                       const std::optional<Mat3<T>>& target_rotation = std::nullopt);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace marionette::ik
